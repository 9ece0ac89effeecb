"""What the package declares to Gymnasium, checked without a bridge: the gymnasium version guard of the vector
environment (an old gymnasium simulated by a stub module), autoreset modes, render modes, metadata. Every
check here runs before anything connects (the addresses have nothing listening)."""
import contextlib
import sys
import types
import unittest

import bridge_processes
from lane_change_gym import (HAVE_GYMNASIUM, MIN_VECTOR_GYMNASIUM, RENDER_MODES, AutoresetMode, BridgeError,
                             GymnasiumVersionError, LaneChangeEnv, LaneChangeVectorEnv, RenderModeError,
                             SafeLaneChangeEnv, env_spec, gym_compat, rendering)

NOWHERE = f"127.0.0.1:{bridge_processes.free_port()}"  # nothing listens here


@contextlib.contextmanager
def gymnasium_stub(version):
    """sys.modules["gymnasium"] is a bare module with this __version__ (the real one, if any, is put back)."""
    saved = sys.modules.get("gymnasium")
    stub = types.ModuleType("gymnasium")
    stub.__version__ = version
    sys.modules["gymnasium"] = stub
    try:
        yield stub
    finally:
        if saved is None:
            del sys.modules["gymnasium"]
        else:
            sys.modules["gymnasium"] = saved


class VersionGuardTest(unittest.TestCase):
    def test_version_tuple(self):
        for text, want in (("1.1.0", (1, 1)), ("0.29.1", (0, 29)), ("1.0.0a2", (1, 0)), ("1.2.3.dev0", (1, 2)),
                           ("10.0", (10, 0)), ("unknown", (0, 0))):
            self.assertEqual(gym_compat.version_tuple(text), want, text)
        self.assertEqual(MIN_VECTOR_GYMNASIUM, (1, 1))

    def test_old_gymnasium_is_refused_naming_its_version(self):
        for version in ("0.29.1", "1.0.0", "1.0.0a2"):
            with gymnasium_stub(version):
                self.assertEqual(gym_compat.gymnasium_version(), version)
                self.assertFalse(gym_compat.vector_env_supported())
                with self.assertRaises(GymnasiumVersionError) as ctx:
                    gym_compat.require_vector_gymnasium()
                self.assertIn(f"gymnasium {version} is installed", str(ctx.exception))
                self.assertIn(">= 1.1", str(ctx.exception))
                # the constructor refuses before it connects (otherwise this would be a connection error)
                with self.assertRaises(GymnasiumVersionError):
                    LaneChangeVectorEnv([NOWHERE], timeout_s=5)
                # the single environment does not care: it gets as far as connecting
                with self.assertRaises(BridgeError) as ctx:
                    LaneChangeEnv(NOWHERE, timeout_s=5)
                self.assertEqual(ctx.exception.code, "connection")

    def test_gymnasium_1_1_and_later_pass(self):
        for version in ("1.1.0", "1.1.1", "1.2.3", "1.3.0", "2.0.0"):
            with gymnasium_stub(version):
                self.assertTrue(gym_compat.vector_env_supported())
                gym_compat.require_vector_gymnasium()
                with self.assertRaises(BridgeError) as ctx:
                    LaneChangeVectorEnv([NOWHERE], timeout_s=5)
                self.assertEqual(ctx.exception.code, "connection")

    def test_without_gymnasium_the_vector_env_is_offered(self):
        if HAVE_GYMNASIUM:
            self.skipTest("gymnasium is installed")
        self.assertIsNone(gym_compat.gymnasium_version())
        self.assertTrue(gym_compat.vector_env_supported())
        gym_compat.require_vector_gymnasium()


