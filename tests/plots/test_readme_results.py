#!/usr/bin/python3
"""plots/readme_results.py: the README's results block is the table the script prints from the committed
results/seeds/summary.csv (so a hand edit of the block fails here), and the script's cells, --write and --check on
small tables written by the test."""
import contextlib
import io
import os
import shutil
import tempfile
import unittest

from plots import readme_results

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

COLUMNS = ["controller", "density", "seeds", "episodes_total", "collisions_total"] + [
    f"{m}_{p}" for m in ("avg_reward", "avg_speed", "avg_jerk") for p in ("mean", "lo", "hi")]
PAPER = ("controller,density,avg_reward,collision_rate,avg_accel,avg_speed,avg_jerk,lane_changes,note\n"
         "paper_pasac_pidlag,10,0.0546,0,0.082,14.51,0.290,82,\n"
         "paper_pasac_pidlag,15,0.0053,0,0.078,14.36,0.315,137,\n"
         "paper_pasac_pidlag,18,-0.856,0.0075,0.07,14.17,0.290,226,jerk as printed (sic)\n"
         "paper_pasac,10,-0.0226,0,0.076,14.06,0.329,78,\n"
         "paper_pasac,15,-0.1024,0.01,0.073,14.04,0.415,146,\n"
         "paper_pasac,18,-2.999,0.025,0.068,13.98,0.329,164,jerk as printed (sic)\n")


