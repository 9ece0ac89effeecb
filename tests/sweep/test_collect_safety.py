"""sweep/collect.py on the safety study's inputs, in sweep folders built in a temporary directory: the safety
columns of newer evaluations (and their absence in older ones), lambda's table and figure, and
evaluation-only runs (kind "eval")."""
import json
import os
import unittest

from test_collect import EVAL_HEADER, TempDirTest, quiet_collect, read_dicts, read_text, write_run  # beside this file

from sweep import lagrangian, plot_lagrangian
from sweep.bootstrap import bootstrap_interval
from sweep.runs import OPTIONAL_COLUMNS, OUT_EVAL_COLUMNS
from sweep.summary import summary_columns

# A newer eval.csv: the safety columns in another order than collect's, and a column collect does not know.
SAFETY_HEADER = EVAL_HEADER + (",avg_constraint_cost,avg_cost,cost_limit,shield_capped_frac,shield_cut_mean_mps2,"
                               "lane_changes_refused,lane_changes_masked,future_column")


def write_safety_eval(run_dir, label, rows):
    """eval/eval.csv with the safety columns: rows {density: (constraint cost, ttc cost, d, capped, cut, refused,
    masked)}, the other metrics fixed."""
    os.makedirs(os.path.join(run_dir, "eval"), exist_ok=True)
    with open(os.path.join(run_dir, "eval", "eval.csv"), "w") as f:
        f.write(SAFETY_HEADER + "\n")
        for density, values in rows.items():
            f.write(f"{density},{label},400,0.05,0.0025,0.1,15.0,0.3,150," + ",".join(map(str, values)) + ",7\n")


class SafetyColumnsTest(TempDirTest):
    def sweep_with_safety(self):
        for seed, cost in ((1, 0.8), (2, 1.2), (3, 1.0)):
            d = write_run(self.sweep, f"pid_s{seed}", "pid", seed)
            write_safety_eval(d, "pid", {15: (cost, 3.0 + seed, 1.0, 0.01 * seed, 0.2, seed, 2 * seed),
                                         10: (cost, 1.0, 1.0, "nan" if seed == 2 else 0.01, 0.1, 0, 0)})
        d = write_run(self.sweep, "pasac_s1", "pasac", 1)
        write_safety_eval(d, "pasac", {15: ("nan", 5.0, "nan", 0.0, 0.0, 4, 0)})
        # An older evaluation without the columns, in the same sweep.
        write_run(self.sweep, "old_s1", "old", 1, {15: (400, 0.01, 0.0, 0.1, 15.0, 0.3, 140)})

    def test_the_columns_pass_through_per_seed_in_collects_order(self):
        self.sweep_with_safety()
        quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        rows = read_dicts(os.path.join(self.tmp, "out", "eval.csv"))
        self.assertEqual(list(rows[0]), OUT_EVAL_COLUMNS + OPTIONAL_COLUMNS)
        by_key = {(r["controller"], r["seed"], r["density"]): r for r in rows}
        self.assertEqual(by_key[("pid", "2", "15")]["avg_constraint_cost"], "1.2")
        self.assertEqual(by_key[("pid", "2", "10")]["shield_capped_frac"], "nan")  # unchanged
        self.assertEqual(by_key[("old", "1", "15")]["avg_cost"], "")  # an older evaluation: empty cells
        self.assertNotIn("future_column", rows[0])

    def test_summary_means_intervals_totals_and_the_limit(self):
        self.sweep_with_safety()
        quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        summary = {(s["controller"], s["density"]): s for s in read_dicts(os.path.join(self.tmp, "out", "summary.csv"))}
        columns = list(next(iter(summary.values())))
        self.assertEqual(columns, summary_columns(OPTIONAL_COLUMNS))
        self.assertEqual(columns[:len(summary_columns())], summary_columns())  # the old ones first
        pid = summary[("pid", "15")]
        self.assertAlmostEqual(float(pid["avg_constraint_cost_mean"]), 1.0)
        self.assertTrue(0.8 <= float(pid["avg_constraint_cost_lo"]) < 1.0 < float(pid["avg_constraint_cost_hi"]) <= 1.2)
        self.assertEqual(pid["cost_limit"], "1.0")
        self.assertEqual((pid["lane_changes_refused_total"], pid["lane_changes_masked_total"]), ("6", "12"))
        # The base metrics' intervals are those of a sweep without the columns: the same draws of seeds.
        lo, hi = bootstrap_interval([0.05, 0.05, 0.05])
        self.assertEqual((float(pid["avg_reward_lo"]), float(pid["avg_reward_hi"])), (lo, hi))
        self.assertEqual(summary[("pid", "10")]["shield_capped_frac_mean"], "")  # seed 2 did not measure it
        self.assertEqual(summary[("pasac", "15")]["avg_constraint_cost_mean"], "")
        self.assertEqual(summary[("pasac", "15")]["cost_limit"], "")
        self.assertEqual(summary[("old", "15")]["lane_changes_refused_total"], "")
        md = read_text(os.path.join(self.tmp, "out", "summary.md"))
        self.assertIn("| controller | seeds | avg cost (TTC steps) | avg constraint cost | cost limit d | "
                      "shield capped (% of steps) | shield cut (m/s^2) | lane changes refused | lane changes masked |", md)
        self.assertIn("| pid | 3 | 5.00 [", md)
        self.assertIn("| old | 1 | - | - | - | - | - | - | - |", md)

    def test_a_sweep_without_the_columns_keeps_its_tables(self):
        write_run(self.sweep, "old_s1", "old", 1, {15: (400, 0.01, 0.0, 0.1, 15.0, 0.3, 140)})
        quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        with open(os.path.join(self.tmp, "out", "eval.csv")) as f:
            self.assertEqual(f.readline().strip(), "controller,seed,density,episodes,avg_reward,collision_rate,"
                                                   "avg_accel,avg_speed,avg_jerk,lane_changes")
        with open(os.path.join(self.tmp, "out", "summary.csv")) as f:
            self.assertEqual(f.readline().strip(), ",".join(summary_columns()))
        self.assertNotIn("Safety columns", read_text(os.path.join(self.tmp, "out", "summary.md")))


