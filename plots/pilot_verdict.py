"""The verdict of a pilot against reference policies, by conditions fixed before the pilot trained.

Reads one folder that `launch_scripts/eval.sh` wrote with all the policies (`--policy REF=... --policy PILOT=...`,
`--set eval.trace_episodes=N` with N the episodes per density, so that every episode is traced). A pilot of
several seeds names its seeds' labels and their references' in the same order (`--reference r1,r2 --pilot p1,p2`):
pilot k is judged against reference k, and mean_reward compares the means over all of them.

- eval.csv: avg_reward, collision_rate, avg_speed, avg_jerk, lane_changes per (controller, density);
- traces/<controller>_d<density>.csv: r_dis per step;
- for the `cuts` condition, probe_<controller>_d<density>.csv in the same folder, as `agent probe --all-episodes
  --policy ... --trace traces/<controller>_d<density>.csv --out ...` writes it: the steps where the longitudinal
  shield cut the actor's acceleration by more than 1 m/s^2 (accel_actor_mps2 - accel_sent_mps2 > 1);
- for paper_jerk and paper_speed, the paper's PASAC-PIDLag rows (--paper, sweep/paper_results.csv).

Conditions (each named on the command line, all must hold for a pass):
  collisions   each pilot has no collision at any density
  r_dis        at --density (18), each pilot's mean r_dis per step is above its reference's
  cuts         at --density, each pilot has at most half its reference's steps with a cut above 1 m/s^2
  mean_reward  the mean over the densities (and pilots) of the average reward is at least the references'
  jerk         each pilot's average jerk is at most its reference's + 0.02 m/s^3 at every density
  paper_jerk   each pilot's average jerk is at most the paper's at every density
  paper_speed  each pilot's average speed is at least the paper's at every density

Usage:
  /usr/bin/python3 -m plots.pilot_verdict EVAL_DIR --reference rec --pilot capcost1 \
      --conditions collisions,r_dis,cuts,mean_reward,jerk [--density 18] [--paper CSV] [--out verdict.md]
Prints a markdown table (one row per condition with both values and PASS / FAIL, then the lane changes per
density, reported without deciding) and the verdict line; exits 0 whatever the verdict, 2 on bad input.
"""
import argparse
import os
import sys

from plots.table_io import TableError, number, read_rows

CONDITIONS = ("collisions", "r_dis", "cuts", "mean_reward", "jerk", "paper_jerk", "paper_speed")
JERK_MARGIN_MPS3 = 0.02  # the pilot's jerk may exceed the reference's by this much
CUT_MPS2 = 1.0           # a "large" cut of the shield, m/s^2
EVAL_COLUMNS = ("density", "controller", "avg_reward", "collision_rate", "avg_speed", "avg_jerk", "lane_changes")
PAPER_CONTROLLER = "paper_pasac_pidlag"  # the paper's rows the paper_* conditions compare with
PAPER_CSV = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "sweep", "paper_results.csv")


def read_eval(path, columns=EVAL_COLUMNS):
    """{(controller, density): {metric: value}} from eval.csv (or the paper's table: columns)."""
    table = {}
    for line, row in read_rows(path, columns):
        key = (row["controller"], format(number(path, line, "density", row["density"]), "g"))
        table[key] = {c: number(path, line, c, row[c]) for c in columns[2:]}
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


