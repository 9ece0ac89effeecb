"""The environment spec of the hello reply, checked, and the spaces built from it."""
import math

import numpy as np

from . import spaces
from .protocol import BridgeError

_REQUIRED_KEYS = ("state_names", "state_low", "state_high", "accel_low", "accel_high", "lane_change_actions",
                  "reward_terms")  # spec fields the spaces and infos need


def _finite_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def check_spec(spec):
    """Raises BridgeError('bad_reply') naming the field when the spec lacks what this package needs."""
    missing = [key for key in _REQUIRED_KEYS if key not in spec]
    if missing:
        raise BridgeError("bad_reply", f"the bridge's spec lacks {', '.join(missing)}")
    names = spec["state_names"]
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise BridgeError("bad_reply", "spec.state_names must be a non-empty list of strings")
    for key in ("state_low", "state_high"):
        bounds = spec[key]
        if not isinstance(bounds, list) or len(bounds) != len(names) or not all(map(_finite_number, bounds)):
            raise BridgeError("bad_reply", f"spec.{key} must be {len(names)} finite numbers, got {bounds!r}")
    if any(lo > hi for lo, hi in zip(spec["state_low"], spec["state_high"])):
        raise BridgeError("bad_reply", "spec.state_low is above spec.state_high somewhere")
    if not (_finite_number(spec["accel_low"]) and _finite_number(spec["accel_high"])
            and spec["accel_low"] < spec["accel_high"]):
        raise BridgeError("bad_reply", f"spec.accel_low/accel_high must be finite with low < high, got "
                                       f"{spec['accel_low']!r}, {spec['accel_high']!r}")
    n = spec["lane_change_actions"]
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise BridgeError("bad_reply", f"spec.lane_change_actions must be an integer >= 1, got {n!r}")
    terms = spec["reward_terms"]
    if not isinstance(terms, list) or not all(isinstance(t, str) for t in terms):
        raise BridgeError("bad_reply", "spec.reward_terms must be a list of strings")


def observation_space(spec):
    """Box(state_low, state_high) in float32: bounds for scaling (see README: some values may lie outside)."""
    return spaces.Box(np.asarray(spec["state_low"], dtype=np.float32),
                      np.asarray(spec["state_high"], dtype=np.float32), dtype=np.float32)


def action_space(spec):
    """Dict(lane_change: Discrete(lane_change_actions), accel: Box(accel_low, accel_high, (1,)) in m/s^2)."""
    return spaces.Dict({
        "lane_change": spaces.Discrete(spec["lane_change_actions"]),
        "accel": spaces.Box(np.float32(spec["accel_low"]), np.float32(spec["accel_high"]), shape=(1,),
                            dtype=np.float32),
    })


def box_action_space(spec):
    """Box([accel_low, -1], [accel_high, 1]) in float32: x[0] is accel (m/s^2), x[1] > 0 asks a lane change."""
    return spaces.Box(np.asarray([spec["accel_low"], -1.0], dtype=np.float32),
                      np.asarray([spec["accel_high"], 1.0], dtype=np.float32), dtype=np.float32)


def differing_fields(spec, other):
    """The fields the spaces and infos are built from that differ between two specs (list of names)."""
    return [key for key in _REQUIRED_KEYS if spec.get(key) != other.get(key)]
