#!/usr/bin/env python3
"""Applies the learned-safety study's pilot rules (results/safety/README.md) to the pilots' training episodes.

    /usr/bin/python3 -m plots.safety_pilot_choice results/safety/pilots/runs

Step 1: d = half the mean episode cost of pilot_d_pasac's training episodes that end in (50,000, 100,000], pooled
over its seeds, to two significant digits (0.1 when that mean is below 0.2). Step 2: the fixed penalty with the
highest mean return over the same window among those whose mean cost there is at most d (else the cheapest).
Step 3: the PID gains and Lag's step size from that lambda*. Interrupted episodes are left out.
"""
import argparse
import csv
import math
import os
import re
import sys

WINDOW = (50000, 100000)  # env steps: episodes ending in (first, last] count
PILOT_SEEDS = (101, 102)  # the pilots' seeds
TRAVEL_STEPS = 20000      # gradient steps in which lambda must be able to travel from 0 to lambda*


def window_episodes(runs_dir, label):
    """(cost, return) of every uninterrupted training episode of label's pilot seeds ending inside WINDOW."""
    out = []
    for seed in PILOT_SEEDS:
        path = os.path.join(runs_dir, f"{label}_s{seed}", "train", "episodes.csv")
        if not os.path.exists(path):
            raise SystemExit(f"safety_pilot_choice: {path} is missing (has the pilot run?)")
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                if row["interrupted"] != "0":
                    continue
                if WINDOW[0] < int(row["global_step"]) <= WINDOW[1]:
                    out.append((float(row["cost"]), float(row["return"])))
    if not out:
        raise SystemExit(f"safety_pilot_choice: {label} has no episode ending in {WINDOW}")
    return out


def mean(xs):
    """Arithmetic mean of a non-empty list."""
    return sum(xs) / len(xs)


def two_significant(x):
    """x rounded to two significant digits."""
    if x == 0:
        return 0.0
    return round(x, 1 - int(math.floor(math.log10(abs(x)))))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs_dir", help="the pilots' run folders, e.g. results/safety/pilots/runs")
    args = parser.parse_args(argv)

    pasac = window_episodes(args.runs_dir, "pilot_d_pasac")
    pasac_cost = mean([c for c, _ in pasac])
    d = two_significant(pasac_cost / 2) if pasac_cost >= 0.2 else 0.1
    print(f"step 1: pilot_d_pasac  episodes {len(pasac)}  mean cost {pasac_cost:.3f}  ->  d = {d:g}")

    penalties = sorted({m.group(1) for name in os.listdir(args.runs_dir)
                        if (m := re.fullmatch(r"pilot_penalty_l([0-9.]+)_s\d+", name))}, key=float)
    rows = []
    for value in penalties:
        eps = window_episodes(args.runs_dir, f"pilot_penalty_l{value}")
        rows.append((float(value), mean([c for c, _ in eps]), mean([r for _, r in eps]), len(eps)))
        print(f"step 2: penalty lambda {float(value):<5g} episodes {rows[-1][3]}  mean cost {rows[-1][1]:.3f}  "
              f"mean return {rows[-1][2]:.2f}  {'within d' if rows[-1][1] <= d else 'above d'}")
    if not rows:
        raise SystemExit("safety_pilot_choice: no pilot_penalty_l<lambda>_s<seed> runs")
    within = [r for r in rows if r[1] <= d]
    chosen = max(within, key=lambda r: r[2]) if within else min(rows, key=lambda r: r[1])
    lam = chosen[0]
    print(f"step 2: lambda* = {lam:g} ({'highest return within d' if within else 'none within d: the cheapest'})")
    print(f"step 3: PID kp = lambda*/(2 d) = {lam / (2 * d):.6g}, ki = lambda*/({TRAVEL_STEPS} d) = "
          f"{lam / (TRAVEL_STEPS * d):.6g}, kd = 0; Lag lambda_lr = lambda*/{TRAVEL_STEPS} = {lam / TRAVEL_STEPS:.6g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
