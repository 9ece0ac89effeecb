"""python/examples/drive.py run as a user would, over a real traci_bridge and a real SUMO.
Usage: /usr/bin/python3 tests/python/test_example.py --build-dir BUILD_DIR"""
import math
import os
import re
import subprocess
import sys
import unittest

import bridge_processes

BUILD_DIR = bridge_processes.build_dir_from_argv()
SCRIPT = os.path.join(bridge_processes.PACKAGE_DIR, "examples", "drive.py")
EPISODE_LINE = re.compile(r"^episode (\d+): controller=(\w+) seed=(\d+) return=(\S+) cost=(\d+) steps=(\d+) "
                          r"collided=([01])$")


def drive(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, timeout=120)


class ExampleScriptTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stack = bridge_processes.BridgeStack(BUILD_DIR)

    @classmethod
    def tearDownClass(cls):
        cls.stack.stop()

    def episodes(self, out):
        return [EPISODE_LINE.match(line).groups() for line in out.splitlines() if line.startswith("episode")]

    def test_scripted_and_cem_print_each_episode(self):
        result = drive("--bridge", self.stack.address, "--controller", "both", "--episodes", "2",
                       "--time-limit-s", "3", "--iterations", "2", "--population", "4", "--seed", "5")
        self.assertEqual(result.returncode, 0, result.stderr)
        episodes = self.episodes(result.stdout)
        self.assertEqual([(e[0], e[1], e[2]) for e in episodes],
                         [("0", "scripted", "5"), ("1", "scripted", "6"), ("0", "cem", "5"), ("1", "cem", "6")])
        for _, _, _, ret, cost, steps, collided in episodes:
            self.assertTrue(math.isfinite(float(ret)))
            self.assertLessEqual(int(cost), int(steps))
            self.assertEqual(int(steps), 30, "3 s episodes end at the time limit unless they collide")
        self.assertEqual(len(re.findall(r"^cem iteration \d+: mean_score=\S+ best_score=\S+$", result.stdout,
                                        re.M)), 2)
        # deterministic: the same command prints the same lines
        again = drive("--bridge", self.stack.address, "--controller", "scripted", "--episodes", "2",
                      "--time-limit-s", "3", "--seed", "5")
        self.assertEqual(self.episodes(again.stdout), episodes[:2])

    def test_unreachable_bridge_is_reported(self):
        result = drive("--bridge", f"127.0.0.1:{bridge_processes.free_port()}", "--episodes", "1")
        self.assertEqual(result.returncode, 1)
        self.assertIn("bridge error (connection)", result.stderr)
        result = drive("--bridge", "nowhere", "--episodes", "1")
        self.assertEqual(result.returncode, 2)
        self.assertIn("host:port", result.stderr)


if __name__ == "__main__":
    unittest.main()
