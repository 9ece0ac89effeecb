"""Requests built from Python values (reset options, actions) and step replies turned into obs/info."""
import math
from collections.abc import Mapping

import numpy as np

from .protocol import BridgeError

RESET_OPTIONS = ("density_veh_per_km", "density_per_lane", "time_limit_s", "ego_driver",
                 "ego_lane_change_mode", "accel_lag_alpha", "jerk_weight")  # reset() options
MAX_SEED = 2**64 - 1  # largest seed the bridge accepts
_REPLY_FIELDS = ("state", "reward", "reward_terms", "cost", "ttc_leader_s", "ttc_follower_s", "terminated",
                 "truncated", "lane_change_allowed", "info")  # fields every reset/step reply has
_UNIT_SUFFIXES = ("_m", "_s", "_mps", "_mps2")  # info names ending so are physical quantities (floats)


def _plain(value):
    """numpy scalars and 0-d arrays as Python values, so that json can write them."""
    if isinstance(value, np.ndarray) and value.shape == ():
        return value.item()
    if isinstance(value, np.generic):
        return value.item()
    return value


def check_seed(seed):
    """The seed as a Python int in [0, 2^64-1]; ValueError naming the problem otherwise."""
    seed = _plain(seed)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ValueError(f"seed must be an integer in [0, 2^64-1] or None, got {seed!r} ({type(seed).__name__})")
    if not 0 <= seed <= MAX_SEED:
        raise ValueError(f"seed must be in [0, 2^64-1], got {seed}")
    return seed


def reset_request(seed, options):
    """The reset request; unknown option names raise ValueError (values are checked by the bridge)."""
    options = {} if options is None else options
    if not isinstance(options, Mapping):
        raise ValueError(f"options must be a dict, got {type(options).__name__}")
    unknown = sorted(set(options) - set(RESET_OPTIONS))
    if unknown:
        raise ValueError(f"unknown reset option(s) {', '.join(map(str, unknown))}; "
                         f"known: {', '.join(RESET_OPTIONS)}")
    request = {"type": "reset", "seed": seed}
    request.update({key: _plain(value) for key, value in options.items()})
    return request


def _scalar(name, value):
    """One number from a Python/numpy scalar or a one-element array; ValueError otherwise."""
    if isinstance(value, (list, tuple)):
        value = np.asarray(value)
    if isinstance(value, np.ndarray):
        if value.size != 1:
            raise ValueError(f"action['{name}'] must be a scalar or a one-element array, got shape {value.shape}")
        value = value.reshape(()).item()
    value = _plain(value)
    if isinstance(value, bool) and name == "accel":
        raise ValueError("action['accel'] must be a number in m/s^2, got a bool")
    if not isinstance(value, (int, float)):
        raise ValueError(f"action['{name}'] must be a number, got {value!r} ({type(value).__name__})")
    return value


def step_request(action):
    """The step request for {'lane_change': 0/1, 'accel': m/s^2 (scalar or shape (1,))}, or None (SUMO drives).

    Values are sent as given: the bridge clips accel, answers a non-finite accel with non_finite_action and
    a lane_change other than 0/1 with bad_request (neither is applied; the episode goes on).
    """
    if action is None:
        return {"type": "step"}
    if not isinstance(action, Mapping):
        raise ValueError(f"action must be a dict with 'lane_change' and 'accel', got {type(action).__name__}")
    missing = [key for key in ("lane_change", "accel") if key not in action]
    if missing:
        raise ValueError(f"action lacks {', '.join(missing)} (it needs 'lane_change' 0/1 and 'accel' in m/s^2)")
    lane_change = _scalar("lane_change", action["lane_change"])
    if isinstance(lane_change, bool):
        lane_change = int(lane_change)
    accel = float(_scalar("accel", action["accel"]))
    return {"type": "step", "accel": accel, "lane_change": lane_change}


def box_action(x):
    """The dict action of a flat action x = [accel m/s^2, lane change score]: change when the score is > 0."""
    if x is None:
        return None
    x = np.asarray(x)
    if x.shape != (2,) or x.dtype.kind not in "iuf":
        raise ValueError(f"a box action must be 2 numbers [accel_mps2, lane_change_score], got shape {x.shape} "
                         f"of {x.dtype}")
    score = float(x[1])
    if not np.isfinite(score):
        raise ValueError(f"the box action's lane change score must be finite, got {score}")
    return {"lane_change": int(score > 0.0), "accel": float(x[0])}


def _number(reply, key):
    value = reply.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BridgeError("bad_reply", f"reply field {key} must be a number, got {value!r}")
    return float(value)


def _ttc(reply, key):
    value = reply.get(key)
    if value is None:
        return math.inf  # null: no such vehicle, or not closing
    return _number(reply, key)


def _flag(reply, key):
    value = reply.get(key)
    if not isinstance(value, bool):
        raise BridgeError("bad_reply", f"reply field {key} must be true or false, got {value!r}")
    return value


def parse_step_reply(reply, spec):
    """(obs float32, reward, cost, terminated, truncated, info) from a reset or step reply."""
    missing = [key for key in _REPLY_FIELDS if key not in reply]
    if missing:
        raise BridgeError("bad_reply", f"{reply.get('type', 'step')} reply lacks {', '.join(missing)}")
    state = reply["state"]
    n = len(spec["state_names"])
    if (not isinstance(state, list) or len(state) != n
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in state)):
        raise BridgeError("bad_reply", f"reply state must be {n} numbers, got {state!r}")
    terms = reply["reward_terms"]
    if not isinstance(terms, dict):
        raise BridgeError("bad_reply", "reply reward_terms must be an object")
    if not isinstance(reply["info"], dict):
        raise BridgeError("bad_reply", "reply info must be an object")
    info = dict(reply["info"])
    for key, value in info.items():  # the bridge writes 1.0 as 1: quantities with a unit are floats
        if key.endswith(_UNIT_SUFFIXES) and isinstance(value, int) and not isinstance(value, bool):
            info[key] = float(value)
    for term in spec["reward_terms"]:
        info[term] = _number(terms, term)
    info["cost"] = _number(reply, "cost")
    info["ttc_leader_s"] = _ttc(reply, "ttc_leader_s")
    info["ttc_follower_s"] = _ttc(reply, "ttc_follower_s")
    info["lane_change_allowed"] = _flag(reply, "lane_change_allowed")
    obs = np.asarray(state, dtype=np.float32)
    return (obs, _number(reply, "reward"), info["cost"], _flag(reply, "terminated"), _flag(reply, "truncated"),
            info)
