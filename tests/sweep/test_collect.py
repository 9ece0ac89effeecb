"""sweep/collect.py and sweep/plot_seed_curves.py over sweep folders built in a temporary directory, and
over one assembled from the committed results/ (real runs and their evaluation)."""
import contextlib
import csv
import filecmp
import io
import json
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import unittest

from plots import plot_episode
from sweep import collect, episode_figures, plot_seed_curves
from sweep.bootstrap import bootstrap_interval, mean_of
from sweep.runs import METRICS, CollectError, read_runs
from sweep.summary import PAPER_RESULTS, summary_columns
from sweep.sweep_file import POLICY_MAGIC

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

EVAL_HEADER = "density,controller,episodes,avg_reward,collision_rate,avg_accel,avg_speed,avg_jerk,lane_changes"
EPISODES_HEADER = ("episode,global_step,bridge,seed,length,return,train_return,cost,collided,truncated,"
                   "lane_changes,avg_speed_mps,wall_time_s")


def write_run(sweep, run_id, label, seed, evals=None, controller=None, train_shape=None, level=1.0):
    """One run folder: run.json; eval/eval.csv from {density: (episodes, reward, rate, accel, speed, jerk,
    changes)} unless evals is None; train/ with 60 episodes whose return climbs as train_shape(step), and
    whose cost, collisions and lambda scale with level."""
    run_dir = os.path.join(sweep, "runs", run_id)
    os.makedirs(run_dir)
    kind = "sumo_driver" if seed is None else "policy"
    meta = {"id": run_id, "label": label, "seed": seed, "kind": kind}
    if kind == "policy":
        meta.update(config="configs/pasac_pidlag.toml", set=["agent.total_steps=6000"])
    with open(os.path.join(run_dir, "run.json"), "w") as f:
        json.dump(meta, f)
    if evals is not None:
        os.makedirs(os.path.join(run_dir, "eval"))
        with open(os.path.join(run_dir, "eval", "eval.csv"), "w") as f:
            f.write(EVAL_HEADER + "\n")
            for density, values in evals.items():
                f.write(",".join([str(density), controller or label] + [repr(v) for v in values]) + "\n")
    if train_shape is not None:
        train = os.path.join(run_dir, "train")
        os.makedirs(train)
        with open(os.path.join(train, "episodes.csv"), "w") as f:
            f.write(EPISODES_HEADER + "\n")
            for j in range(60):
                step = 100 * (j + 1)
                f.write(f"{j},{step},127.0.0.1:1,{j},100,{train_shape(step)},0,{level * max(0, 30 - j)},"
                        f"{int(j < 20 * level)},0,1,10,0.1\n")
        with open(os.path.join(train, "progress.csv"), "w") as f:
            f.write("global_step,charts/episodic_return,lagrangian/lambda\n")
            for step in range(1000, 6001, 1000):
                f.write(f"{step},0,{0.01 * level * (1 + (seed or 0) / 10) * step / 1000}\n")
    return run_dir


def read_rows(path):
    """A CSV file's rows as lists of cells."""
    with open(path, newline="") as f:
        return list(csv.reader(f))


def read_dicts(path):
    """A CSV file's rows as dicts by header."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_text(path):
    """A text file's content."""
    with open(path) as f:
        return f.read()


def quiet_collect(*args, **kwargs):
    """collect.collect with its report on stderr captured; returns (written paths, stderr text)."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        written = collect.collect(*args, **kwargs)
    return written, err.getvalue()


def metric_values(rng):
    """Random but plausible eval metrics of one seed at one density (400 episodes)."""
    return (400, rng.uniform(-0.1, 0.1), rng.randrange(0, 20) / 400, rng.uniform(0.09, 0.13),
            rng.uniform(14, 15.2), rng.uniform(0.4, 2.5), rng.randrange(120, 230))


class TempDirTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="collect_test_")
        self.addCleanup(shutil.rmtree, self.tmp)
        self.sweep = os.path.join(self.tmp, "sweep")

    def standard_sweep(self):
        """Two policy labels with seeds 1, 2, 10 (one seed of b unevaluated) and SUMO's driver."""
        rng = random.Random(7)
        for label, shift, level in (("b_pidlag", 0.0, 1.0), ("a_pasac", 500.0, 2.0)):
            for seed in (1, 2, 10):
                evaluated = not (label == "b_pidlag" and seed == 2)
                write_run(self.sweep, f"{label}_s{seed}", label, seed,
                          {d: metric_values(rng) for d in (18, 10, 15)} if evaluated else None,
                          train_shape=lambda s, k=seed, c=shift: -20000 * math.exp(-s / 800) + c + 3 * k,
                          level=level)
        write_run(self.sweep, "sumo", "sumo", None, {d: metric_values(rng) for d in (10, 15, 18)})


class BootstrapTest(unittest.TestCase):
    def test_interval_holds_the_mean_and_lies_within_the_seeds(self):
        rng = random.Random(3)
        data = [[0.0, 1.0], [0.0, 0.0, 0.0, 0.0, 1.0], [0.0025, 0.005, 0.04], [14.2, 14.9, 15.1, 14.3, 14.8],
                [-40000.0, 3.0, 5.0, 4.0], [0.1, 0.1, 0.2]]
        data += [[rng.gauss(0, 1) for _ in range(rng.randrange(2, 12))] for _ in range(20)]
        for values in data:
            lo, hi = bootstrap_interval(values)
            mean = mean_of(values)
            self.assertLessEqual(min(values), lo, values)
            self.assertLessEqual(lo, mean, values)
            self.assertLessEqual(mean, hi, values)
            self.assertLessEqual(hi, max(values), values)
            self.assertLess(lo, hi, values)

    def test_interval_narrows_with_more_seeds_of_the_same_spread(self):
        few = bootstrap_interval([0.0, 1.0] * 2)
        many = bootstrap_interval([0.0, 1.0] * 20)
        self.assertLess(many[1] - many[0], few[1] - few[0])

    def test_interval_collapses_for_one_seed_or_identical_seeds(self):
        for values in ([0.0504931], [0.1, 0.1, 0.1], [14.36] * 7, [-0.0, 0.0]):
            lo, hi = bootstrap_interval(values)
            self.assertEqual((lo, hi), (values[0], values[0]))
            self.assertEqual(mean_of(values), values[0])

    def test_same_seed_same_interval_other_seed_other_interval(self):
        rng = random.Random(4)
        values = [rng.gauss(0, 1) for _ in range(9)]
        self.assertEqual(bootstrap_interval(values, rng_seed=5), bootstrap_interval(values, rng_seed=5))
        self.assertNotEqual(bootstrap_interval(values, rng_seed=5),
                            bootstrap_interval(values, rng_seed=6))