class LagrangianTest(TempDirTest):
    def test_the_table_holds_every_evaluated_run_with_a_lambda(self):
        self.standard_sweep()  # b_pidlag_s2 is not evaluated
        pasac = write_run(self.sweep, "p_s1", "p", 1, {15: (400, 0.0, 0.0, 0.1, 15.0, 0.3, 100)},
                          train_shape=lambda s: -s)
        with open(os.path.join(pasac, "train", "progress.csv"), "w") as f:  # PASAC: nan
            f.write("global_step,lagrangian/lambda,lagrangian/Jc\n1000,nan,nan\n2000,nan,nan\n")
        written, _ = quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        rows = read_dicts(os.path.join(self.tmp, "out", "lagrangian.csv"))
        self.assertEqual(list(rows[0]), lagrangian.COLUMNS)
        self.assertEqual(sorted({(r["controller"], r["seed"]) for r in rows}),
                         [("a_pasac", "1"), ("a_pasac", "10"), ("a_pasac", "2"), ("b_pidlag", "1"), ("b_pidlag", "10")])
        first = [r for r in rows if r["controller"] == "b_pidlag" and r["seed"] == "10"]
        self.assertEqual([r["global_step"] for r in first], ["1000", "2000", "3000", "4000", "5000", "6000"])
        self.assertAlmostEqual(float(first[-1]["lambda"]), 0.01 * 2.0 * 6)
        self.assertEqual(first[0]["Jc"], "")  # no Jc column in these progress files
        self.assertIn(os.path.join(self.tmp, "out", "curves", "lagrangian.png"), written)

    def test_a_sweep_without_lambda_has_neither_and_a_stale_pair_goes(self):
        self.standard_sweep()
        out = os.path.join(self.tmp, "out")
        quiet_collect(self.sweep, out)
        for run in os.listdir(os.path.join(self.sweep, "runs")):
            progress = os.path.join(self.sweep, "runs", run, "train", "progress.csv")
            if os.path.exists(progress):
                with open(progress, "w") as f:
                    f.write("global_step,lagrangian/lambda\n1000,nan\n")
        written, err = quiet_collect(self.sweep, out)
        self.assertFalse(os.path.exists(os.path.join(out, "lagrangian.csv")))
        self.assertFalse(os.path.exists(os.path.join(out, "curves", "lagrangian.png")))
        self.assertIn("no controller logs a lambda now", err)

    def test_the_figure_survives_a_grouped_collect_and_reads_the_cost_limit(self):
        self.standard_sweep()
        config = os.path.join(self.sweep, "runs", "b_pidlag_s1", "train", "config.toml")
        with open(config, "w") as f:
            f.write("[pid]\ncost_limit = 2.5\n")
        self.assertEqual(lagrangian.cost_limit(os.path.dirname(config)), 2.5)
        self.assertIsNone(lagrangian.cost_limit(os.path.join(self.sweep, "runs", "a_pasac_s1", "train")))
        out = os.path.join(self.tmp, "out")
        written, _ = quiet_collect(self.sweep, out, curves=["a_pasac"])
        self.assertIn(os.path.join(out, "curves", "lagrangian.png"), written)  # a_pasac logs a lambda here
        self.assertTrue(os.path.exists(os.path.join(out, "curves", "b_pidlag.png")))
        self.assertTrue(os.path.exists(os.path.join(out, "curves", "lagrangian.png")))

    def test_median_and_interquartile_band(self):
        seeds = [[(0, 1.0 * k, None), (10, 2.0 * k, None)] for k in (1, 2, 3, 4, 5)]
        grid, low, mid, high = plot_lagrangian.on_grid(seeds, 1)
        self.assertEqual((grid[0], grid[-1]), (0, 10))
        self.assertEqual((low[0], mid[0], high[0]), (2.0, 3.0, 4.0))
        self.assertEqual((low[-1], mid[-1], high[-1]), (4.0, 6.0, 8.0))
        self.assertIsNone(plot_lagrangian.on_grid(seeds, 2))  # no Jc


