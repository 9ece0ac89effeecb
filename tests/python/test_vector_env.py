"""LaneChangeVectorEnv over two real traci_bridges, each on its own real SUMO: batching, seeding,
same-step autoreset, errors of one sub-environment, close() (the autoreset modes step by step:
test_vector_autoreset.py).
Usage: /usr/bin/python3 tests/python/test_vector_env.py --build-dir BUILD_DIR"""
import math
import unittest

import numpy as np

import bridge_processes
from lane_change_gym import AutoresetMode, BridgeError, LaneChangeEnv, LaneChangeVectorEnv, gym_compat

BUILD_DIR = bridge_processes.build_dir_from_argv()


@unittest.skipUnless(gym_compat.vector_env_supported(), "the installed gymnasium is older than 1.1")
class LaneChangeVectorEnvTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stacks = []
        try:
            for _ in range(2):
                cls.stacks.append(bridge_processes.BridgeStack(BUILD_DIR))
        except BaseException:
            for stack in cls.stacks:
                stack.stop()
            raise
        cls.addresses = [stack.address for stack in cls.stacks]

    @classmethod
    def tearDownClass(cls):
        for stack in cls.stacks:
            stack.stop()

    def test_batched_spaces_and_seeding(self):
        with LaneChangeVectorEnv(self.addresses) as venv:
            self.assertEqual(venv.num_envs, 2)
            self.assertEqual(venv.observation_space.shape, (2, 10))
            self.assertEqual(venv.single_observation_space.shape, (10,))
            self.assertEqual(venv.action_space["lane_change"].shape, (2,))
            self.assertEqual(venv.action_space["accel"].shape, (2, 1))
            obs, infos = venv.reset(seed=40, options={"time_limit_s": 3.0})
            self.assertEqual((obs.shape, obs.dtype), ((2, 10), np.float32))
            self.assertEqual(list(infos["episode_seed"]), [40, 41])
            self.assertTrue(np.all(infos["_episode_seed"]))
            actions = venv.action_space.sample()
            obs2, rewards, terminated, truncated, infos = venv.step(actions)
            self.assertEqual((obs2.shape, obs2.dtype), ((2, 10), np.float32))
            self.assertEqual((rewards.shape, rewards.dtype), ((2,), np.float64))
            self.assertEqual((terminated.dtype, truncated.dtype), (np.dtype(bool), np.dtype(bool)))
            self.assertEqual(list(infos["episode_step"]), [1, 1])
            self.assertEqual(infos["cost"].shape, (2,))
            np.testing.assert_array_equal(infos["accel_commanded_mps2"],
                                          actions["accel"].reshape(2).astype(np.float64))
        # sub-environment i with seed 40 + i is the single environment's episode of that seed
        for i, address in enumerate(self.addresses):
            with LaneChangeEnv(address) as env:
                single, _ = env.reset(seed=40 + i, options={"time_limit_s": 3.0})
                np.testing.assert_array_equal(single, obs[i])
                single2, reward, *_ = env.step({"lane_change": int(actions["lane_change"][i]),
                                                "accel": actions["accel"][i]})
                np.testing.assert_array_equal(single2, obs2[i])
                self.assertEqual(reward, rewards[i])
        self.assertFalse(np.array_equal(obs[0], obs[1]))

    def test_same_step_autoreset(self):
        options = {"density_veh_per_km": 40, "time_limit_s": 30.0}
        with LaneChangeVectorEnv(self.addresses, autoreset_mode=AutoresetMode.SAME_STEP) as venv:
            venv.reset(seed=8, options=options)
            # sub-environment 0 rams its leader; sub-environment 1 creeps along
            actions = {"lane_change": np.array([0, 0]), "accel": np.array([[5.0], [0.0]])}
            for step in range(1, 300):
                obs, rewards, terminated, truncated, infos = venv.step(actions)
                if terminated.any() or truncated.any():
                    break
            self.assertEqual(list(terminated), [True, False], "sub-environment 0 should have collided")
            self.assertEqual(list(truncated), [False, False])
            self.assertEqual(list(infos["_final_obs"]), [True, False])
            self.assertIsNone(infos["final_obs"][1])
            final = infos["final_obs"][0]
            self.assertEqual(final.shape, (10,))
            self.assertTrue(infos["final_info"]["collided"][0])
            self.assertEqual(infos["final_info"]["episode_step"][0], step)
            self.assertEqual(list(infos["final_info"]["_collided"]), [True, False])
            self.assertAlmostEqual(rewards[0], -200.0 + sum(infos["final_info"][t][0]
                                                      for t in ("r_lc", "r_spd", "r_dis", "r_jerk")))
            # obs[0] and infos[0] are the new episode's; sub-environment 1 went on
            self.assertEqual(list(infos["episode_step"]), [0, step])
            self.assertEqual(list(infos["_episode_seed"]), [True, False])
            self.assertFalse(np.array_equal(obs[0], final))
            self.assertAlmostEqual(float(obs[0][venv.bridge_spec["state_names"].index("v_ego")]), 8.33, places=4)
            obs, rewards, terminated, truncated, infos = venv.step(actions)
            self.assertEqual(list(infos["episode_step"]), [1, step + 1])
            self.assertNotIn("final_obs", infos)

    def test_error_in_one_sub_environment_names_it_and_keeps_both_in_step(self):
        with LaneChangeVectorEnv(self.addresses) as venv:
            venv.reset(seed=1, options={"time_limit_s": 5.0})
            with self.assertRaises(BridgeError) as ctx:
                venv.step({"lane_change": [0, 0], "accel": [0.5, math.nan]})
            self.assertEqual(ctx.exception.code, "non_finite_action")
            self.assertIn("sub-environment 1", str(ctx.exception))
            _, _, _, _, infos = venv.step([{"lane_change": 0, "accel": 0.0}, {"lane_change": 0, "accel": 0.0}])
            self.assertEqual(list(infos["episode_step"]), [2, 1])  # sub-environment 0 took the first step
            _, _, _, _, infos = venv.step({"lane_change": [0, 0], "accel": [1.0, 1.5]})
            self.assertEqual(infos["accel_commanded_mps2"].dtype, np.float64)
            self.assertEqual(list(infos["accel_commanded_mps2"]), [1.0, 1.5])
            with self.assertRaisesRegex(ValueError, "3 actions for 2"):
                venv.step([{"lane_change": 0, "accel": 0.0}] * 3)
            with self.assertRaisesRegex(ValueError, "shape"):
                venv.step({"lane_change": [0, 0], "accel": [0.0, 0.0, 0.0]})
            with self.assertRaises(BridgeError) as ctx:
                venv.reset(seed=1, options={"density_veh_per_km": -5})
            self.assertEqual(ctx.exception.code, "bad_request")
            obs, infos = venv.reset(seed=2, options={"time_limit_s": 5.0})
            self.assertEqual(list(infos["episode_step"]), [0, 0])

    def test_an_episode_that_ends_on_a_failed_step_is_still_reset(self):
        options = {"density_veh_per_km": 40, "time_limit_s": 30.0}
        ram = [{"lane_change": 0, "accel": 5.0}, {"lane_change": 0, "accel": 0.0}]
        refused = [ram[0], {"lane_change": 0, "accel": math.nan}]  # sub-environment 1's step is refused
        for mode in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            with LaneChangeVectorEnv(self.addresses, autoreset_mode=mode) as venv:
                venv.reset(seed=8, options=options)
                steps = 1
                while not venv.step(ram)[2][0]:  # until sub-environment 0 collides
                    steps += 1
                venv.reset(seed=8, options=options)
                for _ in range(steps - 1):
                    venv.step(ram)
                with self.assertRaises(BridgeError) as ctx:  # sub-environment 0 collides on this step
                    venv.step(refused)
                self.assertIn("sub-environment 1", str(ctx.exception))
                _, rewards, terminated, _, infos = venv.step(ram)
                if mode == AutoresetMode.NEXT_STEP:  # this is sub-environment 0's reset step
                    self.assertEqual((infos["episode_step"][0], rewards[0], terminated[0]), (0, 0.0, False))
                else:  # it was reset within the failed step
                    self.assertEqual(infos["episode_step"][0], 1)
                self.assertEqual(infos["episode_step"][1], steps, "the refused step was not applied")

    def test_box_actions(self):
        with LaneChangeVectorEnv(self.addresses, action_format="box") as venv:
            self.assertEqual(venv.action_space.shape, (2, 2))
            venv.reset(seed=5, options={"time_limit_s": 2.0})
            _, _, _, _, infos = venv.step(np.float32([[1.0, 0.5], [-1.0, -0.5]]))
            self.assertEqual(list(infos["lane_change_commanded"]), [1, 0])
            self.assertEqual(list(infos["accel_commanded_mps2"]), [1.0, -1.0])
            with self.assertRaisesRegex(ValueError, r"shape \(2, 2\)"):
                venv.step(np.zeros((2, 3)))

    def test_close_frees_the_bridges(self):
        venv = LaneChangeVectorEnv(self.addresses)
        venv.reset(seed=3, options={"time_limit_s": 2.0})
        venv.close()
        venv.close()
        self.assertTrue(venv.closed)
        with LaneChangeVectorEnv(self.addresses) as again:  # not busy: the first one said close
            obs, _ = again.reset(seed=3, options={"time_limit_s": 2.0})
            self.assertEqual(obs.shape, (2, 10))

    def test_unreachable_bridge_fails_and_closes_the_others(self):
        with self.assertRaises(BridgeError) as ctx:
            LaneChangeVectorEnv([self.addresses[0], f"127.0.0.1:{bridge_processes.free_port()}"], timeout_s=5)
        self.assertEqual(ctx.exception.code, "connection")
        with LaneChangeEnv(self.addresses[0], timeout_s=5) as env:  # the first connection was closed
            obs, _ = env.reset(seed=1, options={"time_limit_s": 1.0})
            self.assertEqual(obs.shape, (10,))


if __name__ == "__main__":
    unittest.main()
