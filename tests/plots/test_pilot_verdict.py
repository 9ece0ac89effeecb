#!/usr/bin/python3
"""plots/pilot_verdict.py on tiny evaluation folders written here (the tables eval.sh and agent probe write)."""
import io
import os
import shutil
import sys
import tempfile
import unittest
from contextlib import redirect_stderr, redirect_stdout

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "plots"))
import pilot_verdict  # noqa: E402

EVAL_HEADER = "density,controller,episodes,avg_reward,collision_rate,avg_accel,avg_speed,avg_jerk,lane_changes\n"


def write_folder(root, metrics, r_dis, cuts):
    """An evaluation folder: metrics {(controller, density): (reward, collision_rate, jerk, lane_changes)},
    r_dis {controller: per-step values at 18 veh/km}, cuts {controller: (actor, sent) pairs at 18 veh/km}."""
    os.makedirs(os.path.join(root, "traces"), exist_ok=True)
    with open(os.path.join(root, "eval.csv"), "w") as f:
        f.write(EVAL_HEADER)
        for (controller, density), (reward, collisions, jerk, changes) in metrics.items():
            f.write(f"{density},{controller},100,{reward},{collisions},0.1,15.0,{jerk},{changes}\n")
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
