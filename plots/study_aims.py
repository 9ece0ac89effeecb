"""The study's aims for one controller, checked on the collected tables of a sweep.

Reads SEEDS_DIR/eval.csv (one row per controller, seed and density, as `sweep.sh collect` writes it),
SEEDS_DIR/summary.csv (the means over seeds with their 95 % bootstrap intervals) and the paper's table
(sweep/paper_results.csv). At every density the controller's aims are:

  collisions  no collision in any seed's evaluation episodes
  speed       average speed (mean over seeds) at or above the paper's PASAC-PIDLag
  jerk        average jerk (mean over seeds) at or below the paper's PASAC-PIDLag
  reward      average reward (mean over seeds) above the --pasac controller's and above SUMO's driver's

Each row gives both values, the margin, whether the controller's 95 % interval lies wholly on the aim's side
(for the comparisons with another controller: whether the two intervals are apart) and PASS / FAIL by the means.

Usage:
  /usr/bin/python3 -m plots.study_aims results/seeds [--controller recommended] [--pasac pasac_recommended]
      [--driver sumo] [--paper paper_pasac_pidlag] [--out results/seeds/aims.md]
Prints the markdown (and writes it to --out); exits 0 whatever the verdict, 2 on bad input.
"""
import argparse
import os
import sys

from plots.table_io import TableError, collisions, density_key, emit, number, read_rows

HERE = os.path.dirname(os.path.abspath(__file__))
PAPER_RESULTS = os.path.join(os.path.dirname(HERE), "sweep", "paper_results.csv")  # the paper's table


def read_summary(path):
    """{(controller, density): {"seeds", "<metric>_mean", "_lo", "_hi", ...}} of summary.csv, as floats."""
    metrics = ("avg_reward", "avg_speed", "avg_jerk")
    needed = ["controller", "density", "seeds"] + [f"{m}_{p}" for m in metrics for p in ("mean", "lo", "hi")]
    cells = {}
    for line, row in read_rows(path, needed):
        values = {k: number(path, line, k, row[k]) for k in needed[2:]}
        cells[(row["controller"], density_key(row["density"], path, line))] = values
    return cells


def read_seed_collisions(path, controller):
    """{density: [(seed, collisions, episodes)]} of the controller's per-seed rows in eval.csv."""
    found = {}
    for line, row in read_rows(path, ["controller", "seed", "density", "episodes", "collision_rate"]):
        if row["controller"] != controller:
            continue
        found.setdefault(density_key(row["density"], path, line), []).append(
            (row["seed"],) + collisions(path, line, row))
    return found


def read_paper(path, controller):
    """{density: {"avg_speed", "avg_jerk"}} of the paper's row for the controller."""
    found = {}
    for line, row in read_rows(path, ["controller", "density", "avg_speed", "avg_jerk"]):
        if row["controller"] == controller:
            found[density_key(row["density"], path, line)] = {
                k: number(path, line, k, row[k]) for k in ("avg_speed", "avg_jerk")}
    if not found:
        raise TableError(f"{path}: no rows of {controller}")
    return found


def cell(summary, controller, density, path):
    """The summary cell of a controller at a density, or TableError naming what is missing."""
    if (controller, density) not in summary:
        known = sorted({c for c, _ in summary})
        raise TableError(f"{path}: no row of {controller} at {density} veh/km (controllers: {', '.join(known)})")
    return summary[(controller, density)]


def plural(n):
    """'1 seed', '3 seeds'."""
    return f"{n} seed" + "s" * (n != 1)


def interval_text(c, metric, digits):
    """'mean [lo, hi]', or the mean alone for one seed."""
    mean = f"{c[f'{metric}_mean']:.{digits}f}"
    if c["seeds"] <= 1:
        return mean
    return f"{mean} [{c[f'{metric}_lo']:.{digits}f}, {c[f'{metric}_hi']:.{digits}f}]"


