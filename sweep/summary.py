"""collect's summary: per (controller, density) the seeds' means with bootstrap intervals and the totals
(summary.csv), and the same as Markdown beside the paper's table (summary.md). Standard library only.
"""
import csv
import math
import os

from sweep.bootstrap import BOOTSTRAP_RESAMPLES, bootstrap_intervals, mean_of
from sweep.runs import (METRICS, OPTIONAL_COLUMNS, SAFETY_MEANS, SAFETY_TOTALS, density_text, optional_number,
                        parse_number, present_columns)

SAFETY_TITLES = {"avg_cost": "avg cost (TTC steps)", "avg_constraint_cost": "avg constraint cost",
                 "cost_limit": "cost limit d", "shield_capped_frac": "shield capped (% of steps)",
                 "shield_cut_mean_mps2": "shield cut (m/s^2)", "lane_changes_refused": "lane changes refused",
                 "lane_changes_masked": "lane changes masked"}  # summary.md headers
METRIC_TITLES = {"avg_reward": "avg reward", "collision_rate": "collision rate",
                 "avg_accel": "avg accel (m/s^2)", "avg_speed": "avg speed (m/s)",
                 "avg_jerk": "avg jerk (m/s^3)", "lane_changes": "lane changes"}  # summary.md headers
HERE = os.path.dirname(os.path.abspath(__file__))  # sweep/
PAPER_RESULTS = os.path.join(HERE, "paper_results.csv")  # the paper's table (controller paper_*)


def summarise(rows):
    """Per (controller, density) summary dicts, sorted by density then controller."""
    cells = {}
    for r in rows:
        cells.setdefault((r["controller"], r["density"]), []).append(r)
    optional = present_columns(rows)
    summary = []
    for (controller, density), group in cells.items():
        columns = [[float(r[m]) for r in group] for m in METRICS]
        intervals = bootstrap_intervals(columns)
        s = {"controller": controller, "density": density, "seeds": len(group),
             "seedless": all(r["seed"] in ("", None) for r in group),  # SUMO's driver: one run, no seed
             "episodes_total": sum(int(r["episodes"]) for r in group),
             "collisions_total": sum(round(float(r["collision_rate"]) * int(r["episodes"])) for r in group)}
        for metric, column, (lo, hi) in zip(METRICS, columns, intervals):
            s[f"{metric}_mean"], s[f"{metric}_lo"], s[f"{metric}_hi"] = mean_of(column), lo, hi
        s.update(summarise_safety(group, optional))
        summary.append(s)
    summary.sort(key=lambda s: (float(s["density"]), s["controller"]))
    return summary


def summarise_safety(group, optional):
    """The safety columns of one (controller, density) cell: "" where a seed lacks the value (nan, or an
    older evaluation), else the mean and bootstrap interval (SAFETY_MEANS), the seeds' common cost_limit
    ("" when they differ), the total over seeds (SAFETY_TOTALS)."""
    values = {c: [optional_number(r.get(c, ""), "eval.csv", 0, c) for r in group] for c in optional}
    complete = {c: v for c, v in values.items() if all(x is not None for x in v)}
    out = {}
    means = [c for c in SAFETY_MEANS if c in optional]
    for c in means:
        out[f"{c}_mean"] = out[f"{c}_lo"] = out[f"{c}_hi"] = ""
    measured = [c for c in means if c in complete]
    if measured:
        for c, (lo, hi) in zip(measured, bootstrap_intervals([complete[c] for c in measured])):
            out[f"{c}_mean"], out[f"{c}_lo"], out[f"{c}_hi"] = mean_of(complete[c]), lo, hi
    if "cost_limit" in optional:
        limits = set(complete.get("cost_limit", []))
        out["cost_limit"] = limits.pop() if len(limits) == 1 else ""
    for c in (c for c in SAFETY_TOTALS if c in optional):
        total = math.fsum(complete[c]) if c in complete else ""
        out[f"{c}_total"] = int(total) if total != "" and total == int(total) else total
    return out


def summary_columns(optional=()):
    """Header of summary.csv; optional: the OPTIONAL_COLUMNS present in the per-seed rows."""
    columns = ["controller", "density", "seeds", "episodes_total", "collisions_total"]
    for metric in METRICS:
        columns += [f"{metric}_mean", f"{metric}_lo", f"{metric}_hi"]
    for c in OPTIONAL_COLUMNS:
        if c not in optional:
            continue
        if c in SAFETY_MEANS:
            columns += [f"{c}_mean", f"{c}_lo", f"{c}_hi"]
        else:
            columns.append(c if c == "cost_limit" else f"{c}_total")
    return columns


def number_text(value):
    """A value as text for summary.csv (floats exactly, as Python's shortest round-trip form)."""
    return value if isinstance(value, (int, str)) else repr(value)


