"""Per-environment results put into batches, and batched actions split per environment (vector env)."""
from collections.abc import Mapping

import numpy as np


def add_info(infos, info, index, num_envs):
    """Puts sub-environment index's info into the batched infos (gymnasium's layout: arrays + '_key' masks).

    Booleans, ints and floats become bool, int64 and float64 arrays (an int array turns float64 when a float
    arrives), anything else an object array; a nested dict is batched the same way, recursively.
    """
    for key, value in info.items():
        if isinstance(value, dict):
            infos[key] = add_info(infos.get(key, {}), value, index, num_envs)
        else:
            if key not in infos:
                if isinstance(value, (bool, np.bool_)):
                    infos[key] = np.zeros(num_envs, dtype=bool)
                elif isinstance(value, (int, np.integer)):
                    infos[key] = np.zeros(num_envs, dtype=np.int64)
                elif isinstance(value, (float, np.floating)):
                    infos[key] = np.zeros(num_envs, dtype=np.float64)
                else:
                    infos[key] = np.full(num_envs, None, dtype=object)
            elif infos[key].dtype == np.int64 and isinstance(value, (float, np.floating)):
                infos[key] = infos[key].astype(np.float64)  # ints came first, then a float
            infos[key][index] = value
        mask = infos.setdefault("_" + key, np.zeros(num_envs, dtype=bool))
        mask[index] = True
    return infos


def split_actions(actions, num_envs, action_format):
    """One action per sub-environment from a batch: a list of num_envs actions, None (SUMO drives), a
    (num_envs, 2) array (action_format "box") or {"lane_change": (num_envs,), "accel": (num_envs,) or
    (num_envs, 1)} ("dict"). ValueError naming the problem otherwise."""
    if isinstance(actions, (list, tuple)):
        if len(actions) != num_envs:
            raise ValueError(f"step: {len(actions)} actions for {num_envs} sub-environments")
        return list(actions)
    if actions is None:
        return [None] * num_envs
    if action_format == "box":
        actions = np.asarray(actions)
        if actions.shape != (num_envs, 2):
            raise ValueError(f"step: box actions must have shape ({num_envs}, 2), got {actions.shape}")
        return list(actions)
    if not isinstance(actions, Mapping) or "lane_change" not in actions or "accel" not in actions:
        raise ValueError("step: actions must be {'lane_change': (num_envs,), 'accel': (num_envs,) or "
                         "(num_envs, 1)} or a list of per-environment action dicts")
    lane_change = np.asarray(actions["lane_change"]).reshape(-1)
    accel = np.asarray(actions["accel"])
    if lane_change.shape != (num_envs,):
        raise ValueError(f"step: actions['lane_change'] must have {num_envs} values, got shape "
                         f"{np.shape(actions['lane_change'])}")
    if accel.shape not in ((num_envs,), (num_envs, 1)):
        raise ValueError(f"step: actions['accel'] must have shape ({num_envs},) or ({num_envs}, 1), "
                         f"got {accel.shape}")
    accel = accel.reshape(num_envs)
    return [{"lane_change": lane_change[i], "accel": accel[i]} for i in range(num_envs)]
