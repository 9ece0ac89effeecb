"""The safety study's statistics and its pre-registered aims, from its collected tables, as one markdown report.

Reads STUDY_DIR/eval.csv (or STUDY_DIR/collected/eval.csv: one row per controller, seed and density, as
`launch_scripts/sweep.sh collect` writes it) and, for aim A2's lambda, lagrangian.csv beside it. Writes:

- the aims A1-A4 (plots/safety_aims.py): each in words, the numbers it used, and held / did not hold / not yet
  measurable;
- for every metric x density, per method: the IQM over seeds with a 95 % stratified-bootstrap interval
  (plots/seed_stats.py: seeds resampled with replacement within each method);
- for each pair (--pairs, by default pasac_pidlag against pasac_lag, pasac_penalty and pasac, and recommended
  against recommended_shield_off): at every metric x density, the mean paired difference over the seeds both
  have and the exact two-sided sign-flip p-value; which seeds have no pair; then the number of comparisons
  and Holm's verdicts at family-wise --alpha.

Usage:
  /usr/bin/python3 -m plots.safety_stats results/safety [--out FILE] [--min-seeds 5] [--pairs a:b,c:d]
      [--metrics avg_reward,collision_rate] [--alpha 0.05] [--paper sweep/paper_results.csv]
Prints the report and writes it to --out (default: safety_stats.md beside eval.csv); exits 0 whatever the
verdicts, 2 on bad input.
"""
import argparse
import os
import sys

from plots import safety_aims, seed_stats
from plots.study_tables import Study, tables_dir
from plots.table_io import TableError, density_key, emit, number, read_rows

HERE = os.path.dirname(os.path.abspath(__file__))
PAPER_RESULTS = os.path.join(os.path.dirname(HERE), "sweep", "paper_results.csv")  # the paper's table
PAPER_CONTROLLER = "paper_pasac_pidlag"
PAIRS = (("pasac_pidlag", "pasac_lag"), ("pasac_pidlag", "pasac_penalty"), ("pasac_pidlag", "pasac"),
         ("recommended", "recommended_shield_off"))  # (A, B): differences A - B
ORDER = safety_aims.LEARNED + ("recommended", "recommended_shield_off")  # methods listed first, in this order
DIGITS = {"avg_reward": 4, "avg_accel": 3, "avg_speed": 2, "avg_jerk": 3, "lane_changes": 1, "avg_cost": 2,
          "avg_constraint_cost": 3, "shield_cut_mean_mps2": 3}  # decimals of a metric (rates: in %)
PERCENT = ("collision_rate", "shield_capped_frac")


def value_text(metric, value):
    """A metric's value as the report shows it."""
    if metric in PERCENT:
        return f"{100.0 * value:.2f}%"
    return f"{value:.{DIGITS.get(metric, 3)}f}"


def read_paper(path, controller=PAPER_CONTROLLER):
    """{density: {"avg_speed", "avg_jerk"}} of the paper's row for the controller."""
    found = {}
    for line, row in read_rows(path, ["controller", "density", "avg_speed", "avg_jerk"]):
        if row["controller"] == controller:
            found[density_key(row["density"], path, line)] = {k: number(path, line, k, row[k])
                                                              for k in ("avg_speed", "avg_jerk")}
    if not found:
        raise TableError(f"{path}: no rows of {controller}")
    return found


def methods_of(study):
    """The controllers with seeds: ORDER's first, then the others alphabetically."""
    names = set(study.seeds)
    return [m for m in ORDER if m in names] + sorted(names - set(ORDER))


def iqm_cell(study, method, density, metric):
    """'IQM [lo, hi] (n)' of a method's seeds that measured the metric; '-' for none."""
    values = [v for v in study.seed_values(method, density, metric).values() if v is not None]
    if not values:
        return "-"
    centre = seed_stats.iqm(values)
    if len(values) == 1:
        return f"{value_text(metric, centre)} (1)"
    lo, hi = seed_stats.stratified_bootstrap([values])
    return f"{value_text(metric, centre)} [{value_text(metric, lo)}, {value_text(metric, hi)}] ({len(values)})"