class CollectTablesTest(TempDirTest):
    def test_eval_csv_columns_order_and_sumo_row(self):
        self.standard_sweep()
        written, err = quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        rows = read_rows(os.path.join(self.tmp, "out", "eval.csv"))
        self.assertEqual(rows[0], "controller,seed,density,episodes,avg_reward,collision_rate,avg_accel,avg_speed,"
                                  "avg_jerk,lane_changes".split(","))
        keys = [(r[0], r[1], r[2]) for r in rows[1:]]
        expected = [(c, str(s), str(d)) for c, seeds in (("a_pasac", (1, 2, 10)), ("b_pidlag", (1, 10)))
                    for s in seeds for d in (10, 15, 18)] + [("sumo", "", str(d)) for d in (10, 15, 18)]
        self.assertEqual(keys, expected)  # seed 10 after 2 and density 10 before 15: numeric order
        # Values pass through unchanged from each run's eval.csv.
        source = read_rows(os.path.join(self.sweep, "runs", "b_pidlag_s10", "eval", "eval.csv"))
        got = {r[2]: r[3:] for r in rows[1:] if r[0] == "b_pidlag" and r[1] == "10"}
        self.assertEqual(got, {r[0]: r[2:] for r in source[1:]})
        self.assertEqual([os.path.relpath(p, os.path.join(self.tmp, "out")) for p in written],
                         ["eval.csv", "summary.csv", "summary.md", "lagrangian.csv", "training_curves.png",
                          os.path.join("curves", "lagrangian.png")])

    def test_summary_means_totals_and_intervals(self):
        self.standard_sweep()
        quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        per_seed = read_dicts(os.path.join(self.tmp, "out", "eval.csv"))
        summary = read_dicts(os.path.join(self.tmp, "out", "summary.csv"))
        self.assertEqual(list(summary[0].keys()), summary_columns())
        self.assertEqual([(s["density"], s["controller"]) for s in summary],
                         [(str(d), c) for d in (10, 15, 18) for c in ("a_pasac", "b_pidlag", "sumo")])
        for s in summary:
            seeds = [r for r in per_seed if r["controller"] == s["controller"] and r["density"] == s["density"]]
            self.assertEqual(int(s["seeds"]), len(seeds))
            self.assertEqual(int(s["episodes_total"]), sum(int(r["episodes"]) for r in seeds))
            self.assertEqual(int(s["collisions_total"]),
                             sum(round(float(r["collision_rate"]) * int(r["episodes"])) for r in seeds))
            for m in METRICS:
                values = [float(r[m]) for r in seeds]
                mean, lo, hi = (float(s[f"{m}_{p}"]) for p in ("mean", "lo", "hi"))
                self.assertAlmostEqual(mean, sum(values) / len(values), places=8)
                self.assertTrue(min(values) <= lo <= mean <= hi <= max(values), (s["controller"], m, values))
                if len(set(values)) == 1:
                    self.assertEqual((lo, hi), (values[0], values[0]))
                else:
                    self.assertLess(lo, hi)

    def test_collision_totals_round_each_seed(self):
        # 7 of 300 as agent eval prints it (6 digits): 0.0233333 * 300 = 6.99999; 0.57 * 100 = 56.999... in
        # floating point: 7 and 57 collisions, not 6 and 56.
        for seed, episodes, rate in ((1, 300, 0.0233333), (2, 400, 0.0025), (3, 400, 0.005)):
            write_run(self.sweep, f"p_s{seed}", "p", seed, {15: (episodes, 0.0, rate, 0.1, 14.0, 1.0, 100)})
        write_run(self.sweep, "q_s1", "q", 1, {15: (100, 0.0, 0.57, 0.1, 14.0, 1.0, 100)})
        quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        summary = {s["controller"]: s for s in read_dicts(os.path.join(self.tmp, "out", "summary.csv"))}
        self.assertEqual((summary["p"]["collisions_total"], summary["p"]["episodes_total"]), ("10", "1100"))
        self.assertEqual((summary["q"]["collisions_total"], summary["q"]["episodes_total"]), ("57", "100"))
        md = read_text(os.path.join(self.tmp, "out", "summary.md"))
        self.assertIn("| p | 3 | 10 / 1100 |", md)
        self.assertIn("| q | 1 | 57 / 100 | 0.0000 | 57.00% |", md)  # one seed: the value alone, rate in %

    def test_same_input_gives_identical_files_wherever_it_lies(self):
        self.standard_sweep()
        quiet_collect(self.sweep, os.path.join(self.tmp, "out1"))
        moved = os.path.join(self.tmp, "elsewhere", "sweep_copy")
        shutil.copytree(self.sweep, moved)
        quiet_collect(moved, os.path.join(self.tmp, "out2"))
        for name in ("eval.csv", "summary.csv", "summary.md"):
            self.assertTrue(filecmp.cmp(os.path.join(self.tmp, "out1", name), os.path.join(self.tmp, "out2", name),
                                        shallow=False), name)

    def test_a_cell_does_not_depend_on_the_other_runs(self):
        self.standard_sweep()
        quiet_collect(self.sweep, os.path.join(self.tmp, "out1"))
        write_run(self.sweep, "c_s1", "c_other", 1, {15: metric_values(random.Random(1))})
        write_run(self.sweep, "c_s2", "c_other", 2, {15: metric_values(random.Random(2))})
        quiet_collect(self.sweep, os.path.join(self.tmp, "out2"))

        def cells(name):
            rows = read_dicts(os.path.join(self.tmp, name, "summary.csv"))
            return {(r["controller"], r["density"]): r for r in rows}

        before, after = cells("out1"), cells("out2")
        self.assertEqual(set(after) - set(before), {("c_other", "15")})
        for key, row in before.items():
            self.assertEqual(after[key], row)

    def test_unevaluated_runs_are_skipped_and_reported(self):
        self.standard_sweep()
        write_run(self.sweep, "b_pidlag_s3", "b_pidlag", 3, {})  # eval.csv with the header only
        os.makedirs(os.path.join(self.sweep, "runs", "half_made"))  # no run.json yet
        _, err = quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        rows = read_rows(os.path.join(self.tmp, "out", "eval.csv"))
        self.assertNotIn(("b_pidlag", "2"), {(r[0], r[1]) for r in rows})
        self.assertNotIn(("b_pidlag", "3"), {(r[0], r[1]) for r in rows})
        md = read_text(os.path.join(self.tmp, "out", "summary.md"))
        section = md[md.index("## collect"):]
        self.assertIn("`b_pidlag_s2`: not evaluated (no eval/eval.csv)", section)
        self.assertIn("`b_pidlag_s3`: not evaluated (eval/eval.csv has no rows)", section)
        self.assertIn("`half_made`: no run.json", section)
        self.assertIn("b_pidlag_s2: not evaluated", err)
        summary = {(s["controller"], s["density"]): s
                   for s in read_dicts(os.path.join(self.tmp, "out", "summary.csv"))}
        self.assertEqual(summary[("b_pidlag", "15")]["seeds"], "2")

    def test_state_json_decides_when_the_sweep_tool_wrote_one(self):
        rng = random.Random(5)
        done = write_run(self.sweep, "x_s1", "x", 1, {d: metric_values(rng) for d in (10, 15)})
        busy = write_run(self.sweep, "x_s2", "x", 2, {10: metric_values(rng)})  # density 15 still running
        failed = write_run(self.sweep, "x_s3", "x", 3, {10: metric_values(rng)})
        for run_dir, state in ((done, {"state": "done"}), (busy, {"state": "evaluating"}),
                               (failed, {"state": "failed", "reason": "evaluation exited with 1: bridge lost"})):
            with open(os.path.join(run_dir, "state.json"), "w") as f:
                json.dump(state, f)
        _, err = quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        self.assertEqual({r[1] for r in read_rows(os.path.join(self.tmp, "out", "eval.csv"))[1:]}, {"1"})
        md = read_text(os.path.join(self.tmp, "out", "summary.md"))
        self.assertIn("`x_s2`: not evaluated (state: evaluating)", md)
        self.assertIn("`x_s3`: not evaluated (state: failed: evaluation exited with 1: bridge lost)", md)
        with open(os.path.join(done, "state.json"), "w") as f:
            f.write("{")
        with self.assertRaisesRegex(CollectError, r"x_s1/state.json: cannot read JSON"):
            quiet_collect(self.sweep, os.path.join(self.tmp, "out"))

    def test_markdown_has_paper_rows_and_intervals(self):
        self.standard_sweep()
        quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        md = read_text(os.path.join(self.tmp, "out", "summary.md"))
        paper = read_dicts(PAPER_RESULTS)
        self.assertEqual({p["controller"] for p in paper}, {"paper_pasac_pidlag", "paper_pasac"})
        for density in ("10", "15", "18"):
            table = md[md.index(f"## {density} veh/km"):].split("\n\n")[1]
            self.assertIn("| paper_pasac_pidlag | paper |", table)
            self.assertIn("| paper_pasac | paper |", table)
            self.assertRegex(table, r"\n\| sumo \| none \(one run\) \| \d+ / 400 \| -?\d\.\d{4} \|")  # no seed, no interval
            line = next(x for x in table.splitlines() if x.startswith("| a_pasac |"))
            self.assertRegex(line, r"^\| a_pasac \| 3 \| \d+ / 1200 \| -?\d\.\d{4} \[-?\d\.\d{4}, -?\d\.\d{4}\] \| "
                                   r"\d+\.\d\d% \[\d+\.\d\d%, \d+\.\d\d%\] \|")
        table15 = md[md.index("## 15 veh/km"):].split("\n\n")[1]
        self.assertIn("| paper_pasac_pidlag | paper |  | 0.0053 | 0.00% | 0.078 | 14.36 | 0.315 | 137.0 |", table15)


