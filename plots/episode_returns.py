"""How a run's average reward is spread over its evaluation episodes: the typical episode and the tail.

An evaluation's avg reward is the sum of all its episodes' returns over all their steps, so a few episodes with
very low returns (the ego following too close for minutes: r_dis down to -23 per step) can decide it. This
prints, per run and density, from the run's eval/eval_episodes.csv (agent eval's per-episode table):
the avg reward (as eval.csv), the median episode return, the number of episodes with a return below
LOW_RETURN, the lowest three returns, and the avg reward with those three episodes left out.

usage: /usr/bin/python3 -m plots.episode_returns RUN_DIR [RUN_DIR ...]
  RUN_DIR: a folder with eval/eval_episodes.csv (a sweep's results/seeds/runs/<run_id>) or eval_episodes.csv
  (an `eval.sh --out` folder)
"""
import os
import statistics
import sys

from plots.table_io import TableError, number, read_rows

LOW_RETURN = -100.0  # an episode return below this counts as a bad episode
WORST_SHOWN = 3  # lowest returns listed and left out of the last column


def episodes_path(run_dir):
    """The run's eval_episodes.csv (under eval/ for a sweep run, at the top for an eval.sh folder)."""
    for candidate in (os.path.join(run_dir, "eval", "eval_episodes.csv"), os.path.join(run_dir, "eval_episodes.csv")):
        if os.path.exists(candidate):
            return candidate
    raise TableError(f"{run_dir}: no eval/eval_episodes.csv or eval_episodes.csv")


def read_episodes(path):
    """{(controller, density): [(return, steps), ...]} from an eval_episodes.csv."""
    groups = {}
    for line, row in read_rows(path, ("density", "controller", "steps", "return")):
        ret, steps = number(path, line, "return", row["return"]), number(path, line, "steps", row["steps"])
        if steps <= 0 or steps != int(steps):
            raise TableError(f"{path}:{line}: steps is {row['steps']!r}, not a positive whole number")
        groups.setdefault((row["controller"], row["density"]), []).append((ret, int(steps)))
    if not groups:
        raise TableError(f"{path}: no episodes")
    return groups


def tail_summary(episodes):
    """(avg reward, median return, bad episodes, lowest returns, avg reward without the lowest) of one group."""
    returns = [r for r, _ in episodes]
    ordered = sorted(episodes)
    rest = ordered[WORST_SHOWN:]
    rest_steps = sum(s for _, s in rest)
    without = sum(r for r, _ in rest) / rest_steps if rest_steps else float("nan")
    return (sum(returns) / sum(s for _, s in episodes), statistics.median(returns),
            sum(r < LOW_RETURN for r in returns), [r for r, _ in ordered[:WORST_SHOWN]], without)


def report(run_dirs):
    """The markdown table over the runs' groups."""
    lines = [f"| run | controller | density (veh/km) | episodes | avg reward | median episode return | "
             f"episodes below {LOW_RETURN:g} | lowest {WORST_SHOWN} returns | avg reward without them |",
             "|---|---|---|---|---|---|---|---|---|"]
    for run_dir in run_dirs:
        groups = read_episodes(episodes_path(run_dir))
        for (controller, density), episodes in sorted(groups.items(), key=lambda kv: (kv[0][0], float(kv[0][1]))):
            avg, median, bad, worst, without = tail_summary(episodes)
            lowest = ", ".join(f"{r:,.0f}" for r in worst)
            name = os.path.basename(os.path.normpath(run_dir))
            lines.append(f"| {name} | {controller} | {density} | {len(episodes)} | "
                         f"{avg:.4f} | {median:.1f} | {bad} | {lowest} | {without:.4f} |")
    return "\n".join(lines)


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    try:
        print(report(argv))
    except TableError as e:
        print(f"episode_returns: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
