"""LaneChangeEnv: the bridge's lane-change environment behind the Gymnasium Env API."""
import numpy as np

from . import env_spec, messages
from .protocol import BridgeConnection, BridgeError, parse_address
from .rendering import RENDER_MODES, check_render_mode

try:
    import gymnasium as _gym
except ImportError:  # gymnasium is optional
    _gym = None


class _PlainEnv:
    """What gymnasium.Env provides, for machines without gymnasium: np_random, close, unwrapped, with."""

    metadata = {"render_modes": list(RENDER_MODES)}  # no rendering: run SUMO as sumo-gui to watch
    render_mode = None  # always None
    spec = None  # gymnasium's EnvSpec slot (the bridge's spec is bridge_spec)
    _np_random = None  # the Generator episode seeds are drawn from

    @property
    def np_random(self):
        """The environment's Generator, seeded from OS entropy until reset(seed=...) seeds it."""
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random = value

    def reset(self, *, seed=None, options=None):
        """Seeds np_random when seed is given (as gymnasium.Env.reset does)."""
        if seed is not None:
            self._np_random = np.random.default_rng(seed)

    @property
    def unwrapped(self):
        """The environment itself (there are no wrappers)."""
        return self

    def close(self):
        """Nothing to release at this level."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


_Base = _gym.Env if _gym is not None else _PlainEnv  # gymnasium.Env when gymnasium is importable


class LaneChangeEnv(_Base):
    """One traci_bridge (one SUMO) as a Gymnasium environment.

    Arguments: bridge "host:port" or (host, port); default_options, the reset options used when reset()
    omits them; reward_collision=False leaves r_collision out of reward; timeout_s, the longest wait for
    the connection and each reply; client, the name sent in hello; action_format "dict" or "box" (below);
    render_mode, only None (rendering.py).

    obs: float32 array of the spec's 10 state values (state_names order, SI units).
    action: {"lane_change": 0 or 1, "accel": m/s^2 as a float or a shape-(1,) array}; with
    action_format="box" (for learners that need a Box, e.g. Stable-Baselines3's SAC/PPO) a float32 array
    [accel m/s^2, lane change score in [-1, 1]], a change asked when the score is > 0.
    reset(seed=s) sends seed s to the bridge (same seed and options, same episode); reset() draws the
    episode seed from np_random, so a sequence started by reset(seed=s) continues deterministically.

    Connection: the constructor connects and runs the hello handshake (the spaces come from its spec),
    unless another connection of this process to the same bridge is open: then the spaces come from that
    connection's spec and this environment connects at its first reset(). A bridge serves one client at a
    time, so that reset raises BridgeError "busy" while the other connection is still open. close()
    releases the connection; a closed environment stays closed.
    """

    metadata = {"render_modes": list(RENDER_MODES)}  # no rendering: run SUMO as sumo-gui to watch
    render_mode = None  # always None (see rendering.py)

    def __init__(self, bridge="127.0.0.1:9100", default_options=None, reward_collision=True, timeout_s=120.0,
                 client="lane_change_gym", action_format="dict", render_mode=None):
        self.render_mode = check_render_mode(render_mode)  # None: nothing is rendered (see rendering.py)
        host, port = parse_address(bridge)
        if action_format not in ("dict", "box"):
            raise ValueError(f"action_format must be 'dict' or 'box', got {action_format!r}")
        self.action_format = action_format  # "dict": Dict(lane_change, accel); "box": Box of 2 (see above)
        self.default_options = dict(default_options or {})  # reset options used when reset() omits them
        messages.reset_request(0, self.default_options)  # unknown names fail here, not at the first reset
        self.reward_collision = bool(reward_collision)  # False: reward leaves r_collision out (PASAC-PIDLag)
        self._host, self._port = host, port
        self._timeout_s = float(timeout_s)  # longest wait for the connection and for each reply, s
        self._client = client  # the name sent in hello
        self._connection = None  # this environment's BridgeConnection, once connected
        self._closed = False  # close() was called
        holder = BridgeConnection.open_to(self.bridge_address)
        if holder is None:
            self._connection = self._connect()
            spec = self._connection.spec
        else:  # the bridge is taken by this process: connect at the first reset
            spec = holder.spec
            env_spec.check_spec(spec)
        self.bridge_spec = spec  # the spec of the hello reply (dict; PROTOCOL.md)
        self.observation_space = env_spec.observation_space(spec)  # Box of the spec's state bounds
        self.action_space = (env_spec.action_space(spec) if action_format == "dict"
                             else env_spec.box_action_space(spec))  # see action_format
        self.episode_seed = None  # the seed sent with the last reset (int)

    @property
    def bridge_address(self):
        """Where the bridge listens, "host:port"."""
        return f"{self._host}:{self._port}"

    @property
    def connected(self):
        """True while this environment holds an open connection to its bridge."""
        return self._connection is not None and self._connection.connected

    def reset(self, *, seed=None, options=None):
        """Starts an episode (connecting first if the constructor did not); returns (obs, info). options:
        density_veh_per_km, density_per_lane, time_limit_s, ego_driver, ego_lane_change_mode, accel_lag_alpha,
        jerk_weight (merged over default_options)."""
        self._send_reset(seed, options)
        return self._receive_reset()

    def step(self, action):
        """One 0.1 s step; returns (obs, reward, terminated, truncated, info)."""
        self._send_step(action)
        obs, reward, _, terminated, truncated, info = self._receive_step()
        return obs, reward, terminated, truncated, info

    def render(self):
        """Nothing is rendered (render_mode is None): returns None."""
        return None

    def close(self):
        """Says close to the bridge and closes the connection; safe to call more than once."""
        if self._connection is not None:
            self._connection.close()
        self._closed = True
        super().close()

    def _connect(self, expected_spec=None):
        """A new connection whose spec is checked (and equal to expected_spec in the fields that matter)."""
        try:
            connection = BridgeConnection(self._host, self._port, timeout_s=self._timeout_s, client=self._client)
        except BridgeError as e:
            if e.code == "busy" and BridgeConnection.open_to(self.bridge_address) is not None:
                raise BridgeError("busy", f"{e.message} (another connection of this process to "
                                          f"{self.bridge_address} is open, e.g. another environment: a bridge "
                                          f"serves one client at a time, so close that one first or give each "
                                          f"environment its own bridge)") from e
            raise
        try:
            env_spec.check_spec(connection.spec)
            differing = [] if expected_spec is None else env_spec.differing_fields(expected_spec, connection.spec)
            if differing:
                raise BridgeError("bad_reply", f"the bridge at {self.bridge_address} now sends another spec "
                                               f"({', '.join(differing)} differ) than the one this environment's "
                                               f"spaces were built from; create a new environment")
        except BridgeError:
            connection.close()
            raise
        return connection

    def _require_connection(self, for_reset):
        """The open connection, connecting now for a reset if the constructor did not."""
        if self._closed:
            raise BridgeError("connection", f"the environment is closed (bridge {self.bridge_address})")
        if self._connection is None:
            if not for_reset:
                raise BridgeError("not_reset", "step before reset: this environment has not connected yet")
            self._connection = self._connect(self.bridge_spec)
        return self._connection

    def _send_reset(self, seed, options):
        merged = dict(self.default_options)
        merged.update(options or {})
        if seed is not None:
            seed = messages.check_seed(seed)
        request = messages.reset_request(0, merged)  # checks the options before np_random moves on
        connection = self._require_connection(for_reset=True)
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(2**63))
        request["seed"] = seed
        connection.send(request)
        self.episode_seed = seed

    def _receive_reset(self):
        obs, _, _, _, _, info = self._parse(self._connection.receive())
        info["episode_seed"] = self.episode_seed
        return obs, info

    def _step_request(self, action):
        if self.action_format == "box":
            action = messages.box_action(action)
        return messages.step_request(action)

    def _send_step(self, action):
        self._send_request(self._step_request(action))

    def _send_request(self, request):
        self._require_connection(for_reset=False).send(request)

    def _receive_step(self):
        return self._parse(self._connection.receive())

    def _receive_reply(self):
        return self._connection.receive()

    def _parse(self, reply):
        obs, reward, cost, terminated, truncated, info = messages.parse_step_reply(reply, self.bridge_spec)
        if not self.reward_collision:
            reward -= info.get("r_collision", 0.0)
        return obs, reward, cost, terminated, truncated, info