def judge(eval_dir, reference, pilot, conditions, density, paper_csv=PAPER_CSV):
    """[(condition, reference value, pilot value, passed)] and the lane-change rows, from the folder's tables.
    reference, pilot: a label, or lists of labels paired by position (a pilot of several seeds)."""
    refs = [reference] if isinstance(reference, str) else list(reference)
    pils = [pilot] if isinstance(pilot, str) else list(pilot)
    if len(refs) != len(pils) or not refs:
        raise TableError(f"{len(pils)} pilot(s) ({', '.join(pils)}) and {len(refs)} reference(s) "
                         f"({', '.join(refs)}): name one reference per pilot, in the same order")
    table = read_eval(os.path.join(eval_dir, "eval.csv"))
    densities = densities_of(table, refs[0])
    if not densities:
        raise TableError(f"{eval_dir}/eval.csv: no rows for the reference '{refs[0]}'")
    for name in refs + pils:
        if densities_of(table, name) != densities:
            role = "reference" if name in refs else "pilot"
            raise TableError(f"{eval_dir}/eval.csv: the {role} '{name}' has densities {densities_of(table, name)}, "
                             f"the reference {densities}")
    at = str(density)
    if any(c in conditions for c in ("r_dis", "cuts")) and at not in densities:
        raise TableError(f"{eval_dir}/eval.csv: no density {at} (has {', '.join(densities)})")
    paper = None
    if any(c in conditions for c in ("paper_jerk", "paper_speed")):
        paper = read_eval(paper_csv, ("controller", "density", "avg_speed", "avg_jerk"))
        missing = [d for d in densities if (PAPER_CONTROLLER, d) not in paper]
        if missing:
            raise TableError(f"{paper_csv}: no {PAPER_CONTROLLER} row at {', '.join(missing)} veh/km")
    many = len(pils) > 1
    pairs = list(zip(refs, pils))
    rows = []
    for condition in conditions:
        for ref_name, pil_name in (pairs if condition != "mean_reward" else [(None, None)]):
            who = f"{pil_name}: " if many and pil_name else ""
            if condition == "collisions":
                ref = sum(table[(ref_name, d)]["collision_rate"] for d in densities)
                pil = sum(table[(pil_name, d)]["collision_rate"] for d in densities)
                rows.append((f"{who}no collision at any density (sum of the collision rates)", ref, pil, pil == 0))
            elif condition == "r_dis":
                ref, pil = (mean_column(os.path.join(eval_dir, "traces", f"{c}_d{at}.csv"), "r_dis")
                            for c in (ref_name, pil_name))
                rows.append((f"{who}r_dis per step at {at} veh/km above the reference's", ref, pil, pil > ref))
            elif condition == "cuts":
                ref, pil = (large_cuts(os.path.join(eval_dir, f"probe_{c}_d{at}.csv")) for c in (ref_name, pil_name))
                rows.append((f"{who}steps with a cut above {CUT_MPS2:g} m/s^2 at {at} veh/km at most half the "
                             f"reference's", ref, pil, pil <= 0.5 * ref))
            elif condition == "mean_reward":
                ref = sum(table[(c, d)]["avg_reward"] for c in refs for d in densities) / (len(refs) * len(densities))
                pil = sum(table[(c, d)]["avg_reward"] for c in pils for d in densities) / (len(pils) * len(densities))
                over = "the densities and the seeds" if many else "the densities"
                rows.append((f"mean over {over} of the average reward at least the reference's", ref, pil, pil >= ref))
            elif condition == "jerk":
                for d in densities:
                    ref, pil = table[(ref_name, d)]["avg_jerk"], table[(pil_name, d)]["avg_jerk"]
                    rows.append((f"{who}jerk at {d} veh/km at most the reference's + {JERK_MARGIN_MPS3} m/s^3", ref, pil,
                                 pil <= ref + JERK_MARGIN_MPS3 + 1e-12))
            elif condition in ("paper_jerk", "paper_speed"):
                metric = "avg_jerk" if condition == "paper_jerk" else "avg_speed"
                for d in densities:
                    ref, pil = paper[(PAPER_CONTROLLER, d)][metric], table[(pil_name, d)][metric]
                    name, bound, ok = (("jerk", "at most", pil <= ref + 1e-12) if metric == "avg_jerk"
                                       else ("speed", "at least", pil >= ref - 1e-12))
                    rows.append((f"{who}{name} at {d} veh/km {bound} the paper's (reference column: the paper)",
                                 ref, pil, ok))
            else:
                raise TableError(f"unknown condition '{condition}' (expected {', '.join(CONDITIONS)})")
    if many:
        lane_changes = [(d, " / ".join(f"{table[(c, d)]['lane_changes']:g}" for c in refs),
                         " / ".join(f"{table[(c, d)]['lane_changes']:g}" for c in pils)) for d in densities]
    else:
        lane_changes = [(d, table[(refs[0], d)]["lane_changes"], table[(pils[0], d)]["lane_changes"])
                        for d in densities]
    return rows, lane_changes


def report(reference, pilot, rows, lane_changes):
    """The markdown table and the verdict line (reference, pilot: the labels as given, comma-separated)."""
    def text(x):
        return x if isinstance(x, str) else f"{x:g}"
    out = [f"| condition | {reference} | {pilot} | |", "|---|---|---|---|"]
    for name, ref, pil, passed in rows:
        out.append(f"| {name} | {ref:.6g} | {pil:.6g} | {'PASS' if passed else 'FAIL'} |")
    out.append("")
    out.append(f"| lane changes (reported, not a condition) | {reference} | {pilot} |")
    out.append("|---|---|---|")
    for d, ref, pil in lane_changes:
        out.append(f"| {d} veh/km | {text(ref)} | {text(pil)} |")
    failed = [name for name, _r, _p, passed in rows if not passed]
    out.append("")
    out.append(f"verdict: {pilot} {'PASSES' if not failed else 'FAILS'} "
               f"({len(rows) - len(failed)} of {len(rows)} conditions hold)")
    return "\n".join(out) + "\n"


def main(argv):
    parser = argparse.ArgumentParser(prog="python3 -m plots.pilot_verdict", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("eval_dir", help="a folder eval.sh wrote with both policies")
    parser.add_argument("--reference", required=True,
                        help="the reference policy's label in that evaluation (several: comma-separated, one per pilot)")
    parser.add_argument("--pilot", required=True, help="the pilot policy's label (several seeds: comma-separated)")
    parser.add_argument("--conditions", required=True, help=f"comma-separated, of {', '.join(CONDITIONS)}")
    parser.add_argument("--density", type=int, default=18, help="the density of the r_dis and cuts conditions")
    parser.add_argument("--paper", default=PAPER_CSV, help="the paper's table for paper_jerk and paper_speed")
    parser.add_argument("--out", help="also write the report there")
    args = parser.parse_args(argv)
    conditions = [c for c in args.conditions.split(",") if c]
    try:
        rows, lane_changes = judge(args.eval_dir, args.reference.split(","), args.pilot.split(","), conditions,
                                   args.density, args.paper)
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
