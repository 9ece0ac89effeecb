"""LaneChangeEnv over a real traci_bridge and a real SUMO: spaces, types, bounds, seeding, episode ends,
errors. Usage: /usr/bin/python3 tests/python/test_env.py --build-dir BUILD_DIR"""
import math
import socket
import time
import unittest

import numpy as np

import bridge_processes
from lane_change_gym import HAVE_GYMNASIUM, BridgeError, LaneChangeEnv

BUILD_DIR = bridge_processes.build_dir_from_argv()
INFO_KEYS = {"cost", "r_lc", "r_spd", "r_dis", "r_collision", "r_jerk", "ttc_leader_s", "ttc_follower_s",
             "lane_change_allowed", "collided", "lane_change_executed", "lane_change_commanded",
             "accel_commanded_mps2", "accel_executed_mps2", "ego_lane", "ego_pos_m", "ego_speed_mps",
             "sim_time_s", "episode_step"}  # what every reset/step info holds


def scripted(env, obs, info, step):
    """Towards 13 m/s, brake when close; a lane change every 5th decision step."""
    i = env.bridge_spec["state_names"]
    accel = 0.5 * (13.0 - obs[i.index("v_ego")]) - (3.0 if obs[i.index("d_F0")] < 15.0 else 0.0)
    change = int(info["lane_change_allowed"] and (step // 10) % 5 == 2)
    return {"lane_change": change, "accel": np.float32([np.clip(accel, -9.8, 5.0)])}


def run(env, seed, options, policy=scripted, max_steps=10_000):
    """One episode; returns the lists of observations, rewards, terminated, truncated and infos."""
    obs, info = env.reset(seed=seed, options=options)
    trace = {"obs": [obs], "reward": [], "terminated": [], "truncated": [], "info": [info]}
    for step in range(max_steps):
        obs, reward, terminated, truncated, info = env.step(policy(env, obs, info, step))
        for key, value in zip(("obs", "reward", "terminated", "truncated", "info"),
                              (obs, reward, terminated, truncated, info)):
            trace[key].append(value)
        if terminated or truncated:
            break
    return trace


def rammer(env, obs, info, step):
    """Full throttle in the ego lane, never changing: ends in a rear-end collision."""
    return {"lane_change": 0, "accel": 5.0}


class LaneChangeEnvTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stack = bridge_processes.BridgeStack(BUILD_DIR)
        cls.env = LaneChangeEnv(cls.stack.address)

    @classmethod
    def tearDownClass(cls):
        cls.env.close()
        cls.stack.stop()

    def test_spaces_come_from_the_spec(self):
        spec = self.env.bridge_spec
        obs_space, act_space = self.env.observation_space, self.env.action_space
        self.assertEqual(obs_space.shape, (len(spec["state_names"]),))
        self.assertEqual(obs_space.shape, (10,))
        self.assertEqual(obs_space.dtype, np.float32)
        np.testing.assert_array_equal(obs_space.low, np.asarray(spec["state_low"], dtype=np.float32))
        np.testing.assert_array_equal(obs_space.high, np.asarray(spec["state_high"], dtype=np.float32))
        self.assertEqual(set(act_space.keys()), {"lane_change", "accel"})
        self.assertEqual(int(act_space["lane_change"].n), spec["lane_change_actions"])
        self.assertEqual(act_space["accel"].shape, (1,))
        self.assertEqual(act_space["accel"].dtype, np.float32)
        self.assertEqual(float(act_space["accel"].low[0]), np.float32(spec["accel_low"]))
        self.assertEqual(float(act_space["accel"].high[0]), np.float32(spec["accel_high"]))

    def test_reset_and_step_types(self):
        obs, info = self.env.reset(seed=3, options={"time_limit_s": 1.0})
        self.assertIsInstance(obs, np.ndarray)
        self.assertEqual((obs.shape, obs.dtype), ((10,), np.float32))
        self.assertTrue(INFO_KEYS <= set(info), INFO_KEYS - set(info))
        self.assertEqual(info["episode_seed"], 3)
        self.assertEqual(info["episode_step"], 0)
        self.assertEqual([info[t] for t in ("cost", *self.env.bridge_spec["reward_terms"])], [0.0] * 6)
        obs, reward, terminated, truncated, info = self.env.step(self.env.action_space.sample())
        self.assertEqual((obs.shape, obs.dtype), ((10,), np.float32))
        self.assertIs(type(reward), float)
        self.assertIs(type(terminated), bool)
        self.assertIs(type(truncated), bool)
        self.assertTrue(INFO_KEYS <= set(info), INFO_KEYS - set(info))
        self.assertEqual(info["episode_step"], 1)
        for key in ("ttc_leader_s", "ttc_follower_s"):
            self.assertIs(type(info[key]), float)
            self.assertGreaterEqual(info[key], 0.0)
        self.assertAlmostEqual(reward, sum(info[t] for t in self.env.bridge_spec["reward_terms"]), places=9)

    def test_accel_as_float_or_array_is_what_the_bridge_executes(self):
        self.env.reset(seed=4, options={"time_limit_s": 2.0})
        _, _, _, _, info = self.env.step({"lane_change": 0, "accel": 1.25})
        self.assertEqual(info["accel_commanded_mps2"], 1.25)
        _, _, _, _, info = self.env.step({"lane_change": 0, "accel": 1})
        self.assertEqual(info["accel_commanded_mps2"], 1.0)
        self.assertIs(type(info["accel_commanded_mps2"]), float)
        _, _, _, _, info = self.env.step({"lane_change": np.int64(0), "accel": np.float32([-0.5])})
        self.assertEqual(info["accel_commanded_mps2"], -0.5)
        self.assertAlmostEqual(info["accel_executed_mps2"], -0.5, places=6)
        with self.assertRaisesRegex(ValueError, "shape"):
            self.env.step({"lane_change": 0, "accel": np.zeros(3)})
        obs, _, _, _, info = self.env.step({"lane_change": 0, "accel": 0.0})  # the episode went on
        self.assertEqual(info["episode_step"], 4)

    def test_observations_keep_the_bounds_the_spec_makes_bounds(self):
        spec = self.env.bridge_spec
        names = spec["state_names"]
        low, high = np.asarray(spec["state_low"]), np.asarray(spec["state_high"])
        trace = run(self.env, 21, {"density_veh_per_km": 18, "time_limit_s": 20.0})
        changes = sum(i["lane_change_executed"] for i in trace["info"])
        self.assertGreater(changes, 0, "the scripted controller should have changed lane")
        speeds = [k for k, n in enumerate(names) if n.startswith("v_")]
        gaps = [k for k, n in enumerate(names) if n.startswith("d_")]
        ego_lane_gaps = [names.index("d_F0"), names.index("d_R0")]
        a = names.index("a_ego")
        for obs, info in zip(trace["obs"], trace["info"]):
            self.assertTrue(np.all(np.isfinite(obs)))
            # speeds are >= 0; their state_high (the speed limit) is a scaling bound, not a limit
            self.assertTrue(np.all(obs[speeds] >= low[speeds]), obs)
            # the missing-vehicle rule caps every gap at missing_gap_m = state_high
            self.assertTrue(np.all(obs[gaps] <= np.float32(high[gaps])), obs)
            # a gap is negative only where bodies overlap: alongside on the other lane, or a collision
            if not info["collided"]:
                self.assertTrue(np.all(obs[ego_lane_gaps] >= 0), obs)
            # the realised acceleration stays within the action bounds
            self.assertGreaterEqual(obs[a], np.float32(low[a]) - 1e-4)
            self.assertLessEqual(obs[a], np.float32(high[a]) + 1e-4)
            self.assertAlmostEqual(float(obs[names.index("v_ego")]), info["ego_speed_mps"], places=4)

    def test_same_seed_same_episode_other_seed_other_episode(self):
        options = {"density_veh_per_km": 15, "time_limit_s": 4.0}
        first = run(self.env, 123, options)
        again = run(self.env, 123, options)
        other = run(self.env, 124, options)
        self.assertEqual(len(first["obs"]), len(again["obs"]))
        for a, b in zip(first["obs"], again["obs"]):
            np.testing.assert_array_equal(a, b)
        self.assertEqual(first["reward"], again["reward"])
        self.assertFalse(all(np.array_equal(a, b) for a, b in zip(first["obs"], other["obs"])))

    def test_unseeded_resets_continue_the_seeded_sequence(self):
        options = {"time_limit_s": 1.0}

        def sequence():
            obs0, info0 = self.env.reset(seed=99, options=options)
            seen = [(info0["episode_seed"], obs0)]
            for _ in range(2):
                obs, info = self.env.reset(options=options)
                seen.append((info["episode_seed"], obs))
            return seen

        first, again = sequence(), sequence()
        self.assertEqual([s for s, _ in first], [s for s, _ in again])
        for (_, a), (_, b) in zip(first, again):
            np.testing.assert_array_equal(a, b)
        self.assertEqual(len({s for s, _ in first}), 3, "each reset gets another episode seed")
        self.assertFalse(np.array_equal(first[1][1], first[2][1]))

    def test_truncated_at_the_time_limit(self):
        trace = run(self.env, 5, {"time_limit_s": 2.0})
        self.assertEqual(len(trace["reward"]), 20)  # 2 s of 0.1 s steps
        self.assertEqual(trace["truncated"], [False] * 19 + [True])
        self.assertEqual(trace["terminated"], [False] * 20)
        self.assertAlmostEqual(trace["info"][-1]["sim_time_s"], 2.1, places=6)
        with self.assertRaises(BridgeError) as ctx:
            self.env.step({"lane_change": 0, "accel": 0.0})
        self.assertEqual(ctx.exception.code, "not_reset")

    def test_collision_terminates_and_reward_collision_can_be_left_out(self):
        options = {"density_veh_per_km": 40, "time_limit_s": 60.0}
        trace = run(self.env, 8, options, policy=rammer)
        self.assertTrue(trace["terminated"][-1], "full throttle should end in a collision")
        self.assertFalse(trace["truncated"][-1])
        self.assertEqual(trace["terminated"][:-1], [False] * (len(trace["reward"]) - 1))
        last = trace["info"][-1]
        self.assertTrue(last["collided"])
        self.assertEqual(last["r_collision"], -200.0)
        self.assertAlmostEqual(trace["reward"][-1], sum(last[t] for t in self.env.bridge_spec["reward_terms"]))
        self.env.close()
        try:
            with LaneChangeEnv(self.stack.address, reward_collision=False) as without:
                trace2 = run(without, 8, options, policy=rammer)
        finally:
            type(self).env = LaneChangeEnv(self.stack.address)
        self.assertEqual(len(trace2["reward"]), len(trace["reward"]))
        self.assertAlmostEqual(trace2["reward"][-1], trace["reward"][-1] + 200.0, places=9)
        self.assertEqual(trace2["reward"][:-1], trace["reward"][:-1])

    def test_box_action_format(self):
        self.env.close()
        try:
            with LaneChangeEnv(self.stack.address, action_format="box") as env:
                spec = env.bridge_spec
                self.assertEqual((env.action_space.shape, env.action_space.dtype), ((2,), np.float32))
                np.testing.assert_array_equal(env.action_space.low, np.float32([spec["accel_low"], -1.0]))
                np.testing.assert_array_equal(env.action_space.high, np.float32([spec["accel_high"], 1.0]))
                env.reset(seed=6, options={"time_limit_s": 3.0})
                _, _, _, _, info = env.step(np.float32([1.5, 0.25]))  # the first step is a decision step
                self.assertEqual((info["lane_change_commanded"], info["accel_commanded_mps2"]), (1, 1.5))
                self.assertTrue(info["lane_change_executed"])
                for _ in range(9):
                    _, _, _, _, info = env.step(np.float32([-0.5, -0.25]))
                self.assertTrue(info["lane_change_allowed"])
                _, _, _, _, info = env.step(np.float32([-0.5, -0.25]))
                self.assertEqual((info["lane_change_commanded"], info["accel_commanded_mps2"]), (0, -0.5))
                with self.assertRaisesRegex(ValueError, "2 numbers"):
                    env.step(np.zeros(3, dtype=np.float32))
                with self.assertRaisesRegex(ValueError, "score must be finite"):
                    env.step(np.float32([0.0, np.nan]))
                with self.assertRaises(BridgeError) as ctx:
                    env.step(np.float32([np.nan, 0.0]))
                self.assertEqual(ctx.exception.code, "non_finite_action")
        finally:
            type(self).env = LaneChangeEnv(self.stack.address)
        with self.assertRaisesRegex(ValueError, "action_format"):
            LaneChangeEnv(self.stack.address, action_format="tuple")

    def test_sumo_driver_needs_no_action(self):
        obs, info = self.env.reset(seed=2, options={"ego_driver": "sumo", "time_limit_s": 1.0})
        steps = 0
        while True:
            obs, reward, terminated, truncated, info = self.env.step(None)
            steps += 1
            self.assertEqual(info["lane_change_commanded"], 0)
            if terminated or truncated:
                break
        self.assertEqual(steps, 10)
        self.assertGreater(info["ego_pos_m"], 100.0)

    def test_bridge_errors_carry_the_protocol_code(self):
        self.env.reset(seed=1, options={"time_limit_s": 5.0})
        for accel in (math.nan, math.inf, -math.inf, np.float32("nan")):
            with self.assertRaises(BridgeError) as ctx:
                self.env.step({"lane_change": 0, "accel": accel})
            self.assertEqual(ctx.exception.code, "non_finite_action")
            self.assertIn("accel", str(ctx.exception))
        with self.assertRaises(BridgeError) as ctx:
            self.env.step({"lane_change": 2, "accel": 0.0})
        self.assertEqual(ctx.exception.code, "bad_request")
        self.assertIn("lane_change", ctx.exception.message)
        _, _, _, _, info = self.env.step({"lane_change": 0, "accel": 0.0})
        self.assertEqual(info["episode_step"], 1, "refused actions are not applied; the episode goes on")
        for options in ({"density_veh_per_km": 500}, {"time_limit_s": -1}, {"ego_driver": "nobody"},
                        {"density_per_lane": "yes"}, {"ego_lane_change_mode": 4096},
                        {"ego_lane_change_mode": 1.5}, {"accel_lag_alpha": 0}, {"accel_lag_alpha": 1.5},
                        {"jerk_weight": -0.005}, {"jerk_weight": "0.05"}):
            with self.assertRaises(BridgeError) as ctx:
                self.env.reset(seed=1, options=options)
            self.assertEqual(ctx.exception.code, "bad_request", options)
        with self.assertRaisesRegex(ValueError, "unknown reset option"):
            self.env.reset(seed=1, options={"density": 10})
        with self.assertRaisesRegex(ValueError, "seed"):
            self.env.reset(seed=-3)
        obs, info = self.env.reset(seed=1, options={"time_limit_s": 1.0})  # the connection still serves
        self.assertEqual(info["episode_step"], 0)
        obs, info = self.env.reset(seed=1, options={"ego_lane_change_mode": np.int64(512), "time_limit_s": 1.0})
        self.assertEqual(info["episode_step"], 0)

    def test_accel_lag_and_jerk_weight_options(self):
        self.env.reset(seed=3, options={"density_veh_per_km": 0, "accel_lag_alpha": np.float64(0.1),
                                        "jerk_weight": 0.05, "time_limit_s": 5.0})
        executed = []
        for _ in range(3):
            _, _, _, _, info = self.env.step({"lane_change": 0, "accel": 3.0})
            executed.append(info["accel_executed_mps2"])
            self.assertAlmostEqual(info["r_jerk"], -0.05 * abs(executed[-1] - (executed[-2] if len(executed) > 1
                                                                               else 0.0)), places=9)
        for got, want in zip(executed, (0.3, 0.57, 0.813)):
            self.assertAlmostEqual(got, want, places=6)

    def test_a_bridge_served_to_another_process_is_busy(self):
        self.env.close()
        try:
            # a client the bridge serves that is not a connection of this process: a bare socket
            with socket.create_connection(("127.0.0.1", self.stack.port), timeout=10):
                time.sleep(0.3)  # lets the bridge take the socket as its client before the environment connects
                with self.assertRaises(BridgeError) as ctx:
                    LaneChangeEnv(self.stack.address, timeout_s=10)
                self.assertEqual(ctx.exception.code, "busy")
                self.assertNotIn("this process", ctx.exception.message)
        finally:
            type(self).env = LaneChangeEnv(self.stack.address)

    def test_nothing_listening_is_a_connection_error(self):
        with self.assertRaises(BridgeError) as ctx:
            LaneChangeEnv(f"127.0.0.1:{bridge_processes.free_port()}", timeout_s=5)
        self.assertEqual(ctx.exception.code, "connection")
        with self.assertRaisesRegex(ValueError, "host:port"):
            LaneChangeEnv("localhost")

    @unittest.skipUnless(HAVE_GYMNASIUM, "gymnasium is not installed")
    def test_registered_with_gymnasium(self):
        import gymnasium
        self.env.close()
        try:
            env = gymnasium.make("LaneChange-v0", bridge=self.stack.address)
            self.assertIsInstance(env.unwrapped, gymnasium.Env)
            self.assertIsInstance(env.observation_space, gymnasium.spaces.Box)
            self.assertIsInstance(env.action_space, gymnasium.spaces.Dict)
            obs, _ = env.reset(seed=1, options={"time_limit_s": 1.0})
            obs, *_ = env.step(env.action_space.sample())
            self.assertEqual(obs.shape, (10,))
            env.close()
        finally:
            type(self).env = LaneChangeEnv(self.stack.address)


class LostBridgeTest(unittest.TestCase):
    def test_a_dead_bridge_is_a_connection_error(self):
        stack = bridge_processes.BridgeStack(BUILD_DIR)
        try:
            env = LaneChangeEnv(stack.address, timeout_s=10)
            env.reset(seed=1, options={"time_limit_s": 5.0})
            stack.stop()
            with self.assertRaises(BridgeError) as ctx:
                env.step({"lane_change": 0, "accel": 0.0})
            self.assertEqual(ctx.exception.code, "connection")
            with self.assertRaises(BridgeError) as ctx:
                env.reset(seed=1)
            self.assertEqual(ctx.exception.code, "connection")
            env.close()
            env.close()
        finally:
            stack.stop()


if __name__ == "__main__":
    unittest.main()
