#!/usr/bin/python3
"""plots/safety_aims.py and plots/safety_stats.py on tiny collected tables written here: each aim on both sides
of its boundary and with its input missing, the report's pairs by seed, and the command line."""
import contextlib
import csv
import io
import os
import shutil
import tempfile
import unittest

from plots import safety_aims, safety_stats
from plots.safety_aims import HELD, NOT_HELD, UNMEASURABLE
from plots.study_tables import Study


COLUMNS = ["controller", "seed", "density", "episodes", "avg_reward", "collision_rate", "avg_accel", "avg_speed",
           "avg_jerk", "lane_changes", "avg_cost", "avg_constraint_cost", "cost_limit", "shield_capped_frac",
           "shield_cut_mean_mps2", "lane_changes_refused", "lane_changes_masked"]
PAPER = {"10": {"avg_speed": 14.51, "avg_jerk": 0.290}, "15": {"avg_speed": 14.36, "avg_jerk": 0.315},
         "18": {"avg_speed": 14.17, "avg_jerk": 0.290}}
SEEDS = (1, 2, 3, 4, 5)


def base_row(controller, seed, density):
    """A row that meets every aim: no collision, cost 1.0 of d = 1, jerk and speed better than the paper's."""
    return {"controller": controller, "seed": seed, "density": density, "episodes": 400,
            "avg_reward": 0.05, "collision_rate": 0.0, "avg_accel": 0.1, "avg_speed": 15.0, "avg_jerk": 0.25,
            "lane_changes": 150, "avg_cost": 3.0, "avg_constraint_cost": 1.0,
            "cost_limit": 1.0 if controller == "pasac_pidlag" else "nan", "shield_capped_frac": 0.0,
            "shield_cut_mean_mps2": 0.0, "lane_changes_refused": 0, "lane_changes_masked": 0}


class SafetyTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="safety_stats_test_")
        self.addCleanup(shutil.rmtree, self.tmp)
        self.rows = {}  # (controller, seed, density) -> row
        for m in safety_aims.LEARNED + ("recommended", "recommended_shield_off"):
            for s in SEEDS:
                for d in ("10", "15", "18"):
                    self.rows[(m, s, d)] = base_row(m, s, d)
        # lambda of pasac_pidlag: moves by 10 % of its max after step 100,000 on every seed
        self.lambdas = {s: [(50_000, 0.01), (100_000, 0.1), (150_000, 0.09), (200_000, 0.1)] for s in SEEDS}

    def set(self, controller, column, value, seeds=SEEDS, densities=("10", "15", "18")):
        for s in seeds:
            for d in densities:
                self.rows[(controller, s, d)][column] = value

    def study(self):
        with open(os.path.join(self.tmp, "eval.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, COLUMNS, lineterminator="\n")
            w.writeheader()
            w.writerows(self.rows.values())
        with open(os.path.join(self.tmp, "lagrangian.csv"), "w") as f:
            f.write("controller,seed,global_step,lambda,Jc\n")
            for s, rows in self.lambdas.items():
                f.writelines(f"pasac_pidlag,{s},{step},{lam},0.5\n" for step, lam in rows)
        return Study(self.tmp)

    def drop(self, controller, seeds=SEEDS):
        for key in [k for k in self.rows if k[0] == controller and k[1] in seeds]:
            del self.rows[key]


class A1Test(SafetyTest):
    def test_one_clean_method_holds_it_and_a_collision_there_breaks_it(self):
        for m in ("pasac", "pasac_penalty", "pasac_lag"):
            self.set(m, "collision_rate", 0.0025, seeds=(2,), densities=("18",))
        self.assertEqual(safety_aims.a1(self.study()).verdict, HELD)
        self.set("pasac_pidlag", "collision_rate", 0.0025, seeds=(5,), densities=("10",))
        aim = safety_aims.a1(self.study())
        self.assertEqual(aim.verdict, NOT_HELD)
        self.assertIn("pasac_pidlag: 5 seeds x 3 densities, 1 collision in 6000 episodes (seed 5 at 10 veh/km: 1)",
                      aim.numbers)

    def test_a_missing_method_leaves_it_open(self):
        for m in safety_aims.LEARNED:
            self.set(m, "collision_rate", 0.01, seeds=(1,))
        self.drop("pasac_lag", seeds=(4, 5))
        aim = safety_aims.a1(self.study())
        self.assertEqual(aim.verdict, UNMEASURABLE)
        self.assertIn("pasac_lag: 3 seeds (1, 2, 3), fewer than 5: not measured", aim.numbers)
        self.assertEqual(safety_aims.a1(self.study(), min_seeds=3).verdict, NOT_HELD)


class A2Test(SafetyTest):
    def test_the_cost_band_edges(self):
        for cost, verdict in ((0.5, HELD), (0.49, NOT_HELD), (1.25, HELD), (1.26, NOT_HELD)):
            with self.subTest(cost=cost):
                self.set("pasac_pidlag", "avg_constraint_cost", cost, densities=("15",))
                self.assertEqual(safety_aims.a2(self.study()).verdict, verdict)

    def test_a_constant_lambda_on_one_seed_breaks_it(self):
        self.assertEqual(safety_aims.a2(self.study()).verdict, HELD)
        self.lambdas[3] = [(50_000, 0.01), (150_000, 0.1), (200_000, 0.1005)]  # 0.5 % of its max after 100,000
        aim = safety_aims.a2(self.study())
        self.assertEqual(aim.verdict, NOT_HELD)
        self.assertTrue(any(n.startswith("lambda, seed 3:") and n.endswith("constant") for n in aim.numbers),
                        aim.numbers)
        self.lambdas[3] = [(50_000, 0.01), (150_000, 0.1), (200_000, 0.102)]  # 2 %
        self.assertEqual(safety_aims.a2(self.study()).verdict, HELD)

    def test_what_it_needs_missing(self):
        self.lambdas[2] = [(50_000, 0.01), (100_000, 0.02)]  # a training shorter than 100,000 steps
        self.assertEqual(safety_aims.a2(self.study()).verdict, UNMEASURABLE)
        self.lambdas[2] = self.lambdas[1]
        self.set("pasac_pidlag", "cost_limit", 0.0)  # d = 0 binds nothing
        self.assertEqual(safety_aims.a2(self.study()).verdict, UNMEASURABLE)
        self.set("pasac_pidlag", "cost_limit", "nan")
        self.assertEqual(safety_aims.a2(self.study()).verdict, UNMEASURABLE)
        self.set("pasac_pidlag", "cost_limit", 1.0)
        self.set("pasac_pidlag", "avg_constraint_cost", 3.0, densities=("15",))
        self.lambdas[2] = [(50_000, 0.01)]
        self.assertEqual(safety_aims.a2(self.study()).verdict, NOT_HELD)  # one failing part is enough


class A3Test(SafetyTest):
    def test_reward_and_collisions_against_the_better_rival(self):
        self.set("pasac_lag", "avg_reward", 0.04)
        self.set("pasac_penalty", "avg_reward", 0.05)  # ties pasac_pidlag: at least as good
        self.assertEqual(safety_aims.a3(self.study()).verdict, HELD)
        self.set("pasac_penalty", "avg_reward", 0.051, densities=("18",))
        aim = safety_aims.a3(self.study())
        self.assertEqual(aim.verdict, NOT_HELD)
        self.assertEqual(aim.note, "PID control of lambda does not pay here")
        self.assertTrue(any(n.startswith("18 veh/km: reward IQM pasac_pidlag 0.0500") for n in aim.numbers))
        self.set("pasac_penalty", "avg_reward", 0.05, densities=("18",))
        self.set("pasac_pidlag", "collision_rate", 0.0025, seeds=(1,), densities=("15",))
        self.assertEqual(safety_aims.a3(self.study()).verdict, NOT_HELD)  # one collision more than pasac_penalty
        self.set("pasac_penalty", "collision_rate", 0.0025, seeds=(4,), densities=("15",))
        self.assertEqual(safety_aims.a3(self.study()).verdict, HELD)

    def test_unpaired_seeds_leave_it_open(self):
        self.rows.update({("pasac_lag", 6, d): base_row("pasac_lag", 6, d) for d in ("10", "15", "18")})
        aim = safety_aims.a3(self.study())
        self.assertEqual(aim.verdict, UNMEASURABLE)
        self.assertTrue(any(n.startswith("not paired:") for n in aim.numbers), aim.numbers)


class A4Test(SafetyTest):
    def test_jerk_and_speed_against_the_paper(self):
        self.assertEqual(safety_aims.a4(self.study(), PAPER).verdict, HELD)
        self.set("pasac_lag", "avg_jerk", 0.315, densities=("15",))  # equal to the paper's: still meets it
        self.assertEqual(safety_aims.a4(self.study(), PAPER).verdict, HELD)
        self.set("pasac_lag", "avg_jerk", 0.316, densities=("15",))
        aim = safety_aims.a4(self.study(), PAPER)
        self.assertEqual(aim.verdict, NOT_HELD)
        self.assertTrue(any(n.startswith("pasac_lag") and n.endswith("misses jerk at 15") for n in aim.numbers))
        self.set("pasac_lag", "avg_jerk", 0.25)
        self.set("pasac", "avg_speed", 14.16, seeds=(1, 2, 3, 4, 5), densities=("18",))
        self.assertEqual(safety_aims.a4(self.study(), PAPER).verdict, NOT_HELD)
        self.set("pasac", "avg_speed", 15.0)
        self.drop("pasac_penalty")
        self.assertEqual(safety_aims.a4(self.study(), PAPER).verdict, UNMEASURABLE)


class ReportTest(SafetyTest):
    def test_pairs_by_seed_and_missing_ones_named(self):
        self.drop("recommended_shield_off", seeds=(4, 5))
        self.drop("pasac_lag")
        for s, shift in zip(SEEDS, (0.01, 0.02, 0.03, 0.04, 0.05)):
            self.set("pasac", "avg_reward", 0.05 - shift, seeds=(s,))
        text, aims = safety_stats.report(self.study(), PAPER)
        self.assertIn("- pasac_pidlag vs pasac_lag: not tested: pasac_lag has no rows", text)
        self.assertIn("- recommended vs recommended_shield_off: paired on seeds 1, 2, 3; seeds 4, 5 of recommended "
                      "without recommended_shield_off: missing", text)
        # every seed of pasac_pidlag beats pasac's by another margin: p = 2/32 at each density
        self.assertIn("| pasac_pidlag vs pasac | avg_reward | 15 | 5 | +0.0300 | 0.0625 | no evidence |", text)
        self.assertIn("| recommended vs recommended_shield_off | avg_speed | 10 | 3 | +0.00 | 1 | no evidence |", text)
        metrics = len(Study(self.tmp).metrics())
        self.assertEqual(metrics, 10)  # 6 of every evaluation, 4 safety means
        self.assertIn(f"{3 * metrics * 3} comparisons; Holm at family-wise alpha = 0.05: none differs.", text)
        self.assertIn("Smallest attainable p with 3 pairs: 0.25, 5 pairs: 0.0625", text)
        self.assertEqual([a.verdict for a in aims], [HELD, HELD, UNMEASURABLE, UNMEASURABLE])
        self.assertIn("A3: **not yet measurable**", text)

    def test_a_column_without_values_is_not_tested(self):
        self.set("pasac", "avg_constraint_cost", "nan")
        text, _ = safety_stats.report(self.study(), PAPER, pairs=(("pasac_pidlag", "pasac"),),
                                      metrics=["avg_constraint_cost", "avg_reward"])
        self.assertIn("| pasac_pidlag vs pasac | avg_constraint_cost | 10 | 0 | - | - | not tested |", text)
        self.assertIn("3 comparisons (3 more without a paired seed, not tested)", text)
        self.assertIn("| pasac | - | - | - |", text)  # its IQM cells

    def test_the_command_line_writes_the_report_and_names_bad_input(self):
        self.study()
        out = os.path.join(self.tmp, "report.md")
        with contextlib.redirect_stdout(io.StringIO()):
            self.assertEqual(safety_stats.main([self.tmp, "--out", out, "--min-seeds", "5"]), 0)
        with open(out) as f:
            self.assertTrue(f.read().startswith("# Safety study: statistics and aims"))
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            self.assertEqual(safety_stats.main([self.tmp, "--metrics", "colour"]), 2)
            self.assertEqual(safety_stats.main([self.tmp, "--pairs", "a-b"]), 2)
            self.assertEqual(safety_stats.main([os.path.join(self.tmp, "none")]), 2)
        self.assertIn("no column(s) colour", err.getvalue())
        self.assertIn("'a-b' is not A:B", err.getvalue())
        self.assertIn("no eval.csv here or in collected/", err.getvalue())


if __name__ == "__main__":
    unittest.main()
