#!/usr/bin/python3
"""plots/episode_returns.py on tiny eval_episodes.csv tables written here."""
import os
import shutil
import tempfile
import unittest

from plots import episode_returns


HEADER = ("density,controller,episode,seed,steps,return,cost,collided,truncated,lane_changes,avg_speed_mps,"
          "avg_jerk_mps3\n")


def write_table(folder, rows, under_eval=True):
    """Writes rows of (density, steps, return) as a run's eval_episodes.csv; returns the run folder."""
    target = os.path.join(folder, "eval") if under_eval else folder
    os.makedirs(target, exist_ok=True)
    with open(os.path.join(target, "eval_episodes.csv"), "w") as f:
        f.write(HEADER)
        for i, (density, steps, ret) in enumerate(rows):
            f.write(f"{density},ctl,{i},{1000 + i},{steps},{ret},0,0,1,0,15.0,0.3\n")
    return folder


class EpisodeReturnsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="episode_returns_test_")
        self.addCleanup(shutil.rmtree, self.tmp)

    def test_tail_moves_the_average_and_not_the_median(self):
        good = [(10, 100, 50.0)] * 6
        run = write_table(os.path.join(self.tmp, "r"), good + [(10, 200, -3000.0), (10, 100, -150.0), (10, 100, -20.0),
                                                               (15, 100, 10.0)])
        groups = episode_returns.read_episodes(episode_returns.episodes_path(run))
        avg, median, bad, worst, without = episode_returns.tail_summary(groups[("ctl", "10")])
        self.assertAlmostEqual(avg, (300.0 - 3170.0) / 1000)  # sum of returns over all steps
        self.assertEqual(median, 50.0)
        self.assertEqual(bad, 2)  # -3000 and -150; -20 is above the threshold
        self.assertEqual(worst, [-3000.0, -150.0, -20.0])
        self.assertAlmostEqual(without, 300.0 / 600)  # the three lowest episodes and their steps left out
        self.assertEqual(episode_returns.tail_summary(groups[("ctl", "15")])[:3], (0.1, 10.0, 0))

    def test_report_rows_per_density_in_numeric_order(self):
        run = write_table(os.path.join(self.tmp, "flat"), [(18, 10, 1.0), (5, 10, 2.0), (10, 10, 3.0)],
                          under_eval=False)
        lines = episode_returns.report([run]).splitlines()
        self.assertEqual([line.split(" | ")[2] for line in lines[2:]], ["5", "10", "18"])
        self.assertIn("| flat | ctl | 5 | 1 | 0.2000 | 2.0 | 0 | 2 | nan |", lines[2])

    def test_bad_tables_are_named(self):
        run = write_table(os.path.join(self.tmp, "bad"), [(10, 100, "oops")])
        with self.assertRaisesRegex(episode_returns.TableError, r"eval_episodes.csv:2: return is 'oops', not a number"):
            episode_returns.report([run])
        run = write_table(os.path.join(self.tmp, "inf"), [(10, 100, "inf")])
        with self.assertRaisesRegex(episode_returns.TableError, r":2: return is 'inf', not finite"):
            episode_returns.report([run])
        run = write_table(os.path.join(self.tmp, "zero"), [(10, 0, 1.0)])
        with self.assertRaisesRegex(episode_returns.TableError, r":2: steps is '0', not a positive whole number"):
            episode_returns.report([run])
        with self.assertRaisesRegex(episode_returns.TableError, r"nowhere: no eval/eval_episodes.csv"):
            episode_returns.report([os.path.join(self.tmp, "nowhere")])
        self.assertEqual(episode_returns.main([os.path.join(self.tmp, "nowhere")]), 1)


if __name__ == "__main__":
    unittest.main()