class AutoresetModeTest(unittest.TestCase):
    def test_names_and_values_are_gymnasiums(self):
        self.assertEqual({m.name: m.value for m in AutoresetMode},
                         {"NEXT_STEP": "NextStep", "SAME_STEP": "SameStep", "DISABLED": "Disabled"})
        if HAVE_GYMNASIUM and hasattr(sys.modules["gymnasium"], "vector"):
            import gymnasium.vector
            if hasattr(gymnasium.vector, "AutoresetMode"):
                self.assertIs(AutoresetMode, gymnasium.vector.AutoresetMode)

    def test_parsing(self):
        for value in (AutoresetMode.NEXT_STEP, "NextStep", "next_step", "NEXT_STEP"):
            self.assertIs(gym_compat.autoreset_mode(value), AutoresetMode.NEXT_STEP)
        for value in (AutoresetMode.SAME_STEP, "SameStep", "same_step"):
            self.assertIs(gym_compat.autoreset_mode(value), AutoresetMode.SAME_STEP)
        for bad in ("next", 1, None):
            with self.assertRaisesRegex(ValueError, "NEXT_STEP.*SAME_STEP"):
                gym_compat.autoreset_mode(bad)

    @unittest.skipUnless(gym_compat.vector_env_supported(), "the installed gymnasium is older than 1.1")
    def test_vector_env_checks_its_arguments_before_connecting(self):
        with self.assertRaisesRegex(ValueError, "DISABLED is not offered"):
            LaneChangeVectorEnv([NOWHERE], autoreset_mode=AutoresetMode.DISABLED)
        with self.assertRaisesRegex(ValueError, "autoreset_mode must be one of"):
            LaneChangeVectorEnv([NOWHERE], autoreset_mode="sometimes")
        with self.assertRaisesRegex(ValueError, "listed twice.*0 and 2"):
            LaneChangeVectorEnv([NOWHERE, "127.0.0.1:1", ("127.0.0.1", int(NOWHERE.split(":")[1]))])
        with self.assertRaises(RenderModeError):
            LaneChangeVectorEnv([NOWHERE], render_mode="human")

    def test_metadata_declared(self):
        self.assertIs(LaneChangeVectorEnv.metadata["autoreset_mode"], AutoresetMode.NEXT_STEP)
        self.assertEqual(LaneChangeVectorEnv.metadata["render_modes"], [])
        self.assertIsInstance(LaneChangeVectorEnv.metadata["autoreset_mode"], AutoresetMode)


class RenderModeTest(unittest.TestCase):
    def test_only_none(self):
        self.assertEqual(RENDER_MODES, [])
        for cls in (LaneChangeEnv, SafeLaneChangeEnv):
            self.assertEqual(cls.metadata["render_modes"], [])
            self.assertIsNone(cls.render_mode)
        self.assertIsNone(rendering.check_render_mode(None))

    def test_other_modes_are_refused_naming_the_accepted_ones(self):
        for mode in ("human", "rgb_array", "ansi", ""):
            with self.assertRaises(RenderModeError) as ctx:
                LaneChangeEnv(NOWHERE, render_mode=mode)  # before connecting: not a connection error
            self.assertIsInstance(ctx.exception, ValueError)
            self.assertIsInstance(ctx.exception, TypeError)
            self.assertIn("accepted: None", str(ctx.exception))
            self.assertIn("sumo-gui", str(ctx.exception))

    def test_a_caller_that_retries_without_render_mode_on_type_error(self):
        """Stable-Baselines3's make_vec_env asks for render_mode='rgb_array' and retries without it on TypeError."""
        attempts = []

        def make(**kwargs):
            attempts.append(kwargs)
            return LaneChangeEnv(NOWHERE, timeout_s=5, **kwargs)

        with self.assertRaises(BridgeError) as ctx:  # the retry gets as far as connecting
            try:
                make(render_mode="rgb_array")
            except TypeError:
                make()
        self.assertEqual(ctx.exception.code, "connection")
        self.assertEqual(attempts, [{"render_mode": "rgb_array"}, {}])


class SpecComparisonTest(unittest.TestCase):
    def test_differing_fields(self):
        spec = {"state_names": ["a"], "state_low": [0], "state_high": [1], "accel_low": -1, "accel_high": 1,
                "lane_change_actions": 2, "reward_terms": ["r"], "sumo_version": "x"}
        self.assertEqual(env_spec.differing_fields(spec, dict(spec, sumo_version="y")), [])
        self.assertEqual(env_spec.differing_fields(spec, dict(spec, state_high=[2], accel_low=-2)),
                         ["state_high", "accel_low"])


if __name__ == "__main__":
    unittest.main()