def quiet(fn, *args):
    """fn(*args) with stdout and stderr captured: (return value, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        value = fn(*args)
    return value, out.getvalue(), err.getvalue()


class CommittedReadmeTest(unittest.TestCase):
    def test_readme_block_is_the_generated_table(self):
        readme = os.path.join(ROOT, "README.md")
        block = readme_results.split_block(readme)[1]
        expected = readme_results.table()
        self.assertEqual(block, expected, "README.md's results block is not what plots/readme_results.py prints "
                         "from results/seeds/summary.csv; run /usr/bin/python3 -m plots.readme_results --write README.md")
        self.assertEqual(quiet(readme_results.main, ["--check", readme])[0], 0)


class TableTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="readme_results_test_")
        self.addCleanup(shutil.rmtree, self.tmp)
        self.paper = os.path.join(self.tmp, "paper.csv")
        with open(self.paper, "w") as f:
            f.write(PAPER)
        self.summary = os.path.join(self.tmp, "summary.csv")

    def write_summary(self, override=None, leave_out=()):
        """Every controller of the table at every density, 3 seeds of 400 episodes, values by density;
        override: {(controller, density): {column: value}}."""
        lines = [",".join(COLUMNS)]
        for controller, _ in readme_results.ROWS:
            for density in (10, 15, 18):
                if (controller, density) in leave_out:
                    continue
                row = {"controller": controller, "density": density, "seeds": 1 if controller == "sumo" else 3,
                       "episodes_total": 400 if controller == "sumo" else 1200, "collisions_total": density // 5}
                for m, base in (("avg_reward", 0.01), ("avg_speed", 15.0), ("avg_jerk", 0.3)):
                    row[f"{m}_mean"], row[f"{m}_lo"], row[f"{m}_hi"] = base, base - 0.01, base + 0.01
                row.update((override or {}).get((controller, density), {}))
                lines.append(",".join(str(row[c]) for c in COLUMNS))
        with open(self.summary, "w") as f:
            f.write("\n".join(lines) + "\n")

    def rows(self):
        text = readme_results.table(self.summary, self.paper)
        return {line.split(" | ")[0].lstrip("| "): line for line in text.splitlines()[2:]}

    def test_cells(self):
        self.write_summary({("recommended", 18): {"avg_reward_mean": -0.00004, "avg_reward_lo": -0.0123}})
        rows = self.rows()
        self.assertEqual(len(rows), len(readme_results.ROWS) + len(readme_results.PAPER_ROWS))
        rec = rows["`recommended` (PASAC-PIDLag, recommended configuration)"]
        self.assertIn("| 3 | 2 / 3 / 3 of 1,200 each |", rec)
        self.assertIn("0.010 [0.000, 0.020]<br>0.010 [0.000, 0.020]<br>0.000 [-0.012, 0.020]", rec)  # never -0.000
        self.assertIn("15.00 [14.99, 15.01]", rec)
        sumo = rows["`sumo` (SUMO's own driver)"]
        self.assertIn("| one run | 2 / 3 / 3 of 400 each | 0.010<br>0.010<br>0.010 |", sumo)  # one seed: no interval
        paper = rows["PASAC, the paper"]
        self.assertIn("| paper | 0 / 1 / 2.5 % | -0.023<br>-0.102<br>-2.999 |", paper)
        self.assertTrue(paper.endswith("| 0.329<br>0.415<br>0.329 (sic) |"))

    def test_uneven_seeds_and_episodes(self):
        self.write_summary({("pasac", 18): {"seeds": 2, "episodes_total": 800}})
        row = self.rows()["`pasac` (PASAC, paper settings, mode 0)"]
        self.assertIn("| 3 / 3 / 2 | 2 / 3 / 3 of 1,200 / 1,200 / 800 |", row)

    def test_missing_row_or_column(self):
        self.write_summary(leave_out=[("pasac_lcm512", 15)])
        code, _, err = quiet(readme_results.main, ["--summary", self.summary, "--paper", self.paper])
        self.assertEqual(code, 2)
        self.assertIn("no row for controller pasac_lcm512 at 15 veh/km", err)
        with open(self.summary, "w") as f:
            f.write("controller,density\nrecommended,10\n")
        code, _, err = quiet(readme_results.main, ["--summary", self.summary, "--paper", self.paper])
        self.assertEqual(code, 2)
        self.assertIn("missing column(s) seeds", err)

    def test_write_and_check(self):
        self.write_summary()
        readme = os.path.join(self.tmp, "README.md")
        with open(readme, "w") as f:
            f.write(f"# Title\n\ntext\n\n{readme_results.BEGIN}\nhand-typed\n{readme_results.END}\n\nafter\n")
        args = ["--summary", self.summary, "--paper", self.paper]
        code, _, err = quiet(readme_results.main, args + ["--check", readme])
        self.assertEqual(code, 1)
        self.assertIn("--write", err)
        self.assertEqual(quiet(readme_results.main, args + ["--write", readme])[0], 0)
        with open(readme) as f:
            text = f.read()
        table = readme_results.table(self.summary, self.paper)
        self.assertEqual(text, f"# Title\n\ntext\n\n{readme_results.BEGIN}\n{table}{readme_results.END}\n\nafter\n")
        self.assertEqual(quiet(readme_results.main, args + ["--write", readme])[0], 0)  # idempotent
        with open(readme) as f:
            self.assertEqual(f.read(), text)
        self.assertEqual(quiet(readme_results.main, args + ["--check", readme])[0], 0)
        with open(readme, "w") as f:
            f.write(text.replace("2 / 3 / 3", "0 / 0 / 0", 1))  # a hand edit of one cell
        self.assertEqual(quiet(readme_results.main, args + ["--check", readme])[0], 1)

    def test_markers(self):
        self.write_summary()
        readme = os.path.join(self.tmp, "README.md")
        args = ["--summary", self.summary, "--paper", self.paper, "--write", readme]
        for text in ("no markers\n", f"{readme_results.END}\n{readme_results.BEGIN}\n",
                     f"{readme_results.BEGIN}\n{readme_results.BEGIN}\n{readme_results.END}\n"):
            with open(readme, "w") as f:
                f.write(text)
            code, _, err = quiet(readme_results.main, args)
            self.assertEqual(code, 2, text)
            self.assertIn("needs one line", err)
            with open(readme) as f:
                self.assertEqual(f.read(), text)  # left alone


if __name__ == "__main__":
    unittest.main()
