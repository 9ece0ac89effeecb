#!/usr/bin/python3
"""The verdict of a one-seed pilot against a reference policy, by conditions fixed before the pilot trained.

Reads one folder that `launch_scripts/eval.sh` wrote with both policies (`--policy REF=... --policy PILOT=...`,
`--set eval.trace_episodes=N` with N the episodes per density, so that every episode is traced):

- eval.csv: avg_reward, collision_rate, avg_jerk, lane_changes per (controller, density);
- traces/<controller>_d<density>.csv: r_dis per step;
- for the `cuts` condition, probe_<controller>_d<density>.csv in the same folder, as `agent probe --all-episodes
  --policy ... --trace traces/<controller>_d<density>.csv --out ...` writes it: the steps where the longitudinal
  shield cut the actor's acceleration by more than 1 m/s^2 (accel_actor_mps2 - accel_sent_mps2 > 1).

Conditions (each named on the command line, all must hold for a pass):
  collisions   the pilot has no collision at any density
  r_dis        at --density (18), the pilot's mean r_dis per step is above the reference's
  cuts         at --density, the pilot has at most half the reference's steps with a cut above 1 m/s^2
  mean_reward  the mean over the densities of the pilot's average reward is at least the reference's
  jerk         the pilot's average jerk is at most the reference's + 0.02 m/s^3 at every density

Usage:
  /usr/bin/python3 plots/pilot_verdict.py EVAL_DIR --reference rec --pilot capcost1 \
      --conditions collisions,r_dis,cuts,mean_reward,jerk [--density 18] [--out verdict.md]
Prints a markdown table (one row per condition with both values and PASS / FAIL, then the lane changes per
density, reported without deciding) and the verdict line; exits 0 whatever the verdict, 2 on bad input.
"""
import argparse
import os
import sys

from table_io import TableError, number, read_rows

CONDITIONS = ("collisions", "r_dis", "cuts", "mean_reward", "jerk")
JERK_MARGIN_MPS3 = 0.02  # the pilot's jerk may exceed the reference's by this much
CUT_MPS2 = 1.0           # a "large" cut of the shield, m/s^2
EVAL_COLUMNS = ("density", "controller", "avg_reward", "collision_rate", "avg_jerk", "lane_changes")


def read_eval(path):
    """{(controller, density): {metric: value}} from eval.csv."""
    table = {}
    for line, row in read_rows(path, EVAL_COLUMNS):
        key = (row["controller"], row["density"])
        table[key] = {c: number(path, line, c, row[c]) for c in EVAL_COLUMNS[2:]}
    return table


def mean_column(path, column):
    """Mean of one column over every row of a trace; TableError if the trace has no rows."""
    values = [number(path, line, column, row[column]) for line, row in read_rows(path, (column,))]
    if not values:
        raise TableError(f"{path}: no rows")
    return sum(values) / len(values)


def large_cuts(path):
    """Steps of a probe table where the actor's acceleration minus the one sent exceeds CUT_MPS2."""
    count = 0
    for line, row in read_rows(path, ("accel_actor_mps2", "accel_sent_mps2")):
        cut = number(path, line, "accel_actor_mps2", row["accel_actor_mps2"]) - \
            number(path, line, "accel_sent_mps2", row["accel_sent_mps2"])
        count += cut > CUT_MPS2
    return count


def densities_of(table, controller):
    """The densities the table holds for a controller, in numeric order."""
    return sorted({d for c, d in table if c == controller}, key=float)


