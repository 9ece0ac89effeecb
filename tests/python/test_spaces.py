"""The package's pure parts: its minimal spaces, batching, and the request/reply translation (no SUMO)."""
import math
import unittest

import numpy as np

import bridge_processes
from lane_change_gym import BridgeError, env_spec, messages, spaces

assert bridge_processes.PACKAGE_DIR  # ctest puts the package on PYTHONPATH
SPEC = {"state_names": ["a", "b", "c"], "state_low": [0, 0, -9.8], "state_high": [16.67, 200, 5.0],
        "accel_low": -9.8, "accel_high": 5.0, "lane_change_actions": 2, "reward_terms": ["r_x", "r_y"]}


def reply(**fields):
    r = {"status": "ok", "type": "step", "state": [1.0, 2.0, 3.0], "reward": -0.5,
         "reward_terms": {"r_x": -0.25, "r_y": -0.25}, "cost": 1, "ttc_leader_s": 1.5, "ttc_follower_s": None,
         "terminated": False, "truncated": True, "lane_change_allowed": False,
         "info": {"collided": False, "episode_step": 4}}
    r.update(fields)
    return r


class SpacesTest(unittest.TestCase):
    def test_spaces_follow_the_spec(self):
        obs_space = env_spec.observation_space(SPEC)
        self.assertEqual(obs_space.shape, (3,))
        self.assertEqual(obs_space.dtype, np.float32)
        np.testing.assert_array_equal(obs_space.low, np.float32([0, 0, -9.8]))
        np.testing.assert_array_equal(obs_space.high, np.float32([16.67, 200, 5.0]))
        act = env_spec.action_space(dict(SPEC, lane_change_actions=3, accel_low=-2.0, accel_high=1.0))
        self.assertEqual(int(act["lane_change"].n), 3)
        self.assertEqual(act["accel"].shape, (1,))
        self.assertEqual(float(act["accel"].low[0]), -2.0)
        self.assertEqual(float(act["accel"].high[0]), 1.0)

    def test_sample_contains_and_seed(self):
        act = env_spec.action_space(SPEC)
        act.seed(5)
        first = [act.sample() for _ in range(20)]
        act.seed(5)
        again = [act.sample() for _ in range(20)]
        for a, b in zip(first, again):
            self.assertEqual(int(a["lane_change"]), int(b["lane_change"]))
            np.testing.assert_array_equal(a["accel"], b["accel"])
            self.assertTrue(act.contains(a))
            self.assertEqual(a["accel"].dtype, np.float32)
        self.assertEqual({int(a["lane_change"]) for a in first}, {0, 1})
        self.assertFalse(act.contains({"lane_change": 2, "accel": np.float32([0.0])}))
        self.assertFalse(act.contains({"lane_change": 0, "accel": np.float32([6.0])}))
        self.assertFalse(act.contains({"lane_change": 0, "accel": np.float32([0.0, 0.0])}))
        self.assertFalse(act.contains({"lane_change": 0}))
        self.assertNotIn(np.float32([1, 2]), env_spec.observation_space(SPEC))
        self.assertIn(np.float32([1, 2, 3]), env_spec.observation_space(SPEC))

    def test_batch_space(self):
        batched = spaces.batch_space(env_spec.action_space(SPEC), 3)
        self.assertEqual(batched["lane_change"].shape, (3,))
        self.assertEqual(batched["accel"].shape, (3, 1))
        sample = batched.sample()
        self.assertTrue(batched.contains(sample))
        obs = spaces.batch_space(env_spec.observation_space(SPEC), 4)
        self.assertEqual(obs.shape, (4, 3))

    def test_minimal_spaces(self):
        with self.assertRaisesRegex(ValueError, "above high"):
            spaces.MinimalBox(np.float32([1.0]), np.float32([0.0]))
        box = spaces.MinimalBox(np.float32([0.0, -np.inf]), np.float32([np.inf, 1.0]), seed=2)
        samples = np.stack([box.sample() for _ in range(200)])
        self.assertTrue(np.all(samples[:, 0] >= 0) and np.all(samples[:, 1] <= 1))
        self.assertFalse(box.is_bounded())
        self.assertTrue(box.is_bounded("below") is False and box.contains(np.float32([3.0, -7.0])))
        self.assertFalse(box.contains(np.float64([3.0, -7.0])), "float64 does not cast to float32 safely")
        self.assertFalse(spaces.MinimalDiscrete(2).contains(True))
        self.assertTrue(spaces.MinimalDiscrete(3, start=1).contains(np.int32(3)))
        multi = spaces.MinimalMultiDiscrete([2, 3], seed=1)
        self.assertTrue(all(multi.contains(multi.sample()) for _ in range(50)))
        self.assertFalse(multi.contains(np.array([1, 3])))


