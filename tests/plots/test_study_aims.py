#!/usr/bin/python3
"""plots/study_aims.py on tables that sweep/collect.py writes from tiny run folders made here."""
import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

from plots import study_aims
from sweep import collect


EVAL_HEADER = "density,controller,episodes,avg_reward,collision_rate,avg_accel,avg_speed,avg_jerk,lane_changes\n"
PAPER = ("controller,density,avg_reward,collision_rate,avg_accel,avg_speed,avg_jerk,lane_changes,note\n"
         "paper_pidlag,10,0.05,0,0.08,14.5,0.29,80,\npaper_pidlag,15,0.005,0,0.08,14.4,0.31,130,\n")


class StudyAimsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="study_aims_test_")
        self.addCleanup(shutil.rmtree, self.tmp)
        self.sweep = os.path.join(self.tmp, "sweep")
        self.paper = os.path.join(self.tmp, "paper.csv")
        with open(self.paper, "w") as f:
            f.write(PAPER)

    def run_folder(self, label, seed, rows):
        """A finished run: rows {density: (reward, collisions of 400, speed, jerk)}."""
        run_id = "sumo" if seed is None else f"{label}_s{seed}"
        d = os.path.join(self.sweep, "runs", run_id)
        os.makedirs(os.path.join(d, "eval"))
        with open(os.path.join(d, "run.json"), "w") as f:
            json.dump({"id": run_id, "label": label, "seed": seed,
                       "kind": "sumo_driver" if seed is None else "policy"}, f)
        with open(os.path.join(d, "eval", "eval.csv"), "w") as f:
            f.write(EVAL_HEADER)
            for density, (reward, hits, speed, jerk) in rows.items():
                f.write(f"{density},{label},400,{reward},{hits / 400},0.1,{speed},{jerk},100\n")

    def study(self, rec_seeds, pasac_reward=0.01, sumo_reward=-0.2):
        """rec_seeds: one {density: (reward, collisions, speed, jerk)} per seed of `rec`; returns the aims'
        (text, held, total) on the collected tables."""
        for seed, rows in enumerate(rec_seeds, start=1):
            self.run_folder("rec", seed, rows)
        for seed in (1, 2):
            self.run_folder("pasac", seed, {10: (pasac_reward, 0, 14.0, 0.4), 15: (pasac_reward, 0, 14.0, 0.4)})
        self.run_folder("sumo", None, {10: (sumo_reward, 0, 15.0, 0.1), 15: (sumo_reward, 0, 15.0, 0.1)})
        out = os.path.join(self.tmp, "collected")
        with contextlib.redirect_stderr(io.StringIO()):
            collect.collect(self.sweep, out)
        return study_aims.aims(out, "rec", "pasac", "sumo", "paper_pidlag", self.paper)

    def row(self, text, aim, density):
        """The cells of the table row of an aim at a density."""
        for line in text.splitlines():
            cells = [c.strip() for c in line.strip("|").split("|")]
            if len(cells) > 2 and cells[0].startswith(aim) and cells[1] == str(density):
                return cells
        self.fail(f"no row {aim!r} at {density} in:\n{text}")

    def test_every_aim_holds_and_each_breaks_on_its_own(self):
        good = {10: (0.06, 0, 15.0, 0.25), 15: (0.07, 0, 15.0, 0.28)}
        text, held, total = self.study([good, good, good])
        self.assertEqual((held, total), (10, 10), text)
        shutil.rmtree(self.sweep)
        one_collision = {**good, 15: (0.07, 1, 15.0, 0.28)}
        text, held, _ = self.study([good, one_collision, good])
        self.assertEqual(held, 9)
        cells = self.row(text, "no collision", 15)
        self.assertEqual((cells[2], cells[5], cells[6]), ("1 / 1200 episodes, 3 seeds", "collided: seed 2: 1", "FAIL"))
        self.assertEqual(self.row(text, "no collision", 10)[6], "PASS")

    def test_the_edges_speed_and_jerk_at_the_paper_pass_a_reward_equal_to_pasac_fails(self):
        edge = {10: (0.01, 0, 14.5, 0.29), 15: (0.02, 0, 14.4, 0.31)}
        text, _, _ = self.study([edge, edge])
        self.assertEqual(self.row(text, "speed", 10)[6], "PASS")
        self.assertEqual(self.row(text, "jerk", 10)[6], "PASS")
        self.assertEqual(self.row(text, "reward above pasac", 10)[6], "FAIL")  # 0.01, not above 0.01
        self.assertEqual(self.row(text, "reward above pasac", 15)[6], "PASS")
        shutil.rmtree(self.sweep)
        worse = {10: (0.05, 0, 14.49, 0.291), 15: (0.05, 0, 14.4, 0.31)}
        text, _, _ = self.study([worse, worse])
        self.assertEqual(self.row(text, "speed", 10)[4:7], ["-0.01", "no", "FAIL"])
        self.assertEqual(self.row(text, "jerk", 10)[4:7], ["-0.001", "no", "FAIL"])

    def test_the_interval_column_follows_the_spread_of_the_seeds(self):
        # Jerk means 0.28 at 10 veh/km (under 0.29) but one seed at 0.33: the interval reaches over the paper's.
        spread = [{10: (0.06, 0, 15.0, j), 15: (0.06, 0, 15.0, 0.2)} for j in (0.23, 0.28, 0.33)]
        text, _, _ = self.study(spread, pasac_reward=0.059)
        self.assertEqual(self.row(text, "jerk", 10)[5:7], ["no", "PASS"])
        self.assertEqual(self.row(text, "jerk", 15)[5:7], ["yes", "PASS"])
        self.assertEqual(self.row(text, "reward above pasac", 10)[5], "apart")  # every seed 0.06, pasac 0.059
        self.assertTrue(self.row(text, "jerk", 10)[2].startswith("0.280 ["))

    def test_bad_input_is_named(self):
        good = {10: (0.06, 0, 15.0, 0.25), 15: (0.07, 0, 15.0, 0.28)}
        self.study([good])
        out = os.path.join(self.tmp, "collected")
        with self.assertRaises(study_aims.TableError) as e:
            study_aims.aims(out, "nobody", "pasac", "sumo", "paper_pidlag", self.paper)
        self.assertIn("no row of nobody at 10 veh/km (controllers: pasac, rec, sumo)", str(e.exception))
        summary = os.path.join(out, "summary.csv")
        with open(summary) as f:
            lines = f.read().splitlines()
        lines[1] = lines[1].replace(lines[1].split(",")[5], "nan", 1)
        with open(summary, "w") as f:
            f.write("\n".join(lines) + "\n")
        done = subprocess.run([sys.executable, "-m", "plots.study_aims", out,
                               "--controller", "rec", "--pasac", "pasac"], capture_output=True, text=True)
        self.assertEqual(done.returncode, 2)
        self.assertIn(f"{summary}:2: avg_reward_mean is 'nan', not finite", done.stderr)


if __name__ == "__main__":
    unittest.main()
