#!/usr/bin/python3
"""plots/close_following.py on tiny probe tables written here (the columns `agent probe --all-episodes` writes)."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

from plots import close_following

HEADER = ("episode,step,v_F1,d_F1,v_R1,d_R1,v_F0,d_F0,v_R0,d_R0,v_ego,a_ego,steps_to_decision,lane_change_allowed,"
          "accel_actor_mps2,accel_log_std,p_change,lane_change,accel_sent_mps2,traced_accel_mps2,traced_lane_change")


def probe_row(d_F0, v_F0, v_ego, steps_to_decision, allowed, accel, p_change):
    return (f"0,0,15,50,15,-50,{v_F0},{d_F0},15,-50,{v_ego},0,{steps_to_decision},{allowed},{accel},-1,{p_change},0,"
            f"{accel},{accel},0")


class CloseFollowingTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="close_following_test_")
        self.addCleanup(shutil.rmtree, self.tmp)

    def table(self, name, rows):
        path = os.path.join(self.tmp, name)
        with open(path, "w") as f:
            f.write(HEADER + "\n" + "\n".join(rows) + "\n")
        return path

    def run_script(self, *args):
        return subprocess.run([sys.executable, "-m", "plots.close_following", *args], capture_output=True, text=True)

    def test_only_closing_states_5_to_25_m_count_and_each_column_follows_them(self):
        a = self.table("a.csv", [
            probe_row(5.0, 13, 15, 0, 1, -2.0, 0.7),    # counted, a decision state, changes
            probe_row(25.0, 13, 15, 3, 1, 0.5, 0.9),    # counted, not a decision state
            probe_row(12.0, 13, 15, 0, 0, -0.5, 0.9),   # counted, lane change not allowed: not a decision state
            probe_row(4.9, 13, 15, 0, 1, -9.0, 0.0),    # too close
            probe_row(25.1, 13, 15, 0, 1, -9.0, 0.0),   # too far
            probe_row(10.0, 15, 15, 0, 1, -9.0, 0.0),   # not closing
        ])
        b = self.table("b.csv", [probe_row(20.0, 10, 14, 0, 1, -1.5, 0.2)])
        states = close_following.close_states(a) + close_following.close_states(b)
        self.assertEqual(close_following.summary_row("p", states), ["p", "4", "-1.00", "50 %", "2", "50 %"])
        done = self.run_script(f"p={a},{b}", f"q={b}")
        self.assertEqual(done.returncode, 0, done.stderr)
        lines = done.stdout.splitlines()
        self.assertEqual(lines[2], "| p | 4 | -1.00 | 50 % | 2 | 50 % |")
        self.assertEqual(lines[3], "| q | 1 | -1.50 | 100 % | 1 | 0 % |")

    def test_bad_input_is_named(self):
        bad = self.table("bad.csv", [probe_row(10.0, 13, 15, 0, 1, "nan", 0.5)])
        done = self.run_script(f"p={bad}")
        self.assertEqual(done.returncode, 2)
        self.assertIn(f"{bad}:2: accel_actor_mps2 is 'nan', not finite", done.stderr)
        short = os.path.join(self.tmp, "short.csv")
        with open(short, "w") as f:
            f.write("episode,step,d_F0\n0,0,10\n")
        done = self.run_script(f"p={short}")
        self.assertEqual(done.returncode, 2)
        self.assertIn("missing column(s) v_F0", done.stderr)
        done = self.run_script(f"p={os.path.join(self.tmp, 'none.csv')}")
        self.assertIn("none.csv: no such file", done.stderr)
        self.assertEqual(self.run_script("no-label").returncode, 2)


if __name__ == "__main__":
    unittest.main()
