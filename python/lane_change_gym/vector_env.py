"""LaneChangeVectorEnv: several bridges stepped together, in the Gymnasium (>= 1.1) VectorEnv form."""
import numpy as np

from . import batching, gym_compat, messages, spaces
from .env import LaneChangeEnv
from .gym_compat import AutoresetMode
from .protocol import BridgeError, parse_address
from .rendering import RENDER_MODES

try:
    import gymnasium.vector as _gym_vector
except ImportError:  # gymnasium is optional
    _gym_vector = None

# gymnasium's VectorEnv when a gymnasium with autoreset modes (>= 1.1) is importable; older ones are refused
_Base = _gym_vector.VectorEnv if hasattr(_gym_vector, "AutoresetMode") else object
_OFFERED_MODES = (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)  # autoreset modes this class implements


def _sub_env_error(index, env, error):
    return BridgeError(error.code, f"sub-environment {index} ({env.bridge_address}): {error.message}")


class LaneChangeVectorEnv(_Base):
    """One LaneChangeEnv per bridge address, stepped together (requests go out to all, then replies are read).

    Batched: obs (num_envs, 10) float32, rewards (num_envs,) float64, terminated / truncated (num_envs,)
    bool, infos a dict of arrays (with '_key' masks), actions {"lane_change": (num_envs,) ints,
    "accel": (num_envs,) or (num_envs, 1) floats} or a list of per-environment action dicts (with
    action_format="box": a (num_envs, 2) array). Keyword arguments other than autoreset_mode go to every
    LaneChangeEnv.

    autoreset_mode (also in metadata["autoreset_mode"]; an AutoresetMode, its value or its name):
    - AutoresetMode.NEXT_STEP (the default, as gymnasium's): the step on which sub-environment i ends
      returns its final observation and info as they are; the next step() resets it instead of stepping it
      (its action is ignored) and returns the reset observation and info, reward 0, terminated and
      truncated False.
    - AutoresetMode.SAME_STEP: sub-environment i is reset within the step() it ends on; obs[i] and the
      infos are then the new episode's first, rewards/terminated/truncated[i] those of the final step, and
      infos["final_obs"][i] / infos["final_info"] the final step's observation and info (masks
      infos["_final_obs"], infos["_final_info"]).
    An automatic reset uses the options of the last reset() call and a seed drawn from that
    sub-environment's np_random.
    """

    metadata = {"render_modes": list(RENDER_MODES), "autoreset_mode": AutoresetMode.NEXT_STEP}  # per instance

    def __init__(self, bridges, *, autoreset_mode=AutoresetMode.NEXT_STEP, **env_kwargs):
        gym_compat.require_vector_gymnasium()
        mode = gym_compat.autoreset_mode(autoreset_mode)
        if mode not in _OFFERED_MODES:
            raise ValueError(f"autoreset_mode {mode} is not offered; use AutoresetMode.NEXT_STEP or "
                             f"AutoresetMode.SAME_STEP")
        bridges = list(bridges)
        if not bridges:
            raise ValueError("LaneChangeVectorEnv needs at least one bridge address")
        addresses = [parse_address(b) for b in bridges]
        for index, address in enumerate(addresses):
            if address in addresses[:index]:
                raise ValueError(f"bridge {address[0]}:{address[1]} is listed twice (sub-environments "
                                 f"{addresses.index(address)} and {index}); a bridge serves one client at a time")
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
        self.autoreset_mode = mode  # the AutoresetMode in use (see the class docstring)
        self.metadata = dict(self.metadata, autoreset_mode=mode)  # render_modes, autoreset_mode
        self.num_envs = len(self.envs)  # number of sub-environments
        self.bridge_spec = first.bridge_spec  # the spec the bridges sent (dict)
        self.single_observation_space = first.observation_space  # one sub-environment's observation space
        self.single_action_space = first.action_space  # one sub-environment's action space
        self.observation_space = spaces.batch_space(first.observation_space, self.num_envs)  # batched obs
        self.action_space = spaces.batch_space(first.action_space, self.num_envs)  # batched actions
        self.render_mode = first.render_mode  # None: nothing is rendered
        self.closed = False  # True after close()
        self._options = None  # options of the last reset(), used by automatic resets
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)  # ended, not reset yet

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
        results, error = self._exchange(range(self.num_envs),
                                        lambda i: self.envs[i]._send_reset(seeds[i], self._options),
                                        lambda i: self.envs[i]._receive_reset())
        for i, result in enumerate(results):
            if result is not None:
                self._needs_reset[i] = False
        if error is not None:
            raise error
        infos = {}
        for i, (_, info) in enumerate(results):
            batching.add_info(infos, info, i, self.num_envs)
        return np.stack([obs for obs, _ in results]), infos

    def step(self, actions):
        """One 0.1 s step of every sub-environment; returns (obs, rewards, terminated, truncated, infos)."""
        n = self.num_envs
        split = batching.split_actions(actions, n, self.envs[0].action_format)
        requests = [env._step_request(a) for env, a in zip(self.envs, split)]  # all checked before sending
        resetting = self._needs_reset.copy() if self.autoreset_mode == AutoresetMode.NEXT_STEP \
            else np.zeros(n, dtype=bool)

        def send(i):
            if resetting[i]:
                self.envs[i]._send_reset(None, self._options)
            else:
                self.envs[i]._send_request(requests[i])

        def receive(i):
            return self.envs[i]._receive_reset() if resetting[i] else self.envs[i]._receive_step()

        results, error = self._exchange(range(n), send, receive)
        obs = np.zeros((n, *self.single_observation_space.shape), dtype=self.single_observation_space.dtype)
        rewards = np.zeros(n, dtype=np.float64)
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        step_infos = [None] * n
        for i, result in enumerate(results):
            if result is None:
                continue  # an error: this sub-environment's episode is as it was
            if resetting[i]:  # NEXT_STEP: the reset step has reward 0 and neither flag
                obs[i], step_infos[i] = result
                self._needs_reset[i] = False
            else:
                obs[i], rewards[i], _, terminated[i], truncated[i], step_infos[i] = result
                self._needs_reset[i] = terminated[i] or truncated[i]
        infos = {}
        if self.autoreset_mode == AutoresetMode.SAME_STEP:
            reset_error = self._reset_ended_now(obs, step_infos, infos)
            error = error or reset_error
        if error is not None:
            raise error
        for i, info in enumerate(step_infos):
            batching.add_info(infos, info, i, n)
        return obs, rewards, terminated, truncated, infos

    def render(self):
        """Nothing is rendered (render_mode is None): returns None."""
        return None

    def close(self, **kwargs):
        """Closes every sub-environment's connection; safe to call more than once."""
        for env in getattr(self, "envs", []):
            env.close()
        self.closed = True

    def _reset_ended_now(self, obs, step_infos, infos):
        """SAME_STEP: resets the sub-environments that just ended, moving their final observation and info to
        infos["final_obs"] / infos["final_info"]; returns the first error (or None)."""
        ended = [i for i in range(self.num_envs) if self._needs_reset[i] and step_infos[i] is not None]
        if not ended:
            return None
        resets, error = self._exchange(ended, lambda i: self.envs[i]._send_reset(None, self._options),
                                       lambda i: self.envs[i]._receive_reset())
        final_obs = np.full(self.num_envs, None, dtype=object)
        final_info = {}
        for i, result in zip(ended, resets):
            if result is None:
                continue  # the reset failed: the sub-environment still needs one
            final_obs[i] = obs[i].copy()
            batching.add_info(final_info, step_infos[i], i, self.num_envs)
            obs[i], step_infos[i] = result
            self._needs_reset[i] = False
        infos["final_obs"] = final_obs
        infos["_final_obs"] = np.array([x is not None for x in final_obs])
        infos["final_info"] = final_info
        infos["_final_info"] = infos["_final_obs"].copy()
        return error

    def _exchange(self, indices, send, receive):
        """Sends one request per listed sub-environment, then reads the replies of those sent, so that every
        connection stays in step whatever fails. Returns (results in the order of indices, None where that
        sub-environment failed; the first failure as a BridgeError naming its sub-environment, or None)."""
        indices = list(indices)
        failed = {}
        for i in indices:
            try:
                send(i)
            except BridgeError as e:
                failed[i] = e
        results = []
        for i in indices:
            if i in failed:
                results.append(None)
                continue
            try:
                results.append(receive(i))
            except BridgeError as e:
                failed[i] = e
                results.append(None)
        first = min(failed) if failed else None
        return results, None if first is None else _sub_env_error(first, self.envs[first], failed[first])

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