class EvalOnlyRunsTest(TempDirTest):
    def test_an_evaluation_only_run_joins_the_tables_and_nothing_else(self):
        write_run(self.sweep, "rec_s1", "rec", 1, {15: (400, 0.05, 0.0, 0.1, 15.0, 0.3, 150)},
                  train_shape=lambda s: -s)
        d = write_run(self.sweep, "rec_shield_off_s1", "rec_shield_off", 1,
                      {15: (400, 0.01, 0.01, 0.1, 15.5, 0.3, 160)})
        with open(os.path.join(d, "run.json")) as f:
            meta = json.load(f)
        meta.update(kind="eval", source="rec_s1", policy="", config="", set=['eval.longitudinal_shield="off"'])
        with open(os.path.join(d, "run.json"), "w") as f:
            json.dump(meta, f)
        policies = os.path.join(self.tmp, "policies")
        with open(os.path.join(self.sweep, "runs", "rec_s1", "train", "policy.lcp"), "wb") as f:
            f.write(b"LCPOLICY" + bytes(8))
        written, err = quiet_collect(self.sweep, os.path.join(self.tmp, "out"), policies_dir=policies)
        rows = read_dicts(os.path.join(self.tmp, "out", "eval.csv"))
        self.assertEqual([(r["controller"], r["seed"]) for r in rows], [("rec", "1"), ("rec_shield_off", "1")])
        self.assertEqual(os.listdir(policies), ["rec_s1.lcp"])  # its policy is another run's or a file already
        md = read_text(os.path.join(self.tmp, "out", "summary.md"))
        self.assertNotIn("rec_shield_off_s1`: no training curve", md)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "out", "curves", "rec_shield_off.png")))


if __name__ == "__main__":
    unittest.main()
