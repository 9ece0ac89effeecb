#!/usr/bin/python3
"""plots/pilot_verdict.py on tiny evaluation folders written here (the tables eval.sh and agent probe write)."""
import io
import os
import shutil
import tempfile
import unittest
from contextlib import redirect_stderr, redirect_stdout

from plots import pilot_verdict


EVAL_HEADER = "density,controller,episodes,avg_reward,collision_rate,avg_accel,avg_speed,avg_jerk,lane_changes\n"


def write_folder(root, metrics, r_dis, cuts):
    """An evaluation folder: metrics {(controller, density): (reward, collision_rate, jerk, lane_changes[, speed])},
    r_dis {controller: per-step values at 18 veh/km}, cuts {controller: (actor, sent) pairs at 18 veh/km}."""
    os.makedirs(os.path.join(root, "traces"), exist_ok=True)
    with open(os.path.join(root, "eval.csv"), "w") as f:
        f.write(EVAL_HEADER)
        for (controller, density), values in metrics.items():
            reward, collisions, jerk, changes = values[:4]
            speed = values[4] if len(values) > 4 else 15.0
            f.write(f"{density},{controller},100,{reward},{collisions},0.1,{speed},{jerk},{changes}\n")
    for controller, values in r_dis.items():
        with open(os.path.join(root, "traces", f"{controller}_d18.csv"), "w") as f:
            f.write("episode,step,r_dis,reward\n")
            for i, v in enumerate(values):
                f.write(f"0,{i},{v},0\n")
    for controller, pairs in cuts.items():
        with open(os.path.join(root, f"probe_{controller}_d18.csv"), "w") as f:
            f.write("episode,step,accel_actor_mps2,accel_sent_mps2\n")
            for i, (actor, sent) in enumerate(pairs):
                f.write(f"0,{i},{actor},{sent}\n")
    return root


def metrics_for(ref, pilot):
    """Both controllers' rows at 10 / 15 / 18 veh/km from per-density tuples."""
    table = {}
    for density, r, p in zip((10, 15, 18), ref, pilot):
        table[("rec", density)] = r
        table[("pil", density)] = p
    return table


ALL = ["collisions", "r_dis", "cuts", "mean_reward", "jerk"]


class PilotVerdictTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="pilot_verdict_test_")
        self.addCleanup(shutil.rmtree, self.tmp)
        self.ref = [(0.05, 0, 0.40, 10), (0.06, 0, 0.30, 12), (0.00, 0, 0.29, 14)]
        self.good = [(0.04, 0, 0.41, 11), (0.07, 0, 0.31, 12), (0.01, 0, 0.30, 9)]
        self.cuts = {"rec": [(5.0, -0.5)] * 4 + [(1.0, 0.5)] * 3, "pil": [(5.0, -0.5)] * 2 + [(2.0, 1.01)]}

    def verdict(self, folder, conditions=ALL):
        rows, changes = pilot_verdict.judge(folder, "rec", "pil", conditions, 18)
        return {name: passed for name, _r, _p, passed in rows}, rows, changes

    def test_a_pilot_that_meets_every_condition_passes(self):
        folder = write_folder(os.path.join(self.tmp, "a"), metrics_for(self.ref, self.good),
                              {"rec": [-1.0, -3.0], "pil": [-0.5, -1.0, -1.5]}, self.cuts)
        passed, rows, changes = self.verdict(folder)
        self.assertTrue(all(passed.values()), rows)
        self.assertEqual(len(rows), 4 + 3)  # jerk is one row per density
        by_name = {name: (r, p) for name, r, p, _ok in rows}
        self.assertEqual(by_name["r_dis per step at 18 veh/km above the reference's"], (-2.0, -1.0))
        self.assertEqual(by_name["steps with a cut above 1 m/s^2 at 18 veh/km at most half the reference's"], (4, 2))
        self.assertAlmostEqual(by_name["mean over the densities of the average reward at least the reference's"][1],
                               0.04)
        self.assertEqual(changes, [("10", 10, 11), ("15", 12, 12), ("18", 14, 9)])
        out = io.StringIO()
        with redirect_stdout(out):
            self.assertEqual(pilot_verdict.main([folder, "--reference", "rec", "--pilot", "pil",
                                                 "--conditions", ",".join(ALL)]), 0)
        self.assertIn("verdict: pil PASSES (7 of 7 conditions hold)", out.getvalue())

    def test_each_condition_fails_on_its_own(self):
        cases = {
            "collisions": (metrics_for(self.ref, [self.good[0], (0.07, 0.01, 0.31, 12), self.good[2]]), None, None),
            "r_dis": (None, {"rec": [-1.0], "pil": [-1.0]}, None),  # equal is not above
            "cuts": (None, None, {"rec": self.cuts["rec"], "pil": [(5.0, -0.5)] * 3}),  # 3 > 4 / 2
            "mean_reward": (metrics_for(self.ref, [(0.04, 0, 0.41, 11), (0.06, 0, 0.31, 12), (0.0, 0, 0.30, 9)]),
                            None, None),
            "jerk": (metrics_for(self.ref, [self.good[0], (0.07, 0, 0.321, 12), self.good[2]]), None, None),
        }
        for condition, (metrics, r_dis, cuts) in cases.items():
            folder = write_folder(os.path.join(self.tmp, condition), metrics or metrics_for(self.ref, self.good),
                                  r_dis or {"rec": [-2.0], "pil": [-1.0]}, cuts or self.cuts)
            _passed, rows, _changes = self.verdict(folder)
            failed = [name for name, _r, _p, ok in rows if not ok]
            self.assertEqual(len(failed), 1, (condition, failed))
            self.assertIn({"collisions": "collision", "r_dis": "r_dis", "cuts": "cut", "mean_reward": "reward",
                           "jerk": "jerk at 15"}[condition], failed[0])

    def test_only_the_named_conditions_are_judged(self):
        folder = write_folder(os.path.join(self.tmp, "b"), metrics_for(self.ref, self.good),
                              {"rec": [-2.0], "pil": [-1.0]}, {})  # no probe tables: cuts is not asked for
        passed, rows, _ = self.verdict(folder, ["collisions", "r_dis", "mean_reward", "jerk"])
        self.assertEqual(len(rows), 6)
        self.assertTrue(all(passed.values()))

    def test_a_pilot_of_two_seeds_is_judged_seed_by_seed_and_on_the_means(self):
        paper = os.path.join(self.tmp, "paper.csv")
        with open(paper, "w") as f:
            f.write("controller,density,avg_reward,collision_rate,avg_accel,avg_speed,avg_jerk,lane_changes,note\n")
            for density, speed, jerk in ((10, 14.5, 0.29), (15, 14.4, 0.315), (18, 14.2, 0.29)):
                f.write(f"paper_pasac_pidlag,{density},0,0,0.08,{speed},{jerk},100,\n")
                f.write(f"paper_pasac,{density},0,0,0.08,1,9,100,\n")  # another controller: never read
        metrics = {}
        rows = {"r1": [(0.05, 0, 0.26, 10), (0.09, 0, 0.25, 12), (0.03, 0, 0.27, 14)],
                "r2": [(-0.02, 0, 0.56, 10), (0.00, 0, 0.46, 12), (-0.01, 0, 0.47, 14)],
                "p1": [(0.04, 0, 0.25, 11, 15.0), (0.08, 0, 0.24, 12, 15.1), (0.02, 0, 0.26, 9, 15.0)],
                "p2": [(0.03, 0, 0.28, 11, 14.9), (0.05, 0, 0.29, 12, 14.6), (0.00, 0, 0.29, 9, 14.3)]}
        for controller, values in rows.items():
            for density, v in zip((10, 15, 18), values):
                metrics[(controller, density)] = v
        folder = write_folder(os.path.join(self.tmp, "two"), metrics, {}, {})
        conditions = ["collisions", "paper_jerk", "paper_speed", "mean_reward"]
        got, lane_changes = pilot_verdict.judge(folder, ["r1", "r2"], ["p1", "p2"], conditions, 18, paper)
        self.assertEqual(len(got), 2 + 6 + 6 + 1)
        self.assertTrue(all(ok for *_x, ok in got), got)
        by_name = {name: (r, p) for name, r, p, _ok in got}
        self.assertEqual(by_name["p2: jerk at 15 veh/km at most the paper's (reference column: the paper)"], (0.315, 0.29))
        self.assertEqual(by_name["p2: speed at 18 veh/km at least the paper's (reference column: the paper)"], (14.2, 14.3))
        ref_mean, pil_mean = by_name["mean over the densities and the seeds of the average reward at least the "
                                     "reference's"]
        self.assertAlmostEqual(ref_mean, 0.14 / 6)
        self.assertAlmostEqual(pil_mean, 0.22 / 6)
        self.assertEqual(lane_changes[0], ("10", "10 / 10", "11 / 11"))
        # one seed over the paper's jerk at one density, one under its speed: each fails alone, named by its seed
        metrics[("p2", 10)] = (0.03, 0, 0.291, 11, 14.9)
        metrics[("p1", 18)] = (0.02, 0, 0.26, 9, 14.19)
        folder = write_folder(os.path.join(self.tmp, "two_bad"), metrics, {}, {})
        got, _ = pilot_verdict.judge(folder, ["r1", "r2"], ["p1", "p2"], conditions, 18, paper)
        self.assertEqual([name for name, _r, _p, ok in got if not ok],
                         ["p2: jerk at 10 veh/km at most the paper's (reference column: the paper)",
                          "p1: speed at 18 veh/km at least the paper's (reference column: the paper)"])
        out = io.StringIO()
        with redirect_stdout(out):
            pilot_verdict.main([folder, "--reference", "r1,r2", "--pilot", "p1,p2", "--conditions",
                                ",".join(conditions), "--paper", paper])
        self.assertIn("verdict: p1,p2 FAILS (13 of 15 conditions hold)", out.getvalue())
        with self.assertRaisesRegex(pilot_verdict.TableError, r"2 pilot\(s\) \(p1, p2\) and 1 reference"):
            pilot_verdict.judge(folder, ["r1"], ["p1", "p2"], conditions, 18, paper)
        with open(paper, "w") as f:
            f.write("controller,density,avg_speed,avg_jerk\npaper_pasac_pidlag,10,14.5,0.29\n")
        with self.assertRaisesRegex(pilot_verdict.TableError, r"paper.csv: no paper_pasac_pidlag row at 15, 18"):
            pilot_verdict.judge(folder, ["r1", "r2"], ["p1", "p2"], conditions, 18, paper)

    def test_bad_input_is_named(self):
        folder = write_folder(os.path.join(self.tmp, "c"), metrics_for(self.ref, self.good),
                              {"rec": [-2.0], "pil": [-1.0]}, {})
        with self.assertRaisesRegex(pilot_verdict.TableError, r"probe_rec_d18.csv: no such file"):
            self.verdict(folder)
        with self.assertRaisesRegex(pilot_verdict.TableError, r"unknown condition 'speed'"):
            self.verdict(folder, ["speed"])
        with self.assertRaisesRegex(pilot_verdict.TableError, r"no rows for the reference 'other'"):
            pilot_verdict.judge(folder, "other", "pil", ["jerk"], 18)
        with open(os.path.join(folder, "eval.csv")) as f:
            text = f.read()
        with open(os.path.join(folder, "eval.csv"), "w") as f:
            f.write(text.replace("0.31,12", "nan,12"))
        with self.assertRaisesRegex(pilot_verdict.TableError, r"eval.csv:\d+: avg_jerk is 'nan', not finite"):
            self.verdict(folder, ["jerk"])
        with open(os.path.join(folder, "eval.csv"), "w") as f:
            f.write("\n".join(line for line in text.splitlines() if not line.startswith("18,pil")) + "\n")
        with self.assertRaisesRegex(pilot_verdict.TableError, r"the pilot 'pil' has densities \['10', '15'\]"):
            self.verdict(folder, ["jerk"])
        err = io.StringIO()
        with redirect_stderr(err):
            self.assertEqual(pilot_verdict.main([os.path.join(self.tmp, "none"), "--reference", "rec", "--pilot", "pil",
                                                 "--conditions", "jerk"]), 2)
        self.assertIn("eval.csv: no such file", err.getvalue())


if __name__ == "__main__":
    unittest.main()
