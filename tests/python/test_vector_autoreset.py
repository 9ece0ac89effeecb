"""LaneChangeVectorEnv's autoreset modes over two real traci_bridges (each on its own real SUMO), step by step:
where the final observation and info go, the reset step of NEXT_STEP, and the episode returns and lengths
an accumulator following Gymnasium's RecordEpisodeStatistics rules computes, against replays of the same
episodes in a single LaneChangeEnv.
Usage: /usr/bin/python3 tests/python/test_vector_autoreset.py --build-dir BUILD_DIR"""
import math
import unittest

import numpy as np

import bridge_processes
from lane_change_gym import HAVE_GYMNASIUM, AutoresetMode, LaneChangeEnv, LaneChangeVectorEnv, gym_compat

BUILD_DIR = bridge_processes.build_dir_from_argv()
# dense traffic: full throttle (sub-environment 0) collides after about 5 s, coasting (sub-environment 1)
# reaches the 6 s time limit, so both end, at different steps, more than once in STEPS steps
OPTIONS = {"density_veh_per_km": 40, "time_limit_s": 6.0}
ACCEL = (5.0, 0.0)  # m/s^2 of sub-environments 0 and 1
STEPS = 130


class EpisodeStatistics:
    """Episode returns and lengths as Gymnasium's vector RecordEpisodeStatistics computes them for an
    autoreset mode: with NEXT_STEP the step after an end is the reset step and belongs to no episode; with
    SAME_STEP every step belongs to an episode and a new one starts right after an end."""

    def __init__(self, num_envs, mode):
        self.mode = mode
        self.returns = np.zeros(num_envs)
        self.lengths = np.zeros(num_envs, dtype=int)
        self.prev_dones = np.zeros(num_envs, dtype=bool)
        self.finished = [[] for _ in range(num_envs)]  # (return, length) of each ended episode
        self.in_order = []  # (return, length) of every ended episode, in the order they ended

    def step(self, rewards, terminated, truncated):
        if self.mode == AutoresetMode.SAME_STEP:
            self.returns += rewards
            self.lengths += 1
        else:
            counted = ~self.prev_dones
            self.returns[self.prev_dones] = 0
            self.lengths[self.prev_dones] = 0
            self.returns[counted] += rewards[counted]
            self.lengths[counted] += 1
        dones = np.logical_or(terminated, truncated)
        for i in np.flatnonzero(dones):
            self.finished[i].append((float(self.returns[i]), int(self.lengths[i])))
            self.in_order.append(self.finished[i][-1])
        if self.mode == AutoresetMode.SAME_STEP:
            self.returns[dones] = 0
            self.lengths[dones] = 0
        self.prev_dones = dones


class Recorder:
    """Each sub-environment's episodes as the vector environment presented them: seed, actions sent,
    observations (the first and, at the end, the final one), rewards and how they ended."""

    def __init__(self, num_envs):
        self.episodes = [[] for _ in range(num_envs)]

    def start(self, i, seed, obs):
        self.episodes[i].append({"seed": int(seed), "actions": [], "obs": [np.array(obs)], "rewards": [],
                                 "end": None})

    def step(self, i, action, obs, reward, terminated, truncated):
        episode = self.episodes[i][-1]
        episode["actions"].append(action)
        episode["obs"].append(np.array(obs))
        episode["rewards"].append(float(reward))
        if terminated or truncated:
            episode["end"] = "terminated" if terminated else "truncated"

    def ended(self, i):
        return [e for e in self.episodes[i] if e["end"] is not None]


def action(accel):
    return {"lane_change": 0, "accel": accel}