class BadInputTest(TempDirTest):
    def run_main(self, *args):
        err, out = io.StringIO(), io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            code = collect.main([self.sweep, *args])
        return code, err.getvalue()

    def test_malformed_run_json_is_named(self):
        run_dir = write_run(self.sweep, "x_s1", "x", 1, {15: metric_values(random.Random(1))})
        with open(os.path.join(run_dir, "run.json"), "w") as f:
            f.write('{"id": "x_s1", "label": "x", "seed": "one", "kind": "policy"}')
        code, err = self.run_main()
        self.assertEqual(code, 1)
        self.assertIn(os.path.join("x_s1", "run.json"), err)
        self.assertIn("'seed' must be an integer", err)
        cases = [('{"id": "x_s1", ', "cannot read JSON"),
                 ('[1, 2]', "expected a JSON object, got list"),
                 ('{"id": "x_s9", "label": "x", "seed": 1, "kind": "policy"}',
                  "'id' is 'x_s9' but the folder is 'x_s1'"),
                 ('{"id": "x_s1", "label": "x", "seed": 1, "kind": "human"}',
                  "'kind' must be one of policy, sumo_driver"),
                 ('{"id": "x_s1", "label": "", "seed": 1, "kind": "policy"}', "'label' must be a non-empty string"),
                 ('{"id": "x_s1", "label": "x", "seed": 3, "kind": "sumo_driver"}', "a sumo_driver run has seed null")]
        for text, message in cases:
            with open(os.path.join(run_dir, "run.json"), "w") as f:
                f.write(text)
            code, err = self.run_main()
            self.assertEqual(code, 1, text)
            self.assertIn(message, err)

    def test_bad_eval_csv_is_named(self):
        run_dir = write_run(self.sweep, "x_s1", "x", 1, {15: metric_values(random.Random(1))})
        path = os.path.join(run_dir, "eval", "eval.csv")
        cases = [("density,controller,episodes\n15,x,400\n", "header must hold"),
                 (EVAL_HEADER + ",avg_cost\n15,x,400,0.1,0.01,0.1,14,1,100,high\n", "column 'avg_cost': not a number"),
                 (EVAL_HEADER + ",avg_cost\n15,x,400,0.1,0.01,0.1,14,1,100\n", "9 cells, expected 10"),
                 (EVAL_HEADER + "\n15,x,400,0.1,0.01,0.1,abc,1,100\n", "column 'avg_speed': not a number: 'abc'"),
                 (EVAL_HEADER + "\n15,x,0,0.1,0.01,0.1,14,1,100\n", "'episodes' must be positive"),
                 (EVAL_HEADER + "\n15,x,400,0.1,1.5,0.1,14,1,100\n", "'collision_rate' must be in [0, 1]"),
                 (EVAL_HEADER + "\n15,x,400,0.1,0.01,0.1,14,1,100\n15.0,x,400,0.1,0.01,0.1,14,1,100\n",
                  "density 15 appears twice"),
                 (EVAL_HEADER + "\n15,x,400,0.1,0.01,0.1,14,1,100\n10,sumo,400,0.1,0.01,0.1,14,1,100\n",
                  "holds controllers sumo, x")]
        for text, message in cases:
            with open(path, "w") as f:
                f.write(text)
            code, err = self.run_main()
            self.assertEqual(code, 1, text)
            self.assertIn(os.path.join("x_s1", "eval", "eval.csv"), err)
            self.assertIn(message, err)
        self.assertFalse(os.path.exists(os.path.join(self.sweep, "collected", "eval.csv")))

    def test_duplicate_seed_missing_folder_and_unknown_controller(self):
        write_run(self.sweep, "x_s1", "x", 1, {15: metric_values(random.Random(1))})
        write_run(self.sweep, "x_s1_again", "x", 1, {15: metric_values(random.Random(2))})
        code, err = self.run_main()
        self.assertEqual(code, 1)
        self.assertIn("'x_s1' and 'x_s1_again' are both reported as 'x' seed 1", err)
        shutil.rmtree(os.path.join(self.sweep, "runs", "x_s1_again"))
        code, err = self.run_main("--controllers", "x,nope")
        self.assertEqual(code, 1)
        self.assertIn("no run has label nope", err)
        code, err = collect.main([os.path.join(self.tmp, "missing")]), None
        self.assertEqual(code, 1)


