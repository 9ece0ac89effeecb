#!/usr/bin/python3
"""Drives the lane-change environment through lane_change_gym and prints each episode's return and cost.

    /usr/bin/python3 python/examples/drive.py --bridge 127.0.0.1:9100 --controller scripted --episodes 3
    /usr/bin/python3 python/examples/drive.py --bridge 127.0.0.1:9100 --controller cem --iterations 5

scripted: keeps about 15 m/s, follows at a 2 s headway, and changes lane on a decision step when the
          leader is slower and the other lane has room in front and behind.
cem:      the cross-entropy method over a linear policy (accel = w_a . x + b_a, change when w_l . x + b_l > 0,
          x the observation scaled by the spec's bounds), every candidate scored on the same episode seeds
          by return - cost_weight * cost; the final mean policy is then run for --episodes episodes.
A bridge must be running (launch_scripts/start_sumo.sh + launch_scripts/start_bridge.sh).
"""
import argparse
import sys

import numpy as np

try:
    from lane_change_gym import BridgeError, SafeLaneChangeEnv
except ImportError:
    sys.exit("drive.py: lane_change_gym is not importable: run with PYTHONPATH=python from the repository root, "
             "or install the package (pip install -e python)")


class Scripted:
    """A speed-keeping, gap-keeping controller that overtakes slower leaders."""

    def __init__(self, spec):
        self.i = {name: k for k, name in enumerate(spec["state_names"])}  # state index by name
        self.accel_low = spec["accel_low"]  # m/s^2
        self.accel_high = spec["accel_high"]  # m/s^2

    def __call__(self, obs, info):
        s = {name: float(obs[k]) for name, k in self.i.items()}
        v = s["v_ego"]
        accel = 0.6 * (15.0 - v)
        desired_gap_m = 5.0 + 2.0 * v
        if s["d_F0"] < desired_gap_m:
            accel = min(accel, 0.5 * (s["v_F0"] - v) - 0.3 * (desired_gap_m - s["d_F0"]))
        change = (info["lane_change_allowed"] and s["v_F0"] < v - 0.5 and s["d_F0"] < 60.0
                  and s["d_F1"] > s["d_F0"] + 15.0 and s["d_R1"] > 20.0 and s["v_R1"] < v + 3.0)
        return {"lane_change": int(change), "accel": float(np.clip(accel, self.accel_low, self.accel_high))}


class Linear:
    """accel = w_a . x + b_a (clipped), lane change when w_l . x + b_l > 0; x scaled to about [0, 1]."""

    def __init__(self, spec, theta):
        self.low = np.asarray(spec["state_low"], dtype=np.float64)  # scaling offsets (spec units)
        self.span = np.asarray(spec["state_high"], dtype=np.float64) - self.low  # scaling ranges (spec units)
        self.accel_low = spec["accel_low"]  # m/s^2
        self.accel_high = spec["accel_high"]  # m/s^2
        n = len(self.low)
        self.w_accel, self.b_accel = theta[:n], theta[n]  # accel weights (m/s^2 per scaled unit), bias (m/s^2)
        self.w_change, self.b_change = theta[n + 1:2 * n + 1], theta[2 * n + 1]  # change score weights, bias

    @staticmethod
    def size(spec):
        """Number of parameters for the spec's state size."""
        return 2 * (len(spec["state_names"]) + 1)

    def __call__(self, obs, info):
        x = (np.asarray(obs, dtype=np.float64) - self.low) / self.span
        accel = float(np.clip(self.w_accel @ x + self.b_accel, self.accel_low, self.accel_high))
        change = info["lane_change_allowed"] and self.w_change @ x + self.b_change > 0
        return {"lane_change": int(change), "accel": accel}


def run_episode(env, policy, seed, options):
    """One episode; returns (return, cost, steps, collided)."""
    obs, info = env.reset(seed=seed, options=options)
    total_reward = total_cost = 0.0
    steps = 0
    while True:
        obs, reward, cost, terminated, truncated, info = env.step(policy(obs, info))
        total_reward += reward
        total_cost += cost
        steps += 1
        if terminated or truncated:
            return total_reward, total_cost, steps, bool(info["collided"])


def report(env, label, policy, args):
    """Runs --episodes episodes with policy and prints one line each."""
    for k in range(args.episodes):
        seed = args.seed + k
        ret, cost, steps, collided = run_episode(env, policy, seed, options(args))
        print(f"episode {k}: controller={label} seed={seed} return={ret:.3f} cost={cost:.0f} steps={steps} "
              f"collided={int(collided)}", flush=True)


def cem(env, args):
    """Cross-entropy search over Linear's parameters; returns the final mean parameters."""
    rng = np.random.default_rng(args.seed)
    n = Linear.size(env.bridge_spec)
    names = env.bridge_spec["state_names"]
    mean = np.zeros(n)  # start near a speed-and-gap keeper that never changes lane:
    mean[names.index("v_ego")] = -10.0  # slower than about 15 m/s: accelerate
    mean[names.index("d_F0")] = 5.0  # close to the leader: brake
    mean[len(names)] = 4.0
    mean[-1] = -1.0
    std = np.ones(n)
    train_seeds = [args.seed + 1000 + k for k in range(args.train_episodes)]
    n_elite = max(1, args.population // 4)
    for it in range(args.iterations):
        candidates = mean + std * rng.standard_normal((args.population, n))
        scores = []
        for theta in candidates:
            policy = Linear(env.bridge_spec, theta)
            score = 0.0
            for seed in train_seeds:
                ret, cost, _, _ = run_episode(env, policy, seed, options(args))
                score += ret - args.cost_weight * cost
            scores.append(score / len(train_seeds))
        scores = np.asarray(scores)
        elite = candidates[np.argsort(scores)[-n_elite:]]
        mean, std = elite.mean(axis=0), elite.std(axis=0) + 0.05
        print(f"cem iteration {it}: mean_score={scores.mean():.3f} best_score={scores.max():.3f}", flush=True)
    return mean


def options(args):
    """The reset options from the command line."""
    return {"density_veh_per_km": args.density, "time_limit_s": args.time_limit_s}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--bridge", default="127.0.0.1:9100", help="the traci_bridge address, host:port")
    p.add_argument("--controller", choices=["scripted", "cem", "both"], default="scripted")
    p.add_argument("--episodes", type=int, default=3, help="episodes to report per controller")
    p.add_argument("--seed", type=int, default=0, help="first episode seed (and the CEM's generator seed)")
    p.add_argument("--density", type=float, default=15.0, help="traffic density, veh/km per lane")
    p.add_argument("--time-limit-s", type=float, default=60.0, help="episode time limit, s")
    p.add_argument("--iterations", type=int, default=5, help="CEM iterations")
    p.add_argument("--population", type=int, default=8, help="CEM candidates per iteration")
    p.add_argument("--train-episodes", type=int, default=1, help="episodes per CEM candidate")
    p.add_argument("--cost-weight", type=float, default=1.0, help="CEM score = return - weight * cost")
    args = p.parse_args()
    for name in ("episodes", "iterations", "population", "train_episodes"):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    try:
        with SafeLaneChangeEnv(args.bridge) as env:
            if args.controller in ("scripted", "both"):
                report(env, "scripted", Scripted(env.bridge_spec), args)
            if args.controller in ("cem", "both"):
                report(env, "cem", Linear(env.bridge_spec, cem(env, args)), args)
    except BridgeError as e:
        print(f"drive.py: bridge error ({e.code}): {e.message}", file=sys.stderr)
        return 1
    except ValueError as e:
        print(f"drive.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