@unittest.skipUnless(gym_compat.vector_env_supported(), "the installed gymnasium is older than 1.1")
class VectorAutoresetTest(unittest.TestCase):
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

    def replay_and_compare(self, recorder, statistics):
        """Replays every ended episode in a single LaneChangeEnv: the same observations and rewards, the same
        end; and the accumulator's (return, length) are the replay's."""
        for i, address in enumerate(self.addresses):
            ended = recorder.ended(i)
            self.assertGreaterEqual(len(ended), 2, f"sub-environment {i} should have ended twice")
            truths = []
            with LaneChangeEnv(address) as env:
                for episode in ended:
                    obs, _ = env.reset(seed=episode["seed"], options=OPTIONS)
                    np.testing.assert_array_equal(obs, episode["obs"][0])
                    rewards = []
                    for k, a in enumerate(episode["actions"]):
                        obs, reward, terminated, truncated, _ = env.step(a)
                        np.testing.assert_array_equal(obs, episode["obs"][k + 1])
                        rewards.append(reward)
                        done = terminated or truncated
                        self.assertEqual(done, k == len(episode["actions"]) - 1)
                    self.assertEqual(rewards, episode["rewards"])
                    self.assertEqual("terminated" if terminated else "truncated", episode["end"])
                    truths.append((math.fsum(rewards), len(rewards)))
            self.assertEqual(len(statistics.finished[i]), len(truths))
            for (ret, length), (true_ret, true_length) in zip(statistics.finished[i], truths):
                self.assertEqual(length, true_length)
                self.assertAlmostEqual(ret, true_ret, places=9)
        self.assertEqual([e["end"] for e in recorder.ended(0)][:2], ["terminated", "terminated"])
        self.assertEqual([e["end"] for e in recorder.ended(1)][:2], ["truncated", "truncated"])

    def test_next_step_autoreset(self):
        with LaneChangeVectorEnv(self.addresses) as venv:  # NEXT_STEP is the default
            self.assertIs(venv.autoreset_mode, AutoresetMode.NEXT_STEP)
            self.assertIs(venv.metadata["autoreset_mode"], AutoresetMode.NEXT_STEP)
            recorder, statistics = Recorder(2), EpisodeStatistics(2, venv.metadata["autoreset_mode"])
            obs, infos = venv.reset(seed=8, options=OPTIONS)
            for i in range(2):
                recorder.start(i, infos["episode_seed"][i], obs[i])
            prev_done = np.zeros(2, dtype=bool)
            episode_step = np.zeros(2, dtype=int)
            reset_steps = 0
            for _ in range(STEPS):
                # the action of a sub-environment being reset is ignored: a NaN accel is never sent
                accel = [math.nan if prev_done[i] else ACCEL[i] for i in range(2)]
                obs, rewards, terminated, truncated, infos = venv.step([action(accel[i]) for i in range(2)])
                statistics.step(rewards, terminated, truncated)
                self.assertNotIn("final_obs", infos)
                self.assertNotIn("final_info", infos)
                for i in range(2):
                    if prev_done[i]:  # the reset step: the new episode's first observation and reset info
                        reset_steps += 1
                        self.assertEqual((rewards[i], terminated[i], truncated[i]), (0.0, False, False))
                        self.assertEqual(infos["episode_step"][i], 0)
                        self.assertTrue(infos["_episode_seed"][i])
                        self.assertEqual(infos["r_collision"][i], 0.0)
                        recorder.start(i, infos["episode_seed"][i], obs[i])
                        episode_step[i] = 0
                    else:
                        episode_step[i] += 1
                        self.assertEqual(infos["episode_step"][i], episode_step[i])
                        self.assertFalse(infos.get("_episode_seed", [False, False])[i])
                        recorder.step(i, action(accel[i]), obs[i], rewards[i], terminated[i], truncated[i])
                        if terminated[i]:  # the final step's own observation and info
                            self.assertTrue(infos["collided"][i])
                            self.assertEqual(infos["r_collision"][i], -200.0)
                prev_done = np.logical_or(terminated, truncated)
            self.assertGreaterEqual(reset_steps, 4)
        self.replay_and_compare(recorder, statistics)

    def test_same_step_autoreset(self):
        for mode in (AutoresetMode.SAME_STEP, "SameStep", "same_step"):
            with LaneChangeVectorEnv(self.addresses[:1], autoreset_mode=mode) as venv:
                self.assertIs(venv.metadata["autoreset_mode"], AutoresetMode.SAME_STEP)
        with LaneChangeVectorEnv(self.addresses, autoreset_mode=AutoresetMode.SAME_STEP) as venv:
            recorder, statistics = Recorder(2), EpisodeStatistics(2, venv.metadata["autoreset_mode"])
            next_step_rules = EpisodeStatistics(2, AutoresetMode.NEXT_STEP)  # a wrapper ignoring the mode
            obs, infos = venv.reset(seed=8, options=OPTIONS)
            for i in range(2):
                recorder.start(i, infos["episode_seed"][i], obs[i])
            episode_step = np.zeros(2, dtype=int)
            ends = 0
            for _ in range(STEPS):
                obs, rewards, terminated, truncated, infos = venv.step([action(ACCEL[i]) for i in range(2)])
                statistics.step(rewards, terminated, truncated)
                next_step_rules.step(rewards, terminated, truncated)
                done = np.logical_or(terminated, truncated)
                if done.any():
                    self.assertEqual(list(infos["_final_obs"]), list(done))
                    self.assertEqual(list(infos["_final_info"]), list(done))
                else:
                    self.assertNotIn("final_obs", infos)
                for i in range(2):
                    episode_step[i] += 1
                    if done[i]:
                        ends += 1
                        final = infos["final_obs"][i]
                        final_info = infos["final_info"]
                        self.assertEqual(final_info["episode_step"][i], episode_step[i])
                        self.assertTrue(final_info["_episode_step"][i])
                        self.assertEqual(bool(final_info["collided"][i]), bool(terminated[i]))
                        recorder.step(i, action(ACCEL[i]), final, rewards[i], terminated[i], truncated[i])
                        # obs[i] and the infos are the new episode's, reset within this step
                        self.assertEqual(infos["episode_step"][i], 0)
                        self.assertTrue(infos["_episode_seed"][i])
                        self.assertFalse(np.array_equal(obs[i], final))
                        recorder.start(i, infos["episode_seed"][i], obs[i])
                        episode_step[i] = 0
                    else:
                        self.assertIsNone(infos.get("final_obs", [None, None])[i])
                        self.assertEqual(infos["episode_step"][i], episode_step[i])
                        recorder.step(i, action(ACCEL[i]), obs[i], rewards[i], terminated[i], truncated[i])
            self.assertGreaterEqual(ends, 4)
        self.replay_and_compare(recorder, statistics)
        # counting as for NEXT_STEP would make every episode after the first one step short
        self.assertEqual(next_step_rules.finished[0][0], statistics.finished[0][0])
        self.assertEqual(next_step_rules.finished[0][1][1], statistics.finished[0][1][1] - 1)

    @unittest.skipUnless(HAVE_GYMNASIUM, "gymnasium is not installed")
    def test_gymnasium_vector_wrappers_accept_it(self):
        """The observation wrappers take NEXT_STEP (from gymnasium 1.4 only that mode); RecordEpisodeStatistics
        counts as EpisodeStatistics does (checked against replays above). Before gymnasium 1.4 it counts
        SAME_STEP as NEXT_STEP, so SAME_STEP is compared from 1.4 on."""
        import gymnasium
        from gymnasium.wrappers.vector import FlattenObservation, NormalizeObservation, RecordEpisodeStatistics
        modes = [AutoresetMode.NEXT_STEP]
        if gym_compat.version_tuple(gymnasium.__version__) >= (1, 4):
            modes.append(AutoresetMode.SAME_STEP)
        for mode in modes:
            with LaneChangeVectorEnv(self.addresses, autoreset_mode=mode) as venv:
                inner = NormalizeObservation(FlattenObservation(venv)) if mode == AutoresetMode.NEXT_STEP else venv
                wrapped = RecordEpisodeStatistics(inner)
                statistics = EpisodeStatistics(2, mode)
                wrapped.reset(seed=8, options=OPTIONS)
                for _ in range(STEPS):
                    _, rewards, terminated, truncated, _ = wrapped.step([action(a) for a in ACCEL])
                    statistics.step(rewards, terminated, truncated)
                self.assertGreaterEqual(len(statistics.in_order), 4)
                self.assertEqual(list(wrapped.length_queue), [length for _, length in statistics.in_order])
                np.testing.assert_allclose(list(wrapped.return_queue), [ret for ret, _ in statistics.in_order])


if __name__ == "__main__":
    unittest.main()