class WithoutMatplotlibTest(TempDirTest):
    def test_tables_without_matplotlib(self):
        self.standard_sweep()
        out = os.path.join(self.tmp, "out")
        code = ("import sys; sys.modules['matplotlib'] = None; from sweep import collect; "
                "sys.exit(collect.main(sys.argv[1:]))")
        done = subprocess.run([sys.executable, "-c", code, self.sweep, "--out", out],
                              capture_output=True, text=True, timeout=120)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertEqual(sorted(os.listdir(out)), ["eval.csv", "lagrangian.csv", "summary.csv", "summary.md"])
        self.assertIn("training curves not drawn: import of matplotlib halted",
                      read_text(os.path.join(out, "summary.md")))
        quiet_collect(self.sweep, os.path.join(self.tmp, "with"))
        for name in ("eval.csv", "summary.csv"):
            self.assertTrue(filecmp.cmp(os.path.join(out, name), os.path.join(self.tmp, "with", name), shallow=False))


class CurvesTest(TempDirTest):
    def test_mean_and_band_on_the_common_grid(self):
        a = {"return": ([0, 100, 200], [0.0, 10.0, 20.0])}
        b = {"return": ([50, 150, 300], [5.0, 25.0, 55.0])}
        grid, mean, low, high = plot_seed_curves.on_grid([a, b], "return")
        self.assertEqual((grid[0], grid[-1]), (50, 200))  # the steps both seeds cover
        for x, m, lo, hi in zip(grid, mean, low, high):
            ya, yb = x / 10.0, 5.0 + (x - 50) / 5.0
            self.assertAlmostEqual(m, (ya + yb) / 2)
            self.assertAlmostEqual(lo, min(ya, yb))
            self.assertAlmostEqual(hi, max(ya, yb))
        self.assertIsNone(plot_seed_curves.on_grid([a, b], "lambda"))

    def test_png_is_written_with_every_label_and_subset(self):
        import matplotlib.image
        self.standard_sweep()
        written, _ = quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        png = os.path.join(self.tmp, "out", "training_curves.png")
        self.assertIn(png, written)
        self.assertGreater(os.path.getsize(png), 20_000)
        pixels = matplotlib.image.imread(png)[:, :, :3]

        def share_of(rgb):
            """Share of pixels within a small distance of colour rgb (0..1 floats)."""
            near = ((abs(pixels - rgb) < 0.06).all(axis=2))
            return near.mean()

        c0, c1 = (0x1f / 255, 0x77 / 255, 0xb4 / 255), (0xff / 255, 0x7f / 255, 0x0e / 255)
        self.assertGreater(share_of(c0), 0.002)  # a_pasac's lines
        self.assertGreater(share_of(c1), 0.002)  # b_pidlag's lines
        self.assertLess(share_of((1.0, 1.0, 1.0)), 0.97)
        runs, _ = read_runs(self.sweep)
        out = os.path.join(self.tmp, "subset.png")
        plotted, missing = plot_seed_curves.plot_runs(runs, out, ["b_pidlag"])
        self.assertEqual((plotted, missing), (["b_pidlag"], []))
        pixels = matplotlib.image.imread(out)[:, :, :3]
        self.assertGreater(share_of(c0), 0.002)  # the one label gets the first colour
        self.assertLess(share_of(c1), 0.0005)

    def test_a_training_being_written_and_a_broken_one(self):
        self.standard_sweep()
        for name in ("episodes.csv", "progress.csv"):  # the last line only half written
            with open(os.path.join(self.sweep, "runs", "a_pasac_s1", "train", name), "a") as f:
                f.write("60,61")
        train = os.path.join(self.sweep, "runs", "a_pasac_s1", "train")
        curves = plot_seed_curves.seed_curves(train, 20)
        self.assertEqual(len(curves["return"][0]), 60)
        self.assertEqual(len(curves["lambda"][0]), 6)
        path = os.path.join(self.sweep, "runs", "b_pidlag_s1", "train", "episodes.csv")
        with open(path) as f:
            lines = f.readlines()
        lines[5] = "5,600,127.0.0.1:1,5,100,oops,0,1,0,0,1,10,0.1\n"
        with open(path, "w") as f:
            f.writelines(lines)
        _, _ = quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        md = read_text(os.path.join(self.tmp, "out", "summary.md"))
        self.assertIn("`b_pidlag_s1`: no training curve (", md)
        self.assertIn("(train/episodes.csv: episode row 5: bad or missing column", md)
        self.assertNotIn("`a_pasac_s1`: no training curve", md)

    def test_finished_seeds_are_drawn_alone_and_the_legend_counts_the_running_ones(self):
        self.standard_sweep()
        for seed in (1, 2):
            write_run(self.sweep, f"c_new_s{seed}", "c_new", seed, train_shape=lambda s: -50.0)
        for run_id, state in (("a_pasac_s1", "training"), ("a_pasac_s2", "done"), ("b_pidlag_s2", "evaluating"),
                              ("c_new_s1", "training"), ("c_new_s2", "training")):
            with open(os.path.join(self.sweep, "runs", run_id, "state.json"), "w") as f:
                json.dump({"state": state}, f)
        # a_pasac_s1 stopped early: drawn, it would cut a_pasac's grid at its last episode
        path = os.path.join(self.sweep, "runs", "a_pasac_s1", "train", "episodes.csv")
        with open(path) as f:
            lines = f.readlines()
        with open(path, "w") as f:
            f.writelines(lines[:11])
        seen = {}
        original = plot_seed_curves.plot_groups
        plot_seed_curves.plot_groups = lambda groups, out_png, **kw: seen.update(
            {label: (kw["legends"][label], plot_seed_curves.on_grid(seeds, "return")[0][-1])
             for label, seeds in groups.items()})
        self.addCleanup(setattr, plot_seed_curves, "plot_groups", original)
        runs, _ = read_runs(self.sweep)
        plot_seed_curves.plot_runs(runs, os.path.join(self.tmp, "c.png"))
        # a run without state.json (a_pasac_s10) counts as finished, one still evaluating as running
        self.assertEqual(seen, {"a_pasac": ("a_pasac (2 seeds; 1 more still running, not drawn)", 6000),
                                "b_pidlag": ("b_pidlag (2 seeds; 1 more still running, not drawn)", 6000),
                                "c_new": ("c_new (2 seeds, 2 still running)", 6000)})

    def test_curves_draw_the_listed_controllers_together_and_each_other_beside_the_first(self):
        self.standard_sweep()
        for seed in (1, 2):
            write_run(self.sweep, f"c_variant_s{seed}", "c_variant", seed, {15: metric_values(random.Random(seed))},
                      train_shape=lambda s: -100.0 + s / 100)
        out = os.path.join(self.tmp, "out")
        os.makedirs(os.path.join(out, "curves"))
        stale = os.path.join(out, "curves", "renamed_away.png")
        with open(stale, "wb") as f:
            f.write(b"old figure")
        seen = {}
        original = plot_seed_curves.plot_groups
        plot_seed_curves.plot_groups = lambda groups, out_png, **kw: seen.update(
            {os.path.relpath(out_png, out): (list(groups), kw.get("title", ""))})
        self.addCleanup(setattr, plot_seed_curves, "plot_groups", original)
        # a listed controller without runs yet (not_yet) is passed over
        written, err = quiet_collect(self.sweep, out, curves=["b_pidlag", "not_yet"])
        self.assertEqual(seen["training_curves.png"][0], ["b_pidlag"])
        self.assertEqual(seen[os.path.join("curves", "a_pasac.png")],
                         (["b_pidlag", "a_pasac"], "Training of a_pasac against b_pidlag, mean over seeds (band: min-max)"))
        self.assertEqual(seen[os.path.join("curves", "c_variant.png")][0], ["b_pidlag", "c_variant"])
        self.assertEqual(len(seen), 3)  # no figure of b_pidlag alone, none of SUMO's driver
        for name in ("training_curves.png", "curves/a_pasac.png", "curves/c_variant.png"):
            self.assertIn(os.path.join(out, name), written)
        self.assertFalse(os.path.exists(stale))
        self.assertIn("renamed_away.png (no controller draws it now)", err)
        # with controllers (the command line's subset) curves are ignored: one figure, nothing in curves/
        seen.clear()
        quiet_collect(self.sweep, out, controllers=["a_pasac"], curves=["b_pidlag"])
        self.assertEqual(list(seen), ["training_curves.png"])
        self.assertEqual(seen["training_curves.png"][0], ["a_pasac"])

    def test_curves_with_none_of_their_controllers_trained_draw_the_others_alone(self):
        self.standard_sweep()
        out = os.path.join(self.tmp, "out")
        written, _ = quiet_collect(self.sweep, out, curves=["not_yet"])
        self.assertNotIn(os.path.join(out, "training_curves.png"), written)
        self.assertIn(os.path.join(out, "curves", "a_pasac.png"), written)
        self.assertGreater(os.path.getsize(os.path.join(out, "curves", "b_pidlag.png")), 20_000)
        self.assertIn("training curves not drawn: no run of not_yet has a train/episodes.csv",
                      read_text(os.path.join(out, "summary.md")))

    def test_runs_without_train_folder_are_reported(self):
        self.standard_sweep()
        shutil.rmtree(os.path.join(self.sweep, "runs", "a_pasac_s2", "train"))
        _, _ = quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        md = read_text(os.path.join(self.tmp, "out", "summary.md"))
        self.assertIn("`a_pasac_s2`: no training curve (no train/episodes.csv)", md)
        self.assertNotIn("`sumo`: no training curve", md)


