"""LaneChangeVectorEnv: several bridges stepped together, in the Gymnasium VectorEnv form."""
from collections.abc import Mapping

import numpy as np

from . import messages, spaces
from .env import LaneChangeEnv
from .protocol import BridgeError

try:
    import gymnasium.vector as _gym_vector
except ImportError:  # gymnasium is optional
    _gym_vector = None

_Base = _gym_vector.VectorEnv if _gym_vector is not None else object  # gymnasium's VectorEnv when present


def _sub_env_error(index, env, error):
    return BridgeError(error.code, f"sub-environment {index} ({env.bridge_address}): {error.message}")


def _add_info(infos, info, index, num_envs):
    """Puts sub-environment index's info into the batched infos (gymnasium's layout: arrays + '_key' masks)."""
    for key, value in info.items():
        if isinstance(value, dict):
            nested = infos.get(key, {})
            infos[key] = _add_info(nested, value, index, num_envs)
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


class LaneChangeVectorEnv(_Base):
    """One LaneChangeEnv per bridge address, stepped together (requests go out to all, then replies are read).

    Batched: obs (num_envs, 10) float32, rewards (num_envs,) float64, terminated / truncated (num_envs,)
    bool, infos a dict of arrays (with '_key' masks), actions {"lane_change": (num_envs,) ints,
    "accel": (num_envs,) or (num_envs, 1) floats} or a list of per-environment action dicts (with
    action_format="box": a (num_envs, 2) array). Keyword arguments go to every LaneChangeEnv.
    Autoreset (same step): when sub-environment i ends, it is reset within the same step() call; obs[i] is
    then the new episode's first observation, rewards/terminated/truncated[i] are those of the final step,
    and infos["final_obs"][i] / infos["final_info"] hold the final step's observation and info (masks
    infos["_final_obs"], infos["_final_info"]). The automatic reset uses the options of the last reset()
    call and a seed drawn from that sub-environment's np_random.
    """

    metadata = {"render_modes": [], "autoreset_mode": "same_step"}  # see the class docstring

    def __init__(self, bridges, **env_kwargs):
        bridges = list(bridges)
        if not bridges:
            raise ValueError("LaneChangeVectorEnv needs at least one bridge address")
        self.envs = []  # the sub-environments, one per bridge (LaneChangeEnv)
        try:
            for bridge in bridges:
                self.envs.append(LaneChangeEnv(bridge, **env_kwargs))
        except BaseException:
            for env in self.envs:
                env.close()
            raise
        first = self.envs[0]
        for index, env in enumerate(self.envs[1:], start=1):
            if env.observation_space != first.observation_space or env.action_space != first.action_space:
                self.close()
                raise ValueError(f"bridge {env.bridge_address} (sub-environment {index}) serves other spaces "
                                 f"than {first.bridge_address}")
        if hasattr(_gym_vector, "AutoresetMode"):  # gymnasium >= 1.0 names the mode with an enum
            self.metadata = dict(self.metadata, autoreset_mode=_gym_vector.AutoresetMode.SAME_STEP)
        self.num_envs = len(self.envs)  # number of sub-environments
        self.bridge_spec = first.bridge_spec  # the spec the bridges sent (dict)
        self.single_observation_space = first.observation_space  # one sub-environment's observation space
        self.single_action_space = first.action_space  # one sub-environment's action space
        self.observation_space = spaces.batch_space(first.observation_space, self.num_envs)  # batched obs
        self.action_space = spaces.batch_space(first.action_space, self.num_envs)  # batched actions
        self.render_mode = None  # no rendering
        self.closed = False  # True after close()
        self._options = None  # options of the last reset(), used by automatic resets

    def reset(self, *, seed=None, options=None):
        """Resets every sub-environment; seed s seeds sub-environment i with s + i (or pass a list of seeds)."""
        if seed is None or isinstance(seed, (list, tuple)):
            seeds = [None] * self.num_envs if seed is None else list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"reset: {len(seeds)} seeds for {self.num_envs} sub-environments")
        else:
            seeds = [messages.check_seed(seed) + i for i in range(self.num_envs)]
        for env, s in zip(self.envs, seeds):  # every argument is checked before anything is sent
            if s is not None:
                messages.check_seed(s)
            messages.reset_request(0, dict(env.default_options, **(options or {})))
        self._options = dict(options) if options else None
        sent = self._send_all(range(self.num_envs), lambda i: self.envs[i]._send_reset(seeds[i], self._options))
        results = self._gather(sent, lambda env: env._receive_reset())
        infos = {}
        for i, (_, info) in enumerate(results):
            _add_info(infos, info, i, self.num_envs)
        return np.stack([obs for obs, _ in results]), infos

    def step(self, actions):
        """One 0.1 s step of every sub-environment; returns (obs, rewards, terminated, truncated, infos)."""
        requests = [env._step_request(a) for env, a in zip(self.envs, self._split_actions(actions))]  # all checked
        sent = self._send_all(range(self.num_envs), lambda i: self.envs[i]._connection.send(requests[i]))
        results = self._gather(sent, lambda env: env._receive_step())
        obs = np.stack([r[0] for r in results])
        rewards = np.array([r[1] for r in results], dtype=np.float64)
        terminated = np.array([r[3] for r in results], dtype=bool)
        truncated = np.array([r[4] for r in results], dtype=bool)
        step_infos = [r[5] for r in results]
        ended = [i for i in range(self.num_envs) if terminated[i] or truncated[i]]
        infos = {}
        if ended:
            sent = self._send_all(ended, lambda i: self.envs[i]._send_reset(None, self._options))
            resets = self._gather(sent, lambda env: env._receive_reset())
            final_obs = np.full(self.num_envs, None, dtype=object)
            final_info = {}
            for i, (reset_obs, reset_info) in zip(ended, resets):
                final_obs[i] = obs[i].copy()
                _add_info(final_info, step_infos[i], i, self.num_envs)
                obs[i] = reset_obs
                step_infos[i] = reset_info  # the new episode's info, as gymnasium's same-step autoreset
            infos["final_obs"] = final_obs
            infos["_final_obs"] = np.array([x is not None for x in final_obs])
            infos["final_info"] = final_info
            infos["_final_info"] = infos["_final_obs"].copy()
        for i, info in enumerate(step_infos):
            _add_info(infos, info, i, self.num_envs)
        return obs, rewards, terminated, truncated, infos

    def close(self, **kwargs):
        """Closes every sub-environment's connection; safe to call more than once."""
        for env in getattr(self, "envs", []):
            env.close()
        self.closed = True

    def _split_actions(self, actions):
        if isinstance(actions, (list, tuple)):
            if len(actions) != self.num_envs:
                raise ValueError(f"step: {len(actions)} actions for {self.num_envs} sub-environments")
            return list(actions)
        if actions is None:
            return [None] * self.num_envs
        if self.envs[0].action_format == "box":
            actions = np.asarray(actions)
            if actions.shape != (self.num_envs, 2):
                raise ValueError(f"step: box actions must have shape ({self.num_envs}, 2), got {actions.shape}")
            return list(actions)
        if not isinstance(actions, Mapping) or "lane_change" not in actions or "accel" not in actions:
            raise ValueError("step: actions must be {'lane_change': (num_envs,), 'accel': (num_envs,) or "
                             "(num_envs, 1)} or a list of per-environment action dicts")
        lane_change = np.asarray(actions["lane_change"]).reshape(-1)
        accel = np.asarray(actions["accel"])
        if lane_change.shape != (self.num_envs,):
            raise ValueError(f"step: actions['lane_change'] must have {self.num_envs} values, got shape "
                             f"{np.shape(actions['lane_change'])}")
        if accel.shape not in ((self.num_envs,), (self.num_envs, 1)):
            raise ValueError(f"step: actions['accel'] must have shape ({self.num_envs},) or ({self.num_envs}, 1),"
                             f" got {accel.shape}")
        accel = accel.reshape(self.num_envs)
        return [{"lane_change": lane_change[i], "accel": accel[i]} for i in range(self.num_envs)]

    def _send_all(self, indices, send):
        """Sends one request per listed sub-environment; on a failure reads the replies of those already
        sent (so every connection stays in step) and raises, naming the sub-environment."""
        sent = []
        for i in indices:
            try:
                send(i)
            except BridgeError as e:
                try:
                    self._gather(sent, lambda env: env._connection.receive())
                except BridgeError:
                    pass
                raise _sub_env_error(i, self.envs[i], e) from e
            sent.append(i)
        return sent

    def _gather(self, indices, receive):
        """Reads one reply per listed sub-environment (all of them, even after an error), then raises the
        first error, naming its sub-environment."""
        results, first_error = [], None
        for i in indices:
            try:
                results.append(receive(self.envs[i]))
            except BridgeError as e:
                results.append(None)
                if first_error is None:
                    first_error = _sub_env_error(i, self.envs[i], e)
        if first_error is not None:
            raise first_error
        return results

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
