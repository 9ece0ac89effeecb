#!/usr/bin/python3
"""plots/ablation_table.py on eval.csv tables that sweep/collect.py writes from tiny run folders made here."""
import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

from plots import ablation_table
from sweep import collect


EVAL_HEADER = "density,controller,episodes,avg_reward,collision_rate,avg_accel,avg_speed,avg_jerk,lane_changes\n"


class AblationTableTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ablation_table_test_")
        self.addCleanup(shutil.rmtree, self.tmp)
        self.sweep = os.path.join(self.tmp, "sweep")
        self.out = os.path.join(self.tmp, "collected")

    def run_folder(self, label, seed, rows):
        """A finished run: rows {density: (reward, collisions of 400, speed, jerk)}."""
        d = os.path.join(self.sweep, "runs", f"{label}_s{seed}")
        os.makedirs(os.path.join(d, "eval"))
        with open(os.path.join(d, "run.json"), "w") as f:
            json.dump({"id": f"{label}_s{seed}", "label": label, "seed": seed, "kind": "policy"}, f)
        with open(os.path.join(d, "eval", "eval.csv"), "w") as f:
            f.write(EVAL_HEADER)
            for density, (reward, hits, speed, jerk) in rows.items():
                f.write(f"{density},{label},400,{reward},{hits / 400},0.1,{speed},{jerk},100\n")

    def collected(self):
        with contextlib.redirect_stderr(io.StringIO()):
            collect.collect(self.sweep, self.out)
        return self.out

    def row(self, text, first, density):
        """The cells of the row whose first cell starts with `first`, at a density."""
        for line in text.splitlines():
            cells = [c.strip() for c in line.strip("|").split("|")]
            if len(cells) > 2 and cells[0].startswith(first) and cells[1] == str(density):
                return cells
        self.fail(f"no row {first!r} at {density} in:\n{text}")

    def test_each_seed_is_compared_with_the_reference_of_the_same_seed(self):
        # The reference's seeds differ a lot; the ablation is 0.1 m/s^3 jerkier than the reference on each seed,
        # so the mean difference is +0.1 although the ablation's mean is under the reference's over all seeds.
        for seed, jerk in ((1, 0.2), (2, 0.6), (3, 0.9)):
            self.run_folder("rec", seed, {10: (0.05 * seed, 0, 15.0, jerk)})
        self.run_folder("rec_no_x", 1, {10: (0.03, 2, 15.5, 0.3)})
        self.run_folder("rec_no_x", 2, {10: (0.12, 0, 15.1, 0.7)})
        text = ablation_table.ablation_table(self.collected(), "rec")
        cells = self.row(text, "`rec_no_x`", 10)
        self.assertEqual(cells[2], "1, 2")
        self.assertEqual(cells[3], "2 / 800 (reference 0 / 800)")
        self.assertEqual(cells[4], "0.075 (+0.000; -0.020, +0.020)")
        self.assertEqual(cells[5], "15.30 (+0.30; +0.50, +0.10)")
        self.assertEqual(cells[6], "0.500 (+0.100; +0.100, +0.100)")
        ref = self.row(text, "`rec` (all its seeds)", 10)
        self.assertEqual((ref[2], ref[3], ref[6]), ("1, 2, 3", "0 / 1200", "0.567 [0.200, 0.900]"))

    def test_a_seed_without_a_reference_run_is_left_out_and_named(self):
        self.run_folder("rec", 1, {10: (0.05, 0, 15.0, 0.3), 15: (0.05, 0, 15.0, 0.3)})
        self.run_folder("rec_no_x", 1, {10: (0.01, 0, 15.0, 0.4), 15: (0.01, 0, 15.0, 0.4)})
        self.run_folder("rec_no_x", 4, {10: (9.0, 40, 30.0, 9.0), 15: (9.0, 40, 30.0, 9.0)})
        self.run_folder("rec_no_y", 1, {10: (0.05, 0, 15.0, 0.2), 15: (0.05, 0, 15.0, 0.2)})
        self.run_folder("other", 1, {10: (0.05, 0, 15.0, 0.2), 15: (0.05, 0, 15.0, 0.2)})
        text = ablation_table.ablation_table(self.collected(), "rec")
        self.assertEqual(self.row(text, "`rec_no_x`", 15)[2:4], ["1", "0 / 400 (reference 0 / 400)"])
        self.assertEqual(self.row(text, "`rec_no_x`", 15)[6], "0.400 (+0.100)")  # one seed: no per-seed list
        self.assertIn("`rec_no_x` seed(s) 4: no run of `rec` with that seed, left out.", text)
        self.assertEqual(self.row(text, "`rec_no_y`", 10)[6], "0.200 (-0.100)")
        self.assertNotIn("`other`", text)  # not a rec_no_* controller
        named = ablation_table.ablation_table(self.out, "rec", ["other"])
        self.assertIn("`other`", named)
        self.assertNotIn("`rec_no_x`", named)

    def test_bad_input_is_named(self):
        self.run_folder("rec", 1, {10: (0.05, 0, 15.0, 0.3)})
        self.run_folder("rec_no_x", 1, {10: (0.01, 0, 15.0, 0.4)})
        out = self.collected()
        with self.assertRaises(ablation_table.TableError) as e:
            ablation_table.ablation_table(out, "rec", ["rec_no_z"])
        self.assertIn("no rows of rec_no_z (controllers: rec, rec_no_x)", str(e.exception))
        with self.assertRaises(ablation_table.TableError) as e:
            ablation_table.ablation_table(out, "nobody")
        self.assertIn("no rows of the reference nobody", str(e.exception))
        path = os.path.join(out, "eval.csv")
        with open(path) as f:
            lines = f.read().splitlines()
        cells = lines[1].split(",")
        cells[lines[0].split(",").index("avg_jerk")] = "inf"
        lines[1] = ",".join(cells)
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        done = subprocess.run([sys.executable, "-m", "plots.ablation_table", out,
                               "--reference", "rec"], capture_output=True, text=True)
        self.assertEqual(done.returncode, 2)
        self.assertIn(f"{path}:2: avg_jerk is 'inf', not finite", done.stderr)


if __name__ == "__main__":
    unittest.main()