TRACE_HEADER = "episode,seed,step,sim_time_s,v_ego,a_ego,d_F0,lane_change_executed,collided"


def write_trace(run_dir, label, density, episodes):
    """eval/traces/<label>_d<density>.csv and eval/eval_episodes.csv rows for {episode: (steps, lane change
    step or None, collides)}: a 0.1 s step, the collision (if any) on the last step."""
    traces = os.path.join(run_dir, "eval", "traces")
    os.makedirs(traces, exist_ok=True)
    with open(os.path.join(traces, f"{label}_d{density}.csv"), "w") as f:
        f.write(TRACE_HEADER + "\n")
        for ep, (steps, change_at, collides) in sorted(episodes.items()):
            for k in range(steps + 1):
                crash = int(collides and k == steps)
                f.write(f"{ep},{1000 + ep},{k},{0.1 * (k + 1):.1f},14,0.1,{40 - 0.1 * k},{int(k == change_at)},"
                        f"{crash}\n")
    path = os.path.join(run_dir, "eval", "eval_episodes.csv")
    new = not os.path.exists(path)
    with open(path, "a") as f:
        if new:
            f.write("density,controller,episode,seed,steps,return,cost,collided,truncated,lane_changes,"
                    "avg_speed_mps,avg_jerk_mps3\n")
        for ep, (steps, change_at, collides) in sorted(episodes.items()):
            f.write(f"{density},{label},{ep},{1000 + ep},{steps},0,0,{int(collides)},{int(not collides)},"
                    f"{int(change_at is not None)},14,0.3\n")


