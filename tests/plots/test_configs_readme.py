#!/usr/bin/python3
"""configs/readme_table.py: the key tables of the committed configs/README.md are exactly what the script renders
from the built `agent print-config` (LC_AGENT names the binary, default build/bin/agent), so a key added, removed
or re-documented without regenerating them fails here; and the script's parsing, cells and errors on the output
of a stand-in agent written by the test."""
import contextlib
import io
import os
import shutil
import stat
import tempfile
import unittest

import readme_table  # configs/, on PYTHONPATH (tests/plots/CMakeLists.txt)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

AGENT = os.environ.get("LC_AGENT") or os.path.join(ROOT, "build", "bin", "agent")

FAKE = '''#!/usr/bin/python3
import sys

algorithm = sys.argv[sys.argv.index("--algorithm") + 1] if "--algorithm" in sys.argv else "b"
sys.stdout.write(open(sys.argv[0] + ".txt").read().replace("@ALG@", algorithm)
                 .replace("@N@", "2" if algorithm == "c" else "1"))
'''
CONFIG = '''# header comment, not a key's

[agent]
# "b" (the default) or "a" or "c"
algorithm = "@ALG@"
# r_jerk = -w |a_t - a_{t-1}|, a backslash \\ too
# and a second comment line
jerk_weight = 0.005

[train]
# how many (1)
steps = @N@
'''


def quiet(fn, *args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        value = fn(*args)
    return value, out.getvalue(), err.getvalue()


class CommittedReadmeTest(unittest.TestCase):
    def test_configs_readme_matches_print_config(self):
        if not os.access(AGENT, os.X_OK):
            self.fail(f"{AGENT}: no agent binary (build it: launch_scripts/build.sh)")
        block = readme_table.split_block(readme_table.README)[1]
        self.assertEqual(block, readme_table.render(AGENT),
                         f"configs/README.md's key tables differ from `agent print-config`; run {readme_table.REGENERATE}")


class RenderTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="configs_readme_test_")
        self.addCleanup(shutil.rmtree, self.tmp)
        self.agent = os.path.join(self.tmp, "agent")
        with open(self.agent, "w") as f:
            f.write(FAKE)
        os.chmod(self.agent, os.stat(self.agent).st_mode | stat.S_IXUSR)
        self.config(CONFIG)

    def config(self, text):
        with open(self.agent + ".txt", "w") as f:
            f.write(text)

    def test_tables(self):
        text = readme_table.render(self.agent)
        lines = text.splitlines()
        self.assertEqual(lines[0], 'Defaults as `agent print-config` prints them, for `agent.algorithm = "b"`. '
                                   "With another algorithm (`--algorithm NAME` or the key):")
        self.assertEqual(lines[1], "- `a`: every other default the same")
        self.assertEqual(lines[2], "- `c`: `train.steps` = `2`")
        self.assertIn("### `[agent]`", lines)
        self.assertIn("### `[train]`", lines)
        self.assertIn('| `agent.algorithm` | `"b"` | "b" (the default) or "a" or "c" |', lines)
        self.assertIn("| `agent.jerk_weight` | `0.005` | r_jerk = -w \\|a_t - a_{t-1}\\|, a backslash \\\\ too "
                      "and a second comment line |", lines)
        self.assertIn("| `train.steps` | `1` | how many (1) |", lines)
        self.assertNotIn("header comment", text)

    def test_undocumented_key_and_failures(self):
        self.config(CONFIG.replace("# how many (1)\n", ""))
        code, _, err = quiet(readme_table.main, ["--agent", self.agent])
        self.assertEqual(code, 2)
        self.assertIn("key train.steps has no doc comment", err)
        self.config("[agent]\nthis is not toml\n")
        code, _, err = quiet(readme_table.main, ["--agent", self.agent])
        self.assertEqual(code, 2)
        self.assertIn("neither a section, a comment nor a key", err)
        code, _, err = quiet(readme_table.main, ["--agent", os.path.join(self.tmp, "missing")])
        self.assertEqual(code, 2)
        self.assertIn("cannot run", err)

    def test_write_and_check(self):
        readme = os.path.join(self.tmp, "README.md")
        with open(readme, "w") as f:
            f.write(f"# Configs\n\nprose\n\n{readme_table.BEGIN}\nold table\n{readme_table.END}\n\nmore prose\n")
        args = ["--agent", self.agent]
        self.assertEqual(quiet(readme_table.main, args + ["--check", readme])[0], 1)
        self.assertEqual(quiet(readme_table.main, args + ["--write", readme])[0], 0)
        self.assertEqual(quiet(readme_table.main, args + ["--check", readme])[0], 0)
        with open(readme) as f:
            text = f.read()
        self.assertTrue(text.startswith(f"# Configs\n\nprose\n\n{readme_table.BEGIN}\nDefaults as"))
        self.assertTrue(text.endswith(f"| how many (1) |\n{readme_table.END}\n\nmore prose\n"))
        self.config(CONFIG.replace("# how many (1)", "# how many, now re-documented (1)"))  # the code moved on
        code, _, err = quiet(readme_table.main, args + ["--check", readme])
        self.assertEqual(code, 1)
        self.assertIn(readme_table.REGENERATE, err)
        with open(readme, "w") as f:
            f.write("no markers\n")
        self.assertEqual(quiet(readme_table.main, args + ["--write", readme])[0], 2)


if __name__ == "__main__":
    unittest.main()