class MessagesTest(unittest.TestCase):
    def test_step_request_accepts_scalars_and_one_element_arrays(self):
        for accel in (1.5, np.float32(1.5), np.float32([1.5]), [1.5], np.array(1.5)):
            req = messages.step_request({"lane_change": np.int64(1), "accel": accel})
            self.assertEqual(req, {"type": "step", "accel": 1.5, "lane_change": 1})
            self.assertIs(type(req["lane_change"]), int)
        self.assertEqual(messages.step_request(None), {"type": "step"})

    def test_step_request_refuses_what_it_cannot_encode(self):
        with self.assertRaisesRegex(ValueError, "shape"):
            messages.step_request({"lane_change": 0, "accel": np.zeros(2)})
        with self.assertRaisesRegex(ValueError, "lacks accel"):
            messages.step_request({"lane_change": 0})
        with self.assertRaisesRegex(ValueError, "must be a number"):
            messages.step_request({"lane_change": 0, "accel": "fast"})
        with self.assertRaisesRegex(ValueError, "must be a dict"):
            messages.step_request([0, 1.0])

    def test_non_finite_accel_is_passed_on(self):
        self.assertTrue(math.isnan(messages.step_request({"lane_change": 0, "accel": np.nan})["accel"]))

    def test_reset_request_checks_option_names_and_seeds(self):
        req = messages.reset_request(7, {"density_veh_per_km": np.float32(10), "density_per_lane": np.bool_(True)})
        self.assertEqual(req, {"type": "reset", "seed": 7, "density_veh_per_km": 10.0, "density_per_lane": True})
        with self.assertRaisesRegex(ValueError, "unknown reset option.*densty"):
            messages.reset_request(0, {"densty": 10})
        for bad in (-1, 2**64, 1.5, "3", True):
            with self.assertRaises(ValueError):
                messages.check_seed(bad)
        self.assertEqual(messages.check_seed(np.uint64(2**64 - 1)), 2**64 - 1)

    def test_parse_step_reply(self):
        obs, reward, cost, terminated, truncated, info = messages.parse_step_reply(reply(), SPEC)
        self.assertEqual(obs.dtype, np.float32)
        np.testing.assert_array_equal(obs, np.float32([1, 2, 3]))
        self.assertEqual((reward, cost, terminated, truncated), (-0.5, 1.0, False, True))
        self.assertEqual(info["ttc_leader_s"], 1.5)
        self.assertEqual(info["ttc_follower_s"], math.inf)
        self.assertEqual((info["r_x"], info["r_y"], info["episode_step"]), (-0.25, -0.25, 4))
        self.assertIs(type(info["episode_step"]), int)
        info = messages.parse_step_reply(reply(info={"accel_commanded_mps2": 1, "ego_pos_m": 100, "ego_lane": 1,
                                                     "collided": False}), SPEC)[5]
        self.assertEqual([type(info[k]) for k in ("accel_commanded_mps2", "ego_pos_m", "ego_lane", "collided")],
                         [float, float, int, bool])

    def test_malformed_replies_are_bad_reply(self):
        for bad in (reply(state=[1.0, 2.0]), reply(state=[1.0, None, 3.0]), reply(terminated=0),
                    reply(reward="x"), reply(reward_terms={"r_x": 0.0}), {"status": "ok", "type": "step"}):
            with self.assertRaises(BridgeError) as ctx:
                messages.parse_step_reply(bad, SPEC)
            self.assertEqual(ctx.exception.code, "bad_reply")

    def test_malformed_specs_are_bad_reply(self):
        for bad in (dict(SPEC, state_low=[0, 0]), dict(SPEC, accel_low=6.0), dict(SPEC, lane_change_actions=0),
                    {k: v for k, v in SPEC.items() if k != "reward_terms"}, dict(SPEC, state_high=[0, 0, -10.0])):
            with self.assertRaises(BridgeError) as ctx:
                env_spec.check_spec(bad)
            self.assertEqual(ctx.exception.code, "bad_reply")


if __name__ == "__main__":
    unittest.main()