class EpisodeFiguresTest(TempDirTest):
    def test_pick_kinds_and_the_lane_change_window(self):
        run_dir = os.path.join(self.tmp, "r")
        # episode 0: no event; 1: lane change at 3 s then a collision at 8.1 s (5.1 s later: following);
        # 2: lane change at 6 s, collision at 8.1 s; 3: lane change, no collision.
        write_trace(run_dir, "x", 15, {0: (80, None, False), 1: (80, 29, True), 2: (80, 59, True),
                                       3: (80, 10, False)})
        episodes = plot_episode.read_episodes(os.path.join(run_dir, "eval", "traces", "x_d15.csv"))
        self.assertEqual(plot_episode.pick_episode(episodes, "lane_change"), 1)
        self.assertEqual(plot_episode.pick_episode(episodes, "collision"), 1)
        self.assertEqual(plot_episode.pick_episode(episodes, "collision_following", 5.0), 1)
        self.assertEqual(plot_episode.pick_episode(episodes, "collision_after_lane_change", 5.0), 2)
        self.assertEqual(plot_episode.pick_episode(episodes, "collision_after_lane_change", 5.2), 1)
        self.assertIsNone(plot_episode.pick_episode({0: episodes[0], 3: episodes[3]}, "collision"))

    def test_first_seed_training_density_first_and_only_collided_traces_read(self):
        self.standard_sweep()
        runs = {r.run_id: r for r in read_runs(self.sweep)[0]}
        s1, s10 = (os.path.join(self.sweep, "runs", f"a_pasac_s{k}") for k in (1, 10))
        write_trace(s10, "a_pasac", 10, {0: (50, 20, False), 7: (60, None, True)})
        write_trace(s1, "a_pasac", 10, {0: (50, 20, False)})
        write_trace(s1, "a_pasac", 15, {0: (50, None, False), 5: (40, 38, True)})
        write_trace(s1, "a_pasac", 18, {0: (50, None, False)})
        with open(os.path.join(s1, "eval", "traces", "a_pasac_d18.csv"), "a") as f:
            f.write("9,1009,0,0.1,14,0,40,0,1\n")  # a collision eval_episodes.csv does not list: not read
        ordered = [runs["a_pasac_s10"], runs["a_pasac_s1"], runs["a_pasac_s2"]]
        ordered.sort(key=lambda r: r.seed)
        run, density, ep, _ = episode_figures.find_episode(ordered, "lane_change")
        self.assertEqual((run.seed, density, ep), (1, "15", 5))  # 15 veh/km before 10, where episode 0 has one
        run, density, ep, _ = episode_figures.find_episode(ordered, "collision_after_lane_change")
        self.assertEqual((run.seed, density, ep), (1, "15", 5))
        run, density, ep, _ = episode_figures.find_episode(ordered, "collision_following")
        self.assertEqual((run.seed, density, ep), (10, "10", 7))

    def test_collect_draws_the_figures_and_names_the_missing_ones(self):
        self.standard_sweep()
        write_trace(os.path.join(self.sweep, "runs", "a_pasac_s1"), "a_pasac", 15,
                    {0: (50, 20, False), 3: (40, None, True)})
        written, _ = quiet_collect(self.sweep, os.path.join(self.tmp, "out"))
        episodes = os.path.join(self.tmp, "out", "episodes")
        self.assertEqual(sorted(os.listdir(episodes)), ["a_pasac_collision_following.png", "a_pasac_lane_change.png"])
        for name in os.listdir(episodes):
            self.assertIn(os.path.join(episodes, name), written)
            self.assertGreater(os.path.getsize(os.path.join(episodes, name)), 20_000)
        md = read_text(os.path.join(self.tmp, "out", "summary.md"))
        # The reason names the runs looked in and those without traces to look in (a clone has none).
        self.assertIn("`a_pasac`: no figure of a collision after a lane change: no such episode in the traces of "
                      "a_pasac_s1, and no eval/traces in a_pasac_s2, a_pasac_s10", md)
        self.assertIn("`b_pidlag`: no figure of a lane change: no eval/traces in b_pidlag_s1, b_pidlag_s10", md)
        self.assertNotIn("`b_pidlag`: no figure of a lane change: no such episode", md)

    def test_a_clone_without_traces_keeps_the_figures_it_cannot_draw_again(self):
        self.standard_sweep()
        s1 = os.path.join(self.sweep, "runs", "a_pasac_s1")
        write_trace(s1, "a_pasac", 15, {0: (50, 20, False), 3: (40, None, True)})
        out = os.path.join(self.tmp, "out")
        quiet_collect(self.sweep, out)
        episodes = os.path.join(out, "episodes")
        figure = os.path.join(episodes, "a_pasac_lane_change.png")
        self.assertEqual(episode_figures.figure_source(figure), "a_pasac_s1")
        with open(figure, "rb") as f:
            before = f.read()
        shutil.rmtree(os.path.join(s1, "eval", "traces"))  # what a clone has: traces are not committed
        write_trace(os.path.join(self.sweep, "runs", "a_pasac_s2"), "a_pasac", 15, {1: (50, 20, False)})
        legacy = os.path.join(episodes, "b_pidlag_lane_change.png")
        plot_episode.draw([{"sim_time_s": "0", "v_ego": "1", "a_ego": "0", "d_F0": "5", "lane_change_executed": "0",
                           "collided": "0"}], "no source", legacy)
        self.assertEqual(episode_figures.figure_source(legacy), "")
        written, _ = quiet_collect(self.sweep, out)
        with open(figure, "rb") as f:
            self.assertEqual(f.read(), before)  # seed 1's figure stays: seed 2's traces would give another
        self.assertNotIn(figure, written)
        self.assertTrue(os.path.isfile(legacy))  # drawn before figures named their run; b's runs have no traces
        self.assertEqual(sorted(os.listdir(episodes)), ["a_pasac_collision_following.png", "a_pasac_lane_change.png",
                                                        "b_pidlag_lane_change.png"])
        md = read_text(os.path.join(out, "summary.md"))
        self.assertIn("`a_pasac`: the figure of a lane change is kept, not drawn again: no eval/traces in a_pasac_s1",
                      md)
        write_trace(s1, "a_pasac", 15, {2: (50, 20, False)})  # traces back (eval.sh again): drawn again
        written, _ = quiet_collect(self.sweep, out)
        self.assertIn(figure, written)


