"""Gymnasium-API access to the lane-change environment served by traci_bridge (PROTOCOL.md).

    from lane_change_gym import LaneChangeEnv
    env = LaneChangeEnv("127.0.0.1:9100")
    obs, info = env.reset(seed=7, options={"density_veh_per_km": 15, "time_limit_s": 60})
    obs, reward, terminated, truncated, info = env.step({"lane_change": 0, "accel": 1.0})
    env.close()

With gymnasium importable, LaneChangeEnv is a gymnasium.Env, the spaces are gymnasium.spaces and the
id "LaneChange-v0" is registered (gymnasium.make("LaneChange-v0", bridge="127.0.0.1:9100")).
LaneChangeVectorEnv (gymnasium >= 1.1 when gymnasium is installed) takes autoreset_mode=AutoresetMode.*.
"""
from .env import LaneChangeEnv
from .gym_compat import MIN_VECTOR_GYMNASIUM, AutoresetMode, GymnasiumVersionError
from .messages import RESET_OPTIONS
from .protocol import PROTOCOL_VERSION, BridgeConnection, BridgeError
from .rendering import RENDER_MODES, RenderModeError
from .safe_env import SafeLaneChangeEnv
from .spaces import HAVE_GYMNASIUM
from .vector_env import LaneChangeVectorEnv

__version__ = "0.1.0"
ENV_ID = "LaneChange-v0"  # the gymnasium id of LaneChangeEnv

__all__ = ["AutoresetMode", "BridgeConnection", "BridgeError", "ENV_ID", "GymnasiumVersionError", "HAVE_GYMNASIUM",
           "LaneChangeEnv", "LaneChangeVectorEnv", "MIN_VECTOR_GYMNASIUM", "PROTOCOL_VERSION", "RENDER_MODES",
           "RESET_OPTIONS", "RenderModeError", "SafeLaneChangeEnv"]

if HAVE_GYMNASIUM:
    import gymnasium as _gym

    if ENV_ID not in _gym.registry:
        _gym.register(id=ENV_ID, entry_point="lane_change_gym.env:LaneChangeEnv")