def pairing_notes(study, pairs):
    """Lines on the seeds each pair lacks: a method with no rows, seeds of one without the other."""
    notes = []
    for a, b in pairs:
        sa, sb = study.seed_list(a), study.seed_list(b)
        missing = [m for m, s in ((a, sa), (b, sb)) if not s]
        if missing:
            notes.append(f"{a} vs {b}: not tested: {' and '.join(missing)} {'has' if len(missing) == 1 else 'have'} "
                         "no rows")
            continue
        common = sorted(set(sa) & set(sb))
        text = f"{a} vs {b}: paired on seeds {', '.join(map(str, common)) or 'none'}"
        for m, other, s in ((a, b, sa), (b, a, sb)):
            alone = sorted(set(s) - set(common))
            if alone:
                text += f"; seed{'s' * (len(alone) > 1)} {', '.join(map(str, alone))} of {m} without {other}: missing"
        notes.append(text)
    return notes


def comparisons(study, pairs, metrics, densities):
    """[dict(pair, metric, density, n, seeds, diff, p, unpaired)] for every pair x metric x density whose methods
    both have rows; n = 0 (no test) where no seed has the metric under both."""
    found = []
    for a, b in pairs:
        if not study.seed_list(a) or not study.seed_list(b):
            continue
        for metric in metrics:
            for d in densities:
                va, vb = study.seed_values(a, d, metric), study.seed_values(b, d, metric)
                seeds = sorted(s for s in set(va) & set(vb) if va[s] is not None and vb[s] is not None)
                unpaired = sorted(s for s in set(va) ^ set(vb)) + sorted(
                    s for s in set(va) & set(vb) if s not in seeds)
                diffs = [va[s] - vb[s] for s in seeds]
                found.append({"pair": (a, b), "metric": metric, "density": d, "n": len(seeds), "seeds": seeds,
                              "diff": sum(diffs) / len(diffs) if diffs else None,
                              "p": seed_stats.sign_flip_p(diffs) if diffs else None, "unpaired": unpaired})
    return found


def aims_section(study, paper, min_seeds):
    """The aims' lines."""
    results = [safety_aims.a1(study, min_seeds=min_seeds), safety_aims.a2(study, min_seeds=min_seeds),
               safety_aims.a3(study, min_seeds=min_seeds), safety_aims.a4(study, paper, min_seeds=min_seeds)]
    lines = ["## Aims (pre-registered)", "",
             f"A method counts as measured with the same seeds at every density, at least {min_seeds} of them.", ""]
    for aim in results:
        lines += [f"**{aim.name}.** {aim.statement}", ""] + [f"- {n}" for n in aim.numbers] + [""]
        if aim.note:
            lines += [f"{aim.note}.", ""]
        lines += [f"{aim.name}: **{aim.verdict}**", ""]
    return lines, results