class PoliciesTest(TempDirTest):
    def write_policies(self):
        """A policy.lcp with distinct bytes in every policy run's train/; returns {run_id: bytes}."""
        data = {}
        for name in sorted(os.listdir(os.path.join(self.sweep, "runs"))):
            train = os.path.join(self.sweep, "runs", name, "train")
            if os.path.isdir(train):
                data[name] = POLICY_MAGIC + name.encode() * 50
                with open(os.path.join(train, "policy.lcp"), "wb") as f:
                    f.write(data[name])
        return data

    def test_evaluated_runs_policies_are_copied_by_label_and_seed(self):
        self.standard_sweep()
        data = self.write_policies()
        policies = os.path.join(self.tmp, "policies")
        written, _ = quiet_collect(self.sweep, os.path.join(self.tmp, "out"), policies_dir=policies)
        expected = {f"{label}_s{seed}.lcp": f"{label}_s{seed}" for label in ("a_pasac", "b_pidlag")
                    for seed in (1, 2, 10) if (label, seed) != ("b_pidlag", 2)}  # b_pidlag_s2 is not evaluated
        self.assertEqual(sorted(os.listdir(policies)), sorted(expected))
        for name, run_id in expected.items():
            self.assertIn(os.path.join(policies, name), written)
            with open(os.path.join(policies, name), "rb") as f:
                self.assertEqual(f.read(), data[run_id])
        again, _ = quiet_collect(self.sweep, os.path.join(self.tmp, "out"), policies_dir=policies)
        self.assertFalse([p for p in again if p.startswith(policies)])  # unchanged files are not rewritten

    def test_a_run_reported_as_another_controller_moves_its_rows_curve_and_policy(self):
        self.standard_sweep()
        rng = random.Random(3)
        write_run(self.sweep, "b_pilot_s3", "b_pilot", 3, {d: metric_values(rng) for d in (10, 15, 18)},
                  train_shape=lambda s: 5.0 + s / 1000)
        data = self.write_policies()
        os.makedirs(os.path.join(self.sweep, "runs", "b_pilot_s3", "train"), exist_ok=True)
        data["b_pilot_s3"] = POLICY_MAGIC + b"pilot" * 40
        with open(os.path.join(self.sweep, "runs", "b_pilot_s3", "train", "policy.lcp"), "wb") as f:
            f.write(data["b_pilot_s3"])
        out, policies = os.path.join(self.tmp, "out"), os.path.join(self.tmp, "policies")
        quiet_collect(self.sweep, out, policies_dir=policies, report_as={"b_pilot_s3": "b_pidlag"})
        rows = read_dicts(os.path.join(out, "eval.csv"))
        self.assertFalse([r for r in rows if r["controller"] == "b_pilot"])
        pilot = read_rows(os.path.join(self.sweep, "runs", "b_pilot_s3", "eval", "eval.csv"))[1:]
        reported = [r for r in rows if r["controller"] == "b_pidlag" and r["seed"] == "3"]
        self.assertEqual([r["avg_reward"] for r in reported], [cells[3] for cells in pilot])
        summary = [s for s in read_dicts(os.path.join(out, "summary.csv")) if s["controller"] == "b_pidlag"]
        self.assertEqual({s["seeds"] for s in summary}, {"3"})  # seeds 1 and 10, and the pilot as seed 3
        with open(os.path.join(policies, "b_pidlag_s3.lcp"), "rb") as f:
            self.assertEqual(f.read(), data["b_pilot_s3"])
        self.assertNotIn("b_pilot_s3.lcp", os.listdir(policies))
        # Two runs reported as one controller's seed are refused by name.
        with self.assertRaises(CollectError) as e:
            quiet_collect(self.sweep, out, report_as={"a_pasac_s10": "b_pidlag"})
        self.assertIn("'a_pasac_s10' and 'b_pidlag_s10' are both reported as 'b_pidlag' seed 10", str(e.exception))
        err = subprocess.run([sys.executable, "-m", "sweep.collect", self.sweep, "--out", out,
                              "--report-as", "b_pilot_s3"], capture_output=True, text=True)
        self.assertEqual(err.returncode, 2)
        self.assertIn("expected RUN_ID=CONTROLLER", err.stderr)

    def test_renaming_a_controller_removes_its_old_figures_and_names_its_old_policy(self):
        self.standard_sweep()
        self.write_policies()
        write_trace(os.path.join(self.sweep, "runs", "b_pidlag_s1"), "b_pidlag", 15, {0: (50, 20, False)})
        out, policies = os.path.join(self.tmp, "out"), os.path.join(self.tmp, "policies")
        os.makedirs(policies)
        with open(os.path.join(policies, "hand_made_s1.lcp"), "wb") as f:
            f.write(POLICY_MAGIC + b"not a run's")
        quiet_collect(self.sweep, out, policies_dir=policies)
        episodes = os.path.join(out, "episodes")
        self.assertIn("b_pidlag_lane_change.png", os.listdir(episodes))
        _, err = quiet_collect(self.sweep, out, policies_dir=policies, report_as={"b_pidlag_s1": "b_new"})
        self.assertEqual(sorted(os.listdir(episodes)), ["b_new_lane_change.png"])
        self.assertIn(f"removed {os.path.join(episodes, 'b_pidlag_lane_change.png')}", err)
        old, new = os.path.join(policies, "b_pidlag_s1.lcp"), os.path.join(policies, "b_new_s1.lcp")
        self.assertIn(f"{old} holds the policy of run b_pidlag_s1, copied now as {new}", err)
        self.assertTrue(os.path.isfile(old))  # named, not deleted
        self.assertNotIn("hand_made_s1.lcp", err)
        self.assertNotIn("a_pasac_s1.lcp holds", err)
        quiet_collect(self.sweep, out, controllers=["a_pasac"], report_as={"b_pidlag_s1": "b_new"})
        self.assertEqual(sorted(os.listdir(episodes)), ["b_new_lane_change.png"])  # a subset removes nothing

    def test_a_foreign_or_missing_policy_is_named_and_nothing_is_half_written(self):
        self.standard_sweep()
        self.write_policies()
        bad = os.path.join(self.sweep, "runs", "b_pidlag_s10", "train", "policy.lcp")
        with open(bad, "wb") as f:
            f.write(b"LCCHECKP" + b"x" * 100)
        policies = os.path.join(self.tmp, "policies")
        with self.assertRaises(CollectError) as e:
            quiet_collect(self.sweep, os.path.join(self.tmp, "out"), policies_dir=policies)
        self.assertIn(bad, str(e.exception))
        self.assertIn("not an exported policy", str(e.exception))
        os.remove(bad)
        with self.assertRaises(CollectError) as e:
            quiet_collect(self.sweep, os.path.join(self.tmp, "out"), policies_dir=policies)
        self.assertIn("cannot read the run's policy", str(e.exception))
        self.assertFalse([n for n in os.listdir(policies) if n.endswith(".tmp")])