def judge(eval_dir, reference, pilot, conditions, density):
    """[(condition, reference value, pilot value, passed)] and the lane-change rows, from the folder's tables."""
    table = read_eval(os.path.join(eval_dir, "eval.csv"))
    densities = densities_of(table, reference)
    if not densities:
        raise TableError(f"{eval_dir}/eval.csv: no rows for the reference '{reference}'")
    if densities_of(table, pilot) != densities:
        raise TableError(f"{eval_dir}/eval.csv: the pilot '{pilot}' has densities {densities_of(table, pilot)}, "
                                f"the reference {densities}")
    at = str(density)
    if any(c in conditions for c in ("r_dis", "cuts")) and at not in densities:
        raise TableError(f"{eval_dir}/eval.csv: no density {at} (has {', '.join(densities)})")
    rows = []
    for condition in conditions:
        if condition == "collisions":
            ref = sum(table[(reference, d)]["collision_rate"] for d in densities)
            pil = sum(table[(pilot, d)]["collision_rate"] for d in densities)
            rows.append(("no collision at any density (sum of the collision rates)", ref, pil, pil == 0))
        elif condition == "r_dis":
            ref, pil = (mean_column(os.path.join(eval_dir, "traces", f"{c}_d{at}.csv"), "r_dis") for c in (reference, pilot))
            rows.append((f"r_dis per step at {at} veh/km above the reference's", ref, pil, pil > ref))
        elif condition == "cuts":
            ref, pil = (large_cuts(os.path.join(eval_dir, f"probe_{c}_d{at}.csv")) for c in (reference, pilot))
            rows.append((f"steps with a cut above {CUT_MPS2:g} m/s^2 at {at} veh/km at most half the reference's",
                         ref, pil, pil <= 0.5 * ref))
        elif condition == "mean_reward":
            ref = sum(table[(reference, d)]["avg_reward"] for d in densities) / len(densities)
            pil = sum(table[(pilot, d)]["avg_reward"] for d in densities) / len(densities)
            rows.append(("mean over the densities of the average reward at least the reference's", ref, pil, pil >= ref))
        elif condition == "jerk":
            for d in densities:
                ref, pil = table[(reference, d)]["avg_jerk"], table[(pilot, d)]["avg_jerk"]
                rows.append((f"jerk at {d} veh/km at most the reference's + {JERK_MARGIN_MPS3} m/s^3", ref, pil,
                             pil <= ref + JERK_MARGIN_MPS3 + 1e-12))
        else:
            raise TableError(f"unknown condition '{condition}' (expected {', '.join(CONDITIONS)})")
    lane_changes = [(d, table[(reference, d)]["lane_changes"], table[(pilot, d)]["lane_changes"]) for d in densities]
    return rows, lane_changes


def report(reference, pilot, rows, lane_changes):
    """The markdown table and the verdict line."""
    out = [f"| condition | {reference} | {pilot} | |", "|---|---|---|---|"]
    for name, ref, pil, passed in rows:
        out.append(f"| {name} | {ref:.6g} | {pil:.6g} | {'PASS' if passed else 'FAIL'} |")
    out.append("")
    out.append(f"| lane changes (reported, not a condition) | {reference} | {pilot} |")
    out.append("|---|---|---|")
    for d, ref, pil in lane_changes:
        out.append(f"| {d} veh/km | {ref:g} | {pil:g} |")
    failed = [name for name, _r, _p, passed in rows if not passed]
    out.append("")
    out.append(f"verdict: {pilot} {'PASSES' if not failed else 'FAILS'} "
               f"({len(rows) - len(failed)} of {len(rows)} conditions hold)")
    return "\n".join(out) + "\n"


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("eval_dir", help="a folder eval.sh wrote with both policies")
    parser.add_argument("--reference", required=True, help="the reference policy's label in that evaluation")
    parser.add_argument("--pilot", required=True, help="the pilot policy's label in that evaluation")
    parser.add_argument("--conditions", required=True, help=f"comma-separated, of {', '.join(CONDITIONS)}")
    parser.add_argument("--density", type=int, default=18, help="the density of the r_dis and cuts conditions")
    parser.add_argument("--out", help="also write the report there")
    args = parser.parse_args(argv)
    conditions = [c for c in args.conditions.split(",") if c]
    try:
        rows, lane_changes = judge(args.eval_dir, args.reference, args.pilot, conditions, args.density)
    except TableError as e:
        print(f"pilot_verdict: {e}", file=sys.stderr)
        return 2
    text = report(args.reference, args.pilot, rows, lane_changes)
    sys.stdout.write(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
