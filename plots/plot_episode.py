#!/usr/bin/python3
"""Single-episode plots (the paper's figures 3, 5, 7): ego speed, acceleration and gap to the leader over
time, lane changes marked (dashed line) and a collision marked (red cross).

usage: /usr/bin/python3 -m plots.plot_episode --trace results/traces/pasac_pidlag_d15.csv
           [--episode N | --pick KIND] [--lane-change-window-s 5] --out results/episode_lane_change.png
The trace CSV has one row per step with columns episode, sim_time_s, v_ego, a_ego, d_F0,
lane_change_executed, collided (written by `agent eval` and by `rollout`).
--pick draws the first episode of a kind (exits 3 if there is none):
  lane_change                   one with an executed lane change (the paper's figure 3)
  collision                     one that ends in a collision
  collision_after_lane_change   a collision within --lane-change-window-s of an executed lane change (figure 5)
  collision_following           a collision with no lane change in that window: car following (figure 7)
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


PICKS = ("lane_change", "collision", "collision_after_lane_change", "collision_following")  # --pick kinds


def read_episodes(path):
    """The trace's rows (dicts of text) grouped by episode number, in file order within an episode."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    episodes = {}
    for r in rows:
        episodes.setdefault(int(r["episode"]), []).append(r)
    return episodes


def flag(row, key):
    """A 0/1 trace column as a bool."""
    return row[key].strip().lower() in ("1", "true")


def kind_of(steps, kind, window_s):
    """Whether an episode's steps are of a --pick kind (None: any episode)."""
    if kind is None:
        return True
    if kind == "lane_change":
        return any(flag(r, "lane_change_executed") for r in steps)
    crashes = [float(r["sim_time_s"]) for r in steps if flag(r, "collided")]
    if not crashes:
        return False
    if kind == "collision":
        return True
    t_crash = crashes[0]
    changed = any(flag(r, "lane_change_executed") and t_crash - window_s <= float(r["sim_time_s"]) <= t_crash
                  for r in steps)
    return changed if kind == "collision_after_lane_change" else not changed


def pick_episode(episodes, kind, window_s=5.0):
    """The lowest episode number of a kind (see PICKS), or None."""
    for ep, steps in sorted(episodes.items()):
        if kind_of(steps, kind, window_s):
            return ep
    return None


def draw(steps, title, out, source=None):
    """Speed, acceleration and leader gap of one episode's steps over time, into a PNG (source, if given, goes
    into the PNG's "Source" text: where the episode came from)."""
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
    fig.suptitle(title)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    fig.savefig(out, dpi=110, metadata={"Source": source} if source else None)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--trace", required=True, help="per-step trace CSV")
    p.add_argument("--episode", type=int, default=None, help="episode number to draw")
    p.add_argument("--pick", choices=PICKS, default=None, help="draw the first episode of this kind")
    p.add_argument("--lane-change-window-s", type=float, default=5.0,
                   help="a collision this soon after an executed lane change is one after a lane change, s")
    p.add_argument("--title", default="", help="figure title")
    p.add_argument("--out", required=True, help="PNG file to write")
    a = p.parse_args()
    if not a.lane_change_window_s >= 0:
        p.error(f"--lane-change-window-s must be >= 0, got {a.lane_change_window_s}")

    episodes = read_episodes(a.trace)
    if not episodes:
        raise SystemExit(f"{a.trace} has no rows")
    chosen = a.episode
    if chosen is None:
        chosen = pick_episode(episodes, a.pick, a.lane_change_window_s)
        if chosen is None:
            print(f"no episode with a {a.pick.replace('_', ' ')} in {a.trace}", file=sys.stderr)
            sys.exit(3)
    if chosen not in episodes:
        raise SystemExit(f"episode {chosen} not in {a.trace}")
    draw(episodes[chosen], a.title or f"{os.path.basename(a.trace)} episode {chosen} (dashed: lane change)", a.out)
    print(f"wrote {a.out} (episode {chosen})")


if __name__ == "__main__":
    main()
