#!/usr/bin/python3
"""Single-episode plots (the paper's figures 3, 5, 7): ego speed, acceleration and gap to the leader over
time, lane changes marked (dashed line) and a collision marked (red cross).

usage: /usr/bin/python3 plots/plot_episode.py --trace results/traces/pasac_pidlag_d15.csv
           [--episode N | --pick lane_change | --pick collision] --out results/episode_lane_change.png
The trace CSV has one row per step with columns episode, sim_time_s, v_ego, a_ego, d_F0,
lane_change_executed, collided (written by `agent eval` and by `rollout`).
With --pick, the first episode with a lane change (or a collision) is drawn; exits 3 if there is none.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--trace", required=True, help="per-step trace CSV")
    p.add_argument("--episode", type=int, default=None, help="episode number to draw")
    p.add_argument("--pick", choices=["lane_change", "collision"], default=None,
                   help="draw the first episode with a lane change / a collision")
    p.add_argument("--title", default="", help="figure title")
    p.add_argument("--out", required=True, help="PNG file to write")
    a = p.parse_args()

    with open(a.trace, newline="") as f:
        rows = list(csv.DictReader(f))
    episodes = {}
    for r in rows:
        episodes.setdefault(int(r["episode"]), []).append(r)
    if not episodes:
        raise SystemExit(f"{a.trace} has no rows")

    def flag(r, key):
        return r[key].strip().lower() in ("1", "true")

    chosen = a.episode
    if chosen is None:
        key = {"lane_change": "lane_change_executed", "collision": "collided", None: None}[a.pick]
        for ep, steps in sorted(episodes.items()):
            if key is None or any(flag(r, key) for r in steps):
                chosen = ep
                break
        if chosen is None:
            print(f"no episode with a {a.pick} in {a.trace}", file=sys.stderr)
            sys.exit(3)
    if chosen not in episodes:
        raise SystemExit(f"episode {chosen} not in {a.trace}")
    steps = episodes[chosen]
    t = [float(r["sim_time_s"]) for r in steps]
    series = [("v_ego", "ego speed (m/s)"), ("a_ego", "ego acceleration (m/s^2)"),
              ("d_F0", "gap to leader (m)")]
    fig, axes = plt.subplots(len(series), 1, figsize=(10, 8), sharex=True)
    for ax, (col, label) in zip(axes, series):
        ax.plot(t, [float(r[col]) for r in steps])
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        for r in steps:
            if flag(r, "lane_change_executed"):
                ax.axvline(float(r["sim_time_s"]), color="tab:orange", ls="--", lw=1)
            if flag(r, "collided"):
                ax.plot(float(r["sim_time_s"]), float(r[col]), "rx", ms=10)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(a.title or f"{os.path.basename(a.trace)} episode {chosen} (dashed: lane change)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out} (episode {chosen})")


if __name__ == "__main__":
    main()
