"""SafeLaneChangeEnv (step returns the cost) over a real traci_bridge and a real SUMO.
Usage: /usr/bin/python3 tests/python/test_safe_env.py --build-dir BUILD_DIR"""
import math
import unittest

import numpy as np

import bridge_processes
from lane_change_gym import LaneChangeEnv, SafeLaneChangeEnv

BUILD_DIR = bridge_processes.build_dir_from_argv()
OPTIONS = {"density_veh_per_km": 40, "time_limit_s": 30.0}  # dense traffic: tailgating costs quickly


def tailgate(obs, names):
    """Closes in on the leader, then holds a short gap: TTC falls under the threshold now and then."""
    d, v, v_lead = obs[names.index("d_F0")], obs[names.index("v_ego")], obs[names.index("v_F0")]
    accel = 3.0 if d > 12.0 else 0.8 * (v_lead - v) + 0.4 * (d - 8.0)
    return {"lane_change": 0, "accel": float(np.clip(accel, -9.8, 5.0))}


class SafeLaneChangeEnvTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stack = bridge_processes.BridgeStack(BUILD_DIR)

    @classmethod
    def tearDownClass(cls):
        cls.stack.stop()

    def test_cost_is_returned_and_follows_the_ttc_rule(self):
        with SafeLaneChangeEnv(self.stack.address) as env:
            names = env.bridge_spec["state_names"]
            threshold_s = env.bridge_spec["ttc_threshold_s"]
            obs, info = env.reset(seed=31, options=OPTIONS)
            costs, rewards, actions = [], [], []
            while True:
                action = tailgate(obs, names)
                actions.append(action)
                result = env.step(action)
                self.assertEqual(len(result), 6)
                obs, reward, cost, terminated, truncated, info = result
                self.assertIs(type(cost), float)
                self.assertEqual(cost, info["cost"])
                ttc = min(info["ttc_leader_s"], info["ttc_follower_s"])
                self.assertEqual(cost, 1.0 if 0.0 < ttc < threshold_s else 0.0, info)
                costs.append(cost)
                rewards.append(reward)
                if terminated or truncated:
                    break
        self.assertGreater(sum(costs), 0, "tailgating should have cost something")
        self.assertLess(sum(costs), len(costs))
        # the same episode through LaneChangeEnv: the same rewards, and the cost only in info
        with LaneChangeEnv(self.stack.address) as plain:
            plain.reset(seed=31, options=OPTIONS)
            plain_rewards, plain_costs = [], []
            for action in actions:
                result = plain.step(action)
                self.assertEqual(len(result), 5)
                plain_rewards.append(result[1])
                plain_costs.append(result[4]["cost"])
        self.assertEqual(plain_rewards, rewards)
        self.assertEqual(plain_costs, costs)
        self.assertTrue(all(math.isfinite(r) for r in rewards))


if __name__ == "__main__":
    unittest.main()