def aims(seeds_dir, controller, pasac, driver, paper_controller, paper_path=PAPER_RESULTS):
    """(markdown text, number of aims that hold, number of aims) for the controller."""
    summary_path = os.path.join(seeds_dir, "summary.csv")
    eval_path = os.path.join(seeds_dir, "eval.csv")
    summary = read_summary(summary_path)
    seed_collisions = read_seed_collisions(eval_path, controller)
    paper = read_paper(paper_path, paper_controller)
    densities = sorted(paper, key=float)
    header = ["aim", "density (veh/km)", controller, "against", "margin", "95 % interval on the aim's side", ""]
    rows, held, total = [], 0, 0

    def add(aim, density, ours, theirs, margin, apart, ok):
        nonlocal held, total
        total += 1
        held += ok
        rows.append([aim, density, ours, theirs, margin, apart, "PASS" if ok else "FAIL"])

    for d in densities:
        ours = cell(summary, controller, d, summary_path)
        per_seed = seed_collisions.get(d, [])
        if not per_seed:
            raise TableError(f"{eval_path}: no rows of {controller} at {d} veh/km")
        hit = [f"seed {s}: {n}" for s, n, _ in per_seed if n > 0]
        add("no collision in any seed's episodes", d,
            f"{sum(n for _, n, _ in per_seed)} / {sum(e for _, _, e in per_seed)} episodes, {plural(len(per_seed))}",
            "0", "", "collided: " + (", ".join(hit) or "none"), not hit)
        for metric, word, sign, digits in (("avg_speed", "speed at or above the paper's", 1, 2),
                                           ("avg_jerk", "jerk at or below the paper's", -1, 3)):
            target = paper[d][metric]
            mean = ours[f"{metric}_mean"]
            edge = ours[f"{metric}_lo"] if sign > 0 else ours[f"{metric}_hi"]
            side = "yes" if sign * (edge - target) >= 0 else "no"
            add(word, d, interval_text(ours, metric, digits), f"{target:.{digits}f}",
                f"{sign * (mean - target):+.{digits}f}", side if ours["seeds"] > 1 else "one seed",
                sign * (mean - target) >= 0)
        for other in (pasac, driver):
            theirs = cell(summary, other, d, summary_path)
            mean, other_mean = ours["avg_reward_mean"], theirs["avg_reward_mean"]
            apart = "apart" if ours["avg_reward_lo"] > theirs["avg_reward_hi"] else "overlap"
            add(f"reward above {other}'s", d, interval_text(ours, "avg_reward", 4),
                interval_text(theirs, "avg_reward", 4), f"{mean - other_mean:+.4f}",
                apart if ours["seeds"] > 1 or theirs["seeds"] > 1 else "one seed each", mean > other_mean)
    seeds = {d: int(cell(summary, controller, d, summary_path)["seeds"]) for d in densities}
    lines = [f"# The aims of `{controller}`", "",
             f"Seeds: {', '.join(f'{plural(n)} at {d}' for d, n in seeds.items())} veh/km. Means over seeds, 95 % bootstrap "
             f"interval of the mean in brackets (none for one seed); the paper's values are `{paper_controller}`'s. "
             "A row passes by the means; the margin is positive on the aim's side; the interval column says "
             "whether the seeds' spread keeps the row there (for a reward: whether the two intervals are apart).", "",
             "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    lines += ["", f"{held} of {total} aims hold."]
    return "\n".join(lines) + "\n", held, total


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m plots.study_aims", description=__doc__.split("\n\n")[0])
    p.add_argument("seeds_dir", help="the collected tables' folder (eval.csv, summary.csv), e.g. results/seeds")
    p.add_argument("--controller", default="recommended", help="the controller whose aims are checked")
    p.add_argument("--pasac", default="pasac_recommended", help="the PASAC controller its reward must beat")
    p.add_argument("--driver", default="sumo", help="SUMO's driver's controller name")
    p.add_argument("--paper", default="paper_pasac_pidlag", help="the paper's row for speed and jerk")
    p.add_argument("--out", help="also write the markdown here")
    a = p.parse_args(argv)
    try:
        text, held, total = aims(a.seeds_dir, a.controller, a.pasac, a.driver, a.paper)
    except TableError as e:
        print(f"study_aims: error: {e}", file=sys.stderr)
        return 2
    emit(text, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