def report(study, paper, pairs=PAIRS, metrics=None, min_seeds=5, alpha=0.05):
    """(markdown text, the aims' results) of the study."""
    metrics = metrics or study.metrics()
    unknown = [m for m in metrics if m not in study.metrics()]
    if unknown:
        raise TableError(f"{study.eval_path}: no column(s) {', '.join(unknown)} "
                         f"(metrics: {', '.join(study.metrics())})")
    densities = study.densities()
    methods = methods_of(study)
    lines = ["# Safety study: statistics and aims", "",
             f"From `{study.eval_path}`" + (", `lagrangian.csv`" if study.lambdas is not None else "") + ". Seeds: "
             + "; ".join(f"{m} {', '.join(map(str, study.seed_list(m)))}" for m in methods) + ".", "",
             f"IQM: the mean of the middle half of the seeds (floor(n/4) cut at each end; the mean below 4 seeds). "
             f"Interval: 95 % percentile interval of a stratified bootstrap, the seeds resampled with replacement "
             f"within each method, {seed_stats.BOOTSTRAP_RESAMPLES:,} resamples, NumPy default_rng seeded with "
             f"[{seed_stats.BOOTSTRAP_SEED}, n seeds]; (n): the seeds measured. Tests: exact two-sided paired "
             f"sign-flip permutation test of the per-seed differences A - B (all 2^n sign assignments for n <= "
             f"{seed_stats.EXACT_MAX_PAIRS} pairs, else {seed_stats.MONTE_CARLO_FLIPS:,} random ones), Holm's "
             f"step-down over all the comparisons below at family-wise alpha = {alpha:g}.", ""]
    aim_lines, aims = aims_section(study, paper, min_seeds)
    lines += aim_lines
    lines += ["## IQM over seeds [95 % stratified-bootstrap interval] (seeds)", ""]
    header = ["method"] + [f"{d} veh/km" for d in densities]
    for metric in metrics:
        lines += [f"### {metric}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        for m in methods:
            lines.append("| " + " | ".join([m] + [iqm_cell(study, m, d, metric) for d in densities]) + " |")
        lines.append("")
    tests = comparisons(study, pairs, metrics, densities)
    tested = [t for t in tests if t["p"] is not None]
    verdicts = seed_stats.holm([t["p"] for t in tested], alpha)
    for t, v in zip(tested, verdicts):
        t["holm"] = v
    lines += ["## Paired comparisons (by seed)", ""] + [f"- {n}" for n in pairing_notes(study, pairs)] + [""]
    ns = sorted({t["n"] for t in tested})
    if ns:
        lines += ["Smallest attainable p with " + ", ".join(f"{n} pair{'s' * (n != 1)}: {seed_stats.smallest_p(n):.4g}"
                                                       for n in ns)
                  + f"; Holm's first threshold: alpha / m = {alpha / len(tested):.4g}.", ""]
    lines += ["| pair (A vs B) | metric | density (veh/km) | paired seeds | mean A - B | p | Holm |",
              "|---|---|---|---|---|---|---|"]
    for t in tests:
        a, b = t["pair"]
        if t["p"] is None:
            cells = [f"{a} vs {b}", t["metric"], t["density"], "0", "-", "-", "not tested"]
        else:
            diff = t["diff"]
            diff_text = (f"{100 * diff:+.2f} pp" if t["metric"] in PERCENT
                         else f"{diff:+.{DIGITS.get(t['metric'], 3)}f}")
            cells = [f"{a} vs {b}", t["metric"], t["density"], str(t["n"]), diff_text, f"{t['p']:.4g}",
                     "differ" if t["holm"] else "no evidence"]
        lines.append("| " + " | ".join(cells) + " |")
    rejected = [t for t in tested if t["holm"]]
    untested = len(tests) - len(tested)
    lines += ["", f"{len(tested)} comparisons" + (f" ({untested} more without a paired seed, not tested)" if untested
                                                  else "")
              + f"; Holm at family-wise alpha = {alpha:g}: "
              + (f"{len(rejected)} differ: " + "; ".join(f"{t['pair'][0]} vs {t['pair'][1]}, {t['metric']} at "
                                                       f"{t['density']} veh/km" for t in rejected)
                 if rejected else "none differs") + ".", ""]
    return "\n".join(lines), aims


def parse_pairs(text):
    """'a:b,c:d' -> ((a, b), (c, d))."""
    pairs = []
    for item in text.split(","):
        a, colon, b = item.partition(":")
        if not colon or not a or not b:
            raise ValueError(f"--pairs: {item!r} is not A:B")
        pairs.append((a, b))
    return tuple(pairs)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m plots.safety_stats", description=__doc__.split("\n\n")[0])
    p.add_argument("study_dir", help="the study's folder: eval.csv (and lagrangian.csv) here or in collected/")
    p.add_argument("--out", help="write the report here (default: safety_stats.md beside eval.csv)")
    p.add_argument("--min-seeds", type=int, default=5, help="seeds a method needs at every density for the aims (5)")
    p.add_argument("--pairs", help="comparisons A:B, comma-separated (default: " +
                                   ",".join(f"{a}:{b}" for a, b in PAIRS) + ")")
    p.add_argument("--metrics", help="comma-separated metrics (default: every metric eval.csv has)")
    p.add_argument("--alpha", type=float, default=0.05, help="family-wise level of Holm's correction (0.05)")
    p.add_argument("--paper", default=PAPER_RESULTS, help="the paper's table (A4: its PASAC-PIDLag rows)")
    a = p.parse_args(argv)
    try:
        pairs = parse_pairs(a.pairs) if a.pairs else PAIRS
        folder = tables_dir(a.study_dir)
        text, _ = report(Study(folder), read_paper(a.paper), pairs,
                         [m for m in a.metrics.split(",") if m] if a.metrics else None, a.min_seeds, a.alpha)
    except (TableError, ValueError) as e:
        print(f"safety_stats: error: {e}", file=sys.stderr)
        return 2
    emit(text, a.out or os.path.join(folder, "safety_stats.md"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