def read_paper_results(path=PAPER_RESULTS):
    """The paper's table rows: dicts with controller, density, the metrics (floats) and note."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for line, r in enumerate(rows, start=2):
        r["density"] = density_text(parse_number(r["density"], path, line, "density"))
        for metric in METRICS:
            r[metric] = parse_number(r[metric], path, line, metric)
    return rows


def metric_text(metric, value):
    """A metric value as summary.md shows it (collision rate in %)."""
    if metric == "collision_rate":
        return f"{100.0 * value:.2f}%"
    digits = {"avg_reward": 4, "avg_accel": 3, "avg_speed": 2, "avg_jerk": 3, "lane_changes": 1}[metric]
    return f"{value:.{digits}f}"


def safety_text(column, value):
    """A safety cell as summary.md shows it ("-" where not measured; the capped fraction in %)."""
    if value == "":
        return "-"
    if column == "shield_capped_frac":
        return f"{100.0 * value:.2f}%"
    if column in SAFETY_TOTALS:
        return f"{value:g}"
    return f"{value:.3f}" if column == "shield_cut_mean_mps2" else f"{value:.2f}"


def safety_table(cells, optional):
    """The lines of summary.md's safety table of one density (cells: its summary rows), [] when no cell
    has a safety value."""
    columns = [c for c in OPTIONAL_COLUMNS if c in optional]
    keys = {c: (f"{c}_mean" if c in SAFETY_MEANS else c if c == "cost_limit" else f"{c}_total") for c in columns}
    if not any(s.get(keys[c], "") != "" for s in cells for c in columns):
        return []
    header = ["controller", "seeds"] + [SAFETY_TITLES[c] for c in columns]
    lines = ["Safety columns (means over seeds [95 % bootstrap interval], as above; cost limit: the seeds' d, "
             "'-' where they differ; refused and masked lane changes: totals over seeds; '-': not measured "
             "on every seed):", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for s in cells:
        row = [s["controller"], "none (one run)" if s["seedless"] else str(s["seeds"])]
        for c in columns:
            if c in SAFETY_MEANS and s[f"{c}_mean"] != "" and s["seeds"] > 1:
                mean, lo, hi = (safety_text(c, s[f"{c}_{p}"]) for p in ("mean", "lo", "hi"))
                row.append(f"{mean} [{lo}, {hi}]")
            else:
                row.append(safety_text(c, s[keys[c]]))
        lines.append("| " + " | ".join(row) + " |")
    return lines + [""]


def markdown(summary, paper_rows, skipped, notes, optional=()):
    """summary.md's text: a table per density (ours, then the paper's, then the safety columns present:
    optional), then the collect section."""
    lines = ["# Sweep results", "",
             "Each cell: the mean over seeds [95 % percentile bootstrap interval of the mean, "
             f"{BOOTSTRAP_RESAMPLES:,} resamples of the seeds]. Collisions and episodes: totals over all seeds. "
             "One seed: its value alone. Lane changes: per seed's evaluation, all its episodes. "
             "Rows `paper_*`: the paper's table.", ""]
    header = ["controller", "seeds", "collisions / episodes"] + [METRIC_TITLES[m] for m in METRICS]
    densities = sorted({s["density"] for s in summary} | {p["density"] for p in paper_rows}, key=float)
    for density in densities:
        lines += [f"## {density} veh/km", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        for s in (s for s in summary if s["density"] == density):
            seeds = "none (one run)" if s["seedless"] else str(s["seeds"])
            cells = [s["controller"], seeds, f"{s['collisions_total']} / {s['episodes_total']}"]
            for m in METRICS:
                mean, lo, hi = (metric_text(m, s[f"{m}_{part}"]) for part in ("mean", "lo", "hi"))
                cells.append(mean if s["seeds"] == 1 else f"{mean} [{lo}, {hi}]")
            lines.append("| " + " | ".join(cells) + " |")
        footnotes = []
        for p in (p for p in paper_rows if p["density"] == density):
            cells = [p["controller"], "paper", ""] + [metric_text(m, p[m]) for m in METRICS]
            lines.append("| " + " | ".join(cells) + " |")
            if p.get("note"):
                footnotes.append(f"{p['controller']}: {p['note']}.")
        lines += [""] + ([" ".join(footnotes), ""] if footnotes else [])
        if optional:
            lines += safety_table([s for s in summary if s["density"] == density], optional)
    lines += ["## collect", ""]
    if skipped:
        lines += ["Runs left out of the tables:", ""] + [f"- `{run_id}`: {reason}" for run_id, reason in skipped]
    else:
        lines.append("Every run is evaluated.")
    lines += [""] + [f"- {n}" for n in notes] + ([""] if notes else [])
    return "\n".join(lines)