class CommittedResultsTest(TempDirTest):
    """The committed runs and evaluation (results/) in a sweep layout: one seed each."""

    def test_results_folder(self):
        results = os.path.join(ROOT, "results")
        rows = read_rows(os.path.join(results, "eval.csv"))
        labels = sorted({r[1] for r in rows[1:]})
        for label in labels:
            run_dir = write_run(self.sweep, label if label == "sumo" else f"{label}_s1", label,
                                None if label == "sumo" else 1)
            os.makedirs(os.path.join(run_dir, "eval"))
            with open(os.path.join(run_dir, "eval", "eval.csv"), "w", newline="") as f:
                csv.writer(f, lineterminator="\n").writerows([rows[0]] + [r for r in rows[1:] if r[1] == label])
            if label != "sumo":
                shutil.copytree(os.path.join(results, "runs", label), os.path.join(run_dir, "train"))
        written, _ = quiet_collect(self.sweep, os.path.join(self.tmp, "out"), controllers=["pasac_pidlag", "pasac"])
        got = read_rows(os.path.join(self.tmp, "out", "eval.csv"))
        self.assertEqual(sorted((r[0], r[2], r[3:]) for r in got[1:]),
                         sorted((r[1], r[0], r[2:]) for r in rows[1:]))
        self.assertTrue(all(r[1] == ("" if r[0] == "sumo" else "1") for r in got[1:]))
        summary = read_dicts(os.path.join(self.tmp, "out", "summary.csv"))
        self.assertEqual(len(summary), len(rows) - 1)
        for s in summary:  # one seed: mean and interval are the value itself
            self.assertEqual(s["avg_reward_lo"], s["avg_reward_hi"])
            self.assertEqual(s["avg_reward_mean"], s["avg_reward_lo"])
        png = os.path.join(self.tmp, "out", "training_curves.png")
        self.assertIn(png, written)
        self.assertGreater(os.path.getsize(png), 50_000)


if __name__ == "__main__":
    unittest.main()
