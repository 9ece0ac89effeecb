#!/usr/bin/python3
"""A small Python client of traci_bridge (see PROTOCOL.md), shaped like a Gymnasium environment.

    from lc_bridge import BridgeEnv
    env = BridgeEnv("127.0.0.1", 9100)
    state, info = env.reset(seed=7, density_veh_per_km=15)
    state, reward, terminated, truncated, info = env.step(accel=1.0, lane_change=0)
    env.close()

`state` is the 10-value list in env.spec["state_names"] order; `info` is the whole reply (reward terms,
cost, TTCs, lane_change_allowed, ...). Errors raise BridgeError with the protocol's error code.
Run as a script it drives a few steps and prints a summary:
    /usr/bin/python3 lc_bridge.py --bridge 127.0.0.1:9100 --steps 100 --seed 0
Only the standard library is used.
"""
import argparse
import json
import math
import random
import socket
import struct
import sys

MAX_FRAME_BYTES = 1 << 20


class BridgeError(RuntimeError):
    """An error reply of the bridge (code as in PROTOCOL.md) or a lost connection (code 'connection')."""

    def __init__(self, code, message):
        super().__init__(f"{code}: {message}")
        self.code = code


class BridgeEnv:
    """One connection to a traci_bridge; hello is sent on construction."""

    def __init__(self, host="127.0.0.1", port=9100, client="python"):
        try:
            self._sock = socket.create_connection((host, port), timeout=120)
        except OSError as e:
            raise BridgeError("connection", f"cannot connect to the bridge at {host}:{port}: {e}") from e
        self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.spec = self._ask({"type": "hello", "protocol": 1, "client": client})["spec"]

    def reset(self, seed=0, **fields):
        """Starts an episode (fields: density_veh_per_km, density_per_lane, ego_driver, time_limit_s)."""
        reply = self._ask({"type": "reset", "seed": seed, **fields})
        return reply["state"], reply

    def step(self, accel, lane_change=0):
        """One 0.1 s step; returns (state, reward, terminated, truncated, info)."""
        reply = self._ask({"type": "step", "accel": accel, "lane_change": lane_change})
        return reply["state"], reply["reward"], reply["terminated"], reply["truncated"], reply

    def close(self):
        """Says goodbye and closes the socket."""
        if self._sock is None:
            return
        try:
            self._ask({"type": "close"})
        except BridgeError:
            pass
        self._sock.close()
        self._sock = None

    def _ask(self, request):
        payload = json.dumps(request).encode()  # NaN/inf are written as NaN/Infinity: the bridge rejects them
        try:
            self._sock.sendall(struct.pack(">I", len(payload)) + payload)
            (n,) = struct.unpack(">I", self._read(4))
            if n == 0 or n > MAX_FRAME_BYTES:
                raise BridgeError("bad_reply", f"reply frame length {n}")
            reply = json.loads(self._read(n))
        except OSError as e:
            raise BridgeError("connection", str(e)) from e
        if reply.get("status") != "ok":
            raise BridgeError(reply.get("code", "unknown"), reply.get("message", ""))
        return reply

    def _read(self, n):
        data = b""
        while len(data) < n:
            chunk = self._sock.recv(n - len(data))
            if not chunk:
                raise BridgeError("connection", "the bridge closed the connection")
            data += chunk
        return data


def main():
    p = argparse.ArgumentParser(description="drive a few steps on a traci_bridge and print a summary")
    p.add_argument("--bridge", default="127.0.0.1:9100", help="host:port")
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--density", type=float, default=15.0)
    a = p.parse_args()
    host, _, port = a.bridge.rpartition(":")
    env = BridgeEnv(host, int(port))
    rng = random.Random(a.seed)
    state, info = env.reset(seed=a.seed, density_veh_per_km=a.density)
    steps = episodes = 0
    total_reward = total_cost = 0.0
    while steps < a.steps:
        lane_change = 1 if info["lane_change_allowed"] and rng.random() < 0.2 else 0
        state, reward, terminated, truncated, info = env.step(rng.uniform(-2.0, 2.0), lane_change)
        steps += 1
        total_reward += reward
        total_cost += info["cost"]
        if terminated or truncated:
            episodes += 1
            state, info = env.reset(seed=a.seed + episodes, density_veh_per_km=a.density)
    try:
        env.step(math.nan)
        rejected = "no"
    except BridgeError as e:
        rejected = e.code
    env.close()
    print(f"lc_bridge: steps={steps} episodes_ended={episodes} return={total_reward:.3f} cost={total_cost:.0f} "
          f"state_dim={len(state)} nan_step={rejected}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
