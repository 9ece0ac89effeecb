"""Gymnasium's environment contract over a real traci_bridge and a real SUMO, as gymnasium.utils.check_env
exercises it on gymnasium.make(...): a second environment built (and closed twice) while the first is open,
render modes, metadata; and the same with gymnasium itself when it is installed.
Usage: /usr/bin/python3 tests/python/test_gym_contract.py --build-dir BUILD_DIR"""
import unittest

import numpy as np

import bridge_processes
from lane_change_gym import (ENV_ID, HAVE_GYMNASIUM, BridgeError, LaneChangeEnv, LaneChangeVectorEnv,
                             RenderModeError, gym_compat)

BUILD_DIR = bridge_processes.build_dir_from_argv()
OPTIONS = {"time_limit_s": 2.0}


class GymContractTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stack = bridge_processes.BridgeStack(BUILD_DIR)

    @classmethod
    def tearDownClass(cls):
        cls.stack.stop()

    def test_check_env_sequence(self):
        """check_env's order: the spaces, reset and step of the environment under test, an environment for
        each declared render mode, then a new environment built from the same arguments and closed twice,
        all while the first is open."""
        for action_format in ("dict", "box"):
            kwargs = {"bridge": self.stack.address, "action_format": action_format, "default_options": OPTIONS}
            env = LaneChangeEnv(**kwargs)
            try:
                self.assertTrue(env.connected)
                first, _ = env.reset(seed=123)
                again, _ = env.reset(seed=123)
                np.testing.assert_array_equal(first, again)
                env.step(env.action_space.sample())
                self.assertEqual(env.metadata["render_modes"], [])  # no extra environments for render modes
                self.assertIsNone(env.render_mode)
                self.assertIsNone(env.render())
                second = LaneChangeEnv(**kwargs)
                self.assertFalse(second.connected)
                self.assertEqual(second.observation_space, env.observation_space)
                self.assertEqual(second.action_space, env.action_space)
                self.assertEqual(second.bridge_spec, env.bridge_spec)
                second.close()
                second.close()
                # the first environment was not disturbed
                _, _, _, _, info = env.step(env.action_space.sample())
                self.assertEqual(info["episode_step"], 2)
            finally:
                env.close()

    def test_a_second_environment_connects_at_its_first_reset(self):
        first = LaneChangeEnv(self.stack.address)
        try:
            second = LaneChangeEnv(self.stack.address, default_options=OPTIONS)
            with self.assertRaises(BridgeError) as ctx:
                second.step({"lane_change": 0, "accel": 0.0})
            self.assertEqual(ctx.exception.code, "not_reset")
            with self.assertRaises(BridgeError) as ctx:
                second.reset(seed=1)
            self.assertEqual(ctx.exception.code, "busy")
            self.assertIn("another connection of this process", ctx.exception.message)
            self.assertIn("close that one first", ctx.exception.message)
            self.assertFalse(second.connected)
            obs, info = first.reset(seed=1, options=OPTIONS)  # still served
            self.assertEqual(info["episode_step"], 0)
        finally:
            first.close()
        obs2, info = second.reset(seed=1)  # the bridge is free now
        self.assertTrue(second.connected)
        np.testing.assert_array_equal(obs2, obs)
        self.assertEqual(second.step({"lane_change": 0, "accel": 0.0})[4]["episode_step"], 1)
        second.close()
        self.assertFalse(second.connected)
        with self.assertRaises(BridgeError) as ctx:
            second.reset(seed=1)
        self.assertEqual(ctx.exception.code, "connection")
        with LaneChangeEnv(self.stack.address) as third:  # nothing of this process holds it: connects at once
            self.assertTrue(third.connected)

    def test_render_mode(self):
        with LaneChangeEnv(self.stack.address, render_mode=None) as env:
            self.assertIsNone(env.render_mode)
            self.assertIsNone(env.render())
            with self.assertRaises(RenderModeError) as ctx:  # refused before it would try to connect
                LaneChangeEnv(self.stack.address, render_mode="human")
            self.assertIn("accepted: None", str(ctx.exception))

    @unittest.skipUnless(gym_compat.vector_env_supported(), "the installed gymnasium is older than 1.1")
    def test_vector_render_mode(self):
        with LaneChangeVectorEnv([self.stack.address], render_mode=None) as venv:
            self.assertIsNone(venv.render_mode)
            self.assertIsNone(venv.render())
            self.assertEqual(venv.metadata["render_modes"], [])

    @unittest.skipUnless(HAVE_GYMNASIUM, "gymnasium is not installed")
    def test_gymnasium_check_env_on_make(self):
        import gymnasium
        from gymnasium.utils.env_checker import check_env
        for action_format in ("dict", "box"):
            env = gymnasium.make(ENV_ID, bridge=self.stack.address, action_format=action_format,
                                 default_options=OPTIONS)
            try:
                check_env(env)
            finally:
                env.close()
            with self.assertRaises(TypeError):
                gymnasium.make(ENV_ID, bridge=self.stack.address, render_mode="rgb_array")


if __name__ == "__main__":
    unittest.main()
