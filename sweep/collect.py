#!/usr/bin/python3
"""Gathers a sweep's evaluations: a per-seed table, a per-controller summary with bootstrap intervals over
seeds (beside the paper's numbers) and the training curves averaged over seeds.

usage: /usr/bin/python3 sweep/collect.py SWEEP_DIR [--out DIR] [--controllers a,b,c] [--curves a,b] [--smooth 20]
                                          [--policies DIR] [--report-as RUN_ID=CONTROLLER ...]

Reads SWEEP_DIR/runs/<run_id>/run.json ({"id", "label", "seed", "kind", ...}; seed null for SUMO's
driver; kind "eval" for an evaluation without training), <run_id>/state.json if any ({"state": ...,
"reason": ...}), <run_id>/eval/eval.csv (agent eval's columns, one row per density) and <run_id>/train/
(episodes.csv, progress.csv).
Writes into DIR (default SWEEP_DIR/collected):
  eval.csv              one row per (controller, seed, density), the run's eval.csv values unchanged; the
                        safety columns (OPTIONAL_COLUMNS) too when some run's eval.csv has them
  summary.csv           per (controller, density): seeds, episode and collision totals, every metric's
                        mean over seeds with a 95 % percentile bootstrap interval (seeds resampled); for
                        the safety columns present: their means likewise, cost_limit, the counts' totals
  summary.md            the summary as Markdown tables, one per density (and one of the safety columns
                        when present), with the paper's rows, and a list of the runs left out
  training_curves.png   mean over seeds and min-max band of return, cost, lambda and collision rate
  lagrangian.csv        with some run's progress.csv giving lambda: controller, seed, global_step,
                        lambda, Jc of every evaluated training run that has them
  curves/lagrangian.png lambda and Jc against steps, median over seeds and interquartile band
  curves/<label>.png    with --curves (the sweep file's [sweep] curves): training_curves.png draws those
                        labels, and every other label gets its own figure beside the first of them
  episodes/             the paper's figures 3, 5 and 7 per controller, from its runs' evaluation traces
                        (sweep/episode_figures.py); without --controllers, figures no run draws any
                        more are removed
With --policies DIR, every evaluated run's exported actor (train/policy.lcp) is copied to
DIR/<controller>_s<seed>.lcp, the file its rows were evaluated with. A run's controller is its label unless
--report-as (the sweep file's report_as) names it otherwise; an older copy of a run's policy under another
<name>_s<seed>.lcp is named on stderr (DIR may hold other policies, so nothing there is deleted).
Runs without eval/eval.csv, or whose state.json (written by the sweep tool) is not "done", are left out
of the tables and listed. The tables need only the standard library; the curves and figures need
matplotlib and are skipped (and reported) without it.
"""
import argparse
import csv
import functools
import json
import math
import os
import re
import random
import sys

import lagrangian

EVAL_COLUMNS = ["density", "controller", "episodes", "avg_reward", "collision_rate", "avg_accel", "avg_speed",
                "avg_jerk", "lane_changes"]  # the columns every agent eval's eval.csv has
# The safety columns of newer evaluations (older eval.csv files lack them; other columns are ignored):
SAFETY_MEANS = ["avg_cost", "avg_constraint_cost", "shield_capped_frac", "shield_cut_mean_mps2"]  # with intervals
SAFETY_TOTALS = ["lane_changes_refused", "lane_changes_masked"]  # counts over a run's episodes: totals over seeds
OPTIONAL_COLUMNS = ["avg_cost", "avg_constraint_cost", "cost_limit", "shield_capped_frac", "shield_cut_mean_mps2",
                    "lane_changes_refused", "lane_changes_masked"]  # in the order they follow EVAL_COLUMNS
SAFETY_TITLES = {"avg_cost": "avg cost (TTC steps)", "avg_constraint_cost": "avg constraint cost",
                 "cost_limit": "cost limit d", "shield_capped_frac": "shield capped (% of steps)",
                 "shield_cut_mean_mps2": "shield cut (m/s^2)", "lane_changes_refused": "lane changes refused",
                 "lane_changes_masked": "lane changes masked"}  # summary.md headers
OUT_EVAL_COLUMNS = ["controller", "seed", "density", "episodes", "avg_reward", "collision_rate", "avg_accel",
                    "avg_speed", "avg_jerk", "lane_changes"]  # collected eval.csv header
METRICS = ["avg_reward", "collision_rate", "avg_accel", "avg_speed", "avg_jerk", "lane_changes"]  # summarised
METRIC_TITLES = {"avg_reward": "avg reward", "collision_rate": "collision rate",
                 "avg_accel": "avg accel (m/s^2)", "avg_speed": "avg speed (m/s)",
                 "avg_jerk": "avg jerk (m/s^3)", "lane_changes": "lane changes"}  # summary.md headers
BOOTSTRAP_RESAMPLES = 10_000  # resamples of the seeds per (controller, density)
BOOTSTRAP_LEVEL = 0.95  # coverage of the percentile interval
BOOTSTRAP_SEED = 20_240_101  # RNG seed of the resamples (mixed with the number of seeds)
RUN_KINDS = ("policy", "sumo_driver", "eval")  # run.json kinds: a trained policy, SUMO's own driver, an
                                               # evaluation only (a policy file, or another run's policy)
HERE = os.path.dirname(os.path.abspath(__file__))  # sweep/, which also holds plot_seed_curves.py
PAPER_RESULTS = os.path.join(HERE, "paper_results.csv")  # the paper's table (controller paper_*)


class CollectError(RuntimeError):
    """Bad sweep input: the message names the file and the problem."""


class Run:
    """One run of the sweep as run.json describes it."""

    def __init__(self, run_id, label, seed, kind, path, controller=None):
        self.run_id = run_id  # folder name under runs/
        self.label = label  # the run's label, which its evaluation named its traces by
        self.controller = controller or label  # its name in every table, curve and policy file (report_as)
        self.seed = seed  # training seed (int), None for SUMO's driver
        self.kind = kind  # "policy" or "sumo_driver"
        self.path = path  # the run's folder

    def eval_csv(self):
        """Path of the run's evaluation table."""
        return os.path.join(self.path, "eval", "eval.csv")

    def state(self):
        """The run's state.json as a dict ({} when the sweep tool has not written one)."""
        path = os.path.join(self.path, "state.json")
        if not os.path.exists(path):
            return {}
        try:
            with open(path) as f:
                state = json.load(f)
        except (OSError, ValueError) as e:
            raise CollectError(f"{path}: cannot read JSON: {e}") from None
        if not isinstance(state, dict) or not isinstance(state.get("state"), str):
            raise CollectError(f"{path}: expected an object with a 'state' string")
        return state

    def unfinished(self):
        """True when the sweep tool's state.json says the run is not done (no state.json: taken as final)."""
        state = self.state()
        return bool(state) and state["state"] != "done"

    def train_dir(self):
        """Path of the run's training folder."""
        return os.path.join(self.path, "train")


def read_run(run_dir):
    """Parses <run_dir>/run.json into a Run, raising CollectError on a malformed file."""
    path = os.path.join(run_dir, "run.json")
    try:
        with open(path) as f:
            meta = json.load(f)
    except (OSError, ValueError) as e:
        raise CollectError(f"{path}: cannot read JSON: {e}") from None
    if not isinstance(meta, dict):
        raise CollectError(f"{path}: expected a JSON object, got {type(meta).__name__}")
    for key in ("id", "label", "kind"):
        if not isinstance(meta.get(key), str) or not meta[key]:
            raise CollectError(f"{path}: '{key}' must be a non-empty string, got {meta.get(key)!r}")
    if meta["id"] != os.path.basename(os.path.normpath(run_dir)):
        raise CollectError(f"{path}: 'id' is {meta['id']!r} but the folder is {os.path.basename(run_dir)!r}")
    if meta["kind"] not in RUN_KINDS:
        raise CollectError(f"{path}: 'kind' must be one of {', '.join(RUN_KINDS)}, got {meta['kind']!r}")
    seed = meta.get("seed")
    if meta["kind"] == "sumo_driver":
        if seed is not None:
            raise CollectError(f"{path}: a sumo_driver run has seed null, got {seed!r}")
    elif not isinstance(seed, int) or isinstance(seed, bool):
        raise CollectError(f"{path}: 'seed' must be an integer for kind {meta['kind']!r}, got {seed!r}")
    if "," in meta["label"] or "|" in meta["label"]:
        raise CollectError(f"{path}: 'label' may not contain ',' or '|', got {meta['label']!r}")
    return Run(meta["id"], meta["label"], seed, meta["kind"], run_dir)


def read_runs(sweep_dir, report_as=None):
    """Every run under <sweep_dir>/runs/ (sorted by folder name) and the folders without run.json;
    report_as: {run_id: controller} for runs reported under another name than their label."""
    runs_dir = os.path.join(sweep_dir, "runs")
    if not os.path.isdir(runs_dir):
        raise CollectError(f"{runs_dir}: no such folder (expected <sweep_dir>/runs/<run_id>/run.json)")
    runs, without_meta = [], []
    for name in sorted(os.listdir(runs_dir)):
        run_dir = os.path.join(runs_dir, name)
        if not os.path.isdir(run_dir):
            continue
        if not os.path.exists(os.path.join(run_dir, "run.json")):
            without_meta.append(name)
            continue
        run = read_run(run_dir)
        run.controller = (report_as or {}).get(run.run_id, run.label)
        runs.append(run)
    seen = {}
    for run in runs:
        key = (run.controller, run.seed)
        if key in seen:
            raise CollectError(f"runs {seen[key]!r} and {run.run_id!r} are both reported as {run.controller!r} "
                               f"seed {run.seed!r}")
        seen[key] = run.run_id
    return runs, without_meta


def parse_number(text, path, line, column, integer=False):
    """A finite number from a CSV cell, raising CollectError that names the file, line and column."""
    try:
        value = int(text) if integer else float(text)
    except (TypeError, ValueError):
        raise CollectError(f"{path}:{line}: column {column!r}: not a{'n integer' if integer else ' number'}: "
                           f"{text!r}") from None
    if not math.isfinite(value):
        raise CollectError(f"{path}:{line}: column {column!r}: not finite: {text!r}")
    return value


def density_text(value):
    """Canonical text of a density in veh/km (15.0 -> "15")."""
    return format(value, "g")


def read_eval(path):
    """The rows of one run's eval.csv as dicts (values as text, density canonical), checked: EVAL_COLUMNS
    and whichever OPTIONAL_COLUMNS the file has (a number or nan each); other columns are left out."""
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            body = list(reader)
    except OSError as e:
        raise CollectError(f"{path}: cannot read: {e}") from None
    if not header or [c for c in header if c in EVAL_COLUMNS] != EVAL_COLUMNS:
        raise CollectError(f"{path}: header must hold {','.join(EVAL_COLUMNS)} in this order, got "
                           f"{','.join(header or [])}")
    optional = [c for c in OPTIONAL_COLUMNS if c in header]
    rows, densities = [], set()
    for line, cells in enumerate(body, start=2):
        if not cells:
            continue
        if len(cells) != len(header):
            raise CollectError(f"{path}:{line}: {len(cells)} cells, expected {len(header)}")
        row = {k: v for k, v in zip(header, cells) if k in EVAL_COLUMNS or k in optional}
        density = parse_number(row["density"], path, line, "density")
        row["density"] = density_text(density)
        if row["density"] in densities:
            raise CollectError(f"{path}:{line}: density {row['density']} appears twice")
        densities.add(row["density"])
        if parse_number(row["episodes"], path, line, "episodes", integer=True) <= 0:
            raise CollectError(f"{path}:{line}: column 'episodes' must be positive, got {row['episodes']!r}")
        for metric in METRICS:
            parse_number(row[metric], path, line, metric)
        for column in optional:
            optional_number(row[column], path, line, column)
        rate = float(row["collision_rate"])
        if not 0.0 <= rate <= 1.0:
            raise CollectError(f"{path}:{line}: column 'collision_rate' must be in [0, 1], "
                               f"got {row['collision_rate']!r}")
        rows.append(row)
    controllers = sorted({r["controller"] for r in rows})
    if len(controllers) > 1:
        raise CollectError(f"{path}: holds controllers {', '.join(controllers)}; a run's eval.csv holds one")
    return rows


def optional_number(text, path, line, column):
    """A safety column's cell: its finite value, or None for nan or an empty cell (not measured)."""
    if text.strip().lower() in ("", "nan", "-nan"):
        return None
    return parse_number(text, path, line, column)


def present_columns(rows):
    """The OPTIONAL_COLUMNS some per-seed row has, in their order."""
    return [c for c in OPTIONAL_COLUMNS if any(c in r for r in rows)]


def gather(sweep_dir, report_as=None):
    """Reads the sweep: (per-seed rows in OUT_EVAL_COLUMNS, runs, runs left out as (run_id, reason))."""
    runs, without_meta = read_runs(sweep_dir, report_as)
    skipped = [(name, "no run.json") for name in without_meta]
    rows = []
    for run in runs:
        path = run.eval_csv()
        if run.unfinished():  # an evaluation under way or cut short has a partial eval.csv
            state = run.state()
            reason = f"not evaluated (state: {state['state']}"
            skipped.append((run.run_id, reason + (f": {state['reason']})" if state.get("reason") else ")")))
            continue
        if not os.path.exists(path):
            skipped.append((run.run_id, "not evaluated (no eval/eval.csv)"))
            continue
        eval_rows = read_eval(path)
        if not eval_rows:
            skipped.append((run.run_id, "not evaluated (eval/eval.csv has no rows)"))
            continue
        for r in eval_rows:
            out = {k: r[k] for k in OUT_EVAL_COLUMNS + OPTIONAL_COLUMNS if k in r}
            out["controller"] = run.controller
            out["seed"] = "" if run.seed is None else str(run.seed)
            rows.append(out)
    rows.sort(key=row_order)
    return rows, runs, skipped


def evaluated_runs(runs, skipped):
    """The runs gather() did not leave out (skipped: its (run_id, reason) list)."""
    left_out = {run_id for run_id, _ in skipped}
    return [r for r in runs if r.run_id not in left_out]


def row_order(row):
    """Sort key of a per-seed row: controller, seed (empty first, then numeric), density (numeric)."""
    seed = row["seed"]
    return row["controller"], (seed != "", int(seed) if seed else 0), float(row["density"])


def mean_of(values):
    """Mean of a non-empty list, exact for equal values and clamped into [min, max]."""
    low, high = min(values), max(values)
    if low == high:
        return low
    return min(max(math.fsum(values) / len(values), low), high)


def quantile(sorted_values, q):
    """The q-quantile (0..1) of sorted values, interpolated linearly between order statistics."""
    position = q * (len(sorted_values) - 1)
    below = math.floor(position)
    above = min(below + 1, len(sorted_values) - 1)
    weight = position - below
    return sorted_values[below] + weight * (sorted_values[above] - sorted_values[below])


@functools.lru_cache(maxsize=64)
def resample_draws(n, rng_seed=BOOTSTRAP_SEED, resamples=BOOTSTRAP_RESAMPLES):
    """The bootstrap's resamples of n seeds: `resamples` tuples of n indices drawn with replacement, fixed
    by (n, rng_seed), so a cell's interval depends on its own values only."""
    rng = random.Random(rng_seed * 1_000_003 + n)
    indices = range(n)
    return tuple(tuple(rng.choices(indices, k=n)) for _ in range(resamples))


def bootstrap_intervals(columns, rng_seed=BOOTSTRAP_SEED, resamples=BOOTSTRAP_RESAMPLES, level=BOOTSTRAP_LEVEL):
    """Percentile bootstrap intervals (lo, hi) of the mean of each column; all columns are resampled with
    the same draws of seeds (rows), so the columns stay paired. Columns are equally long, non-empty."""
    n = len(columns[0])
    if n == 0 or any(len(c) != n for c in columns):
        raise ValueError("bootstrap_intervals needs non-empty columns of equal length")
    draws = resample_draws(n, rng_seed, resamples)
    tail = (1.0 - level) / 2.0
    intervals = []
    for column in columns:
        low, high = min(column), max(column)
        if low == high:
            intervals.append((low, low))
            continue
        pick = column.__getitem__
        sample = sorted([sum(map(pick, draw)) / n for draw in draws])
        lo = min(max(quantile(sample, tail), low), high)
        hi = min(max(quantile(sample, 1.0 - tail), low), high)
        intervals.append((lo, hi))
    return intervals


def bootstrap_interval(values, rng_seed=BOOTSTRAP_SEED, resamples=BOOTSTRAP_RESAMPLES, level=BOOTSTRAP_LEVEL):
    """Percentile bootstrap interval (lo, hi) of the mean of one list of values, reproducible by rng_seed."""
    return bootstrap_intervals([list(values)], rng_seed, resamples, level)[0]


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


def write_csv(path, columns, rows):
    """Writes dict rows under a header, via a temporary file so a reader never sees half a file."""
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        for r in rows:
            w.writerow([number_text(r[c]) for c in columns])
    os.replace(tmp, path)


def write_text(path, text):
    """Writes a text file via a temporary file."""
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


POLICY_MAGIC = b"LCPOLICY"  # first bytes of an exported policy file (agent/core/binary_io.hpp)


def copy_policies(runs, policies_dir):
    """Copies each run's train/policy.lcp to policies_dir/<controller>_s<seed>.lcp (atomically, only when it
    differs); returns the paths written. A missing or foreign file is a CollectError naming it."""
    written = []
    for run in runs:
        if run.kind != "policy":
            continue
        source = os.path.join(run.train_dir(), "policy.lcp")
        try:
            with open(source, "rb") as f:
                data = f.read()
        except OSError as e:
            raise CollectError(f"{source}: cannot read the run's policy: {e}") from None
        if not data.startswith(POLICY_MAGIC):
            raise CollectError(f"{source}: not an exported policy (no {POLICY_MAGIC.decode()} header)")
        target = os.path.join(policies_dir, f"{run.controller}_s{run.seed}.lcp")
        try:
            with open(target, "rb") as f:
                if f.read() == data:
                    continue
        except OSError:
            pass
        os.makedirs(policies_dir, exist_ok=True)
        tmp = target + ".tmp"
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, target)
        written.append(target)
    return written


def stale_policy_copies(runs, policies_dir):
    """[(path, run_id, current path)]: files of policies_dir named <name>_s<seed>.lcp that hold the policy of an
    evaluated run now copied under another name (left behind when a run's controller changed)."""
    if not os.path.isdir(policies_dir):
        return []
    current = {}
    for run in runs:
        source = os.path.join(run.train_dir(), "policy.lcp")
        if run.kind == "policy" and os.path.isfile(source):
            with open(source, "rb") as f:
                current.setdefault(f.read(), []).append((run.run_id, f"{run.controller}_s{run.seed}.lcp"))
    stale = []
    for name in sorted(os.listdir(policies_dir)):
        if not re.fullmatch(r".+_s\d+\.lcp", name):
            continue
        with open(os.path.join(policies_dir, name), "rb") as f:
            owners = current.get(f.read(), [])
        if owners and name not in [target for _, target in owners]:
            run_id, target = owners[0]
            stale.append((os.path.join(policies_dir, name), run_id, os.path.join(policies_dir, target)))
    return stale


def remove_stale_figures(folder, drawn):
    """Deletes the .png files of folder (episodes/, curves/) that this collect did not draw (a controller renamed
    or gone, an episode kind its runs no longer have); returns their paths."""
    removed = []
    for name in sorted(os.listdir(folder)) if os.path.isdir(folder) else []:
        path = os.path.join(folder, name)
        if name.endswith(".png") and path not in drawn:
            os.remove(path)
            removed.append(path)
    return removed


def draw_curves(runs, out_dir, controllers, curves, smooth_episodes, plot_seed_curves, keep=()):
    """Draws training_curves.png into out_dir: `controllers` (None: all), or with `curves` (and no
    controllers) the controllers listed there that have runs, and then every other controller in
    curves/<controller>.png beside the first of them, removing the figures there that no controller draws
    now (but those in keep). Returns (paths written, notes for summary.md)."""
    png = os.path.join(out_dir, "training_curves.png")
    labels = sorted({r.controller for r in runs if r.kind == "policy"})
    grouped = bool(curves) and not controllers  # curves/ drawn: the main figure holds the listed labels
    main = [c for c in curves if c in labels] if grouped else controllers
    plotted, missing = [], []
    if main or not grouped:  # a grouped sweep none of whose listed labels has runs yet draws no main figure
        try:
            plotted, missing = plot_seed_curves.plot_runs(runs, png, main, smooth_episodes)
        except ValueError as e:
            raise CollectError(str(e)) from None
    written, missing = ([png] if plotted else []), dict(missing)
    notes = [] if plotted else [f"training curves not drawn: no run of {', '.join(main or curves or labels)} "
                                f"has a train/episodes.csv"]
    if grouped:
        folder = os.path.join(out_dir, "curves")
        reference = main[:1]
        for label in [c for c in labels if c not in curves]:
            path = os.path.join(folder, f"{label}.png")
            title = f"{label} against {reference[0]}" if reference else label
            plotted, more = plot_seed_curves.plot_runs(runs, path, reference + [label], smooth_episodes,
                                                       title=f"Training of {title}, mean over seeds (band: min-max)")
            missing.update(more)
            if label in plotted:
                written.append(path)
        for path in remove_stale_figures(folder, set(written) | set(keep)):
            print(f"collect: removed {path} (no controller draws it now)", file=sys.stderr)
    notes += [f"`{run_id}`: no training curve ({reason})" for run_id, reason in missing.items()]
    return written, notes


def write_lagrangian(evaluated, out_dir):
    """Writes lagrangian.csv of the evaluated training runs that log a lambda (removes an older one when none
    does); returns (by_controller's curves, the paths written)."""
    curves = lagrangian.by_controller(evaluated)
    path = os.path.join(out_dir, "lagrangian.csv")
    if curves:
        write_csv(path, lagrangian.COLUMNS, lagrangian.table_rows(curves))
        return curves, [path]
    if os.path.exists(path):
        os.remove(path)
    return curves, []


def draw_lagrangian(evaluated, curves, out_dir, chosen):
    """Draws curves/lagrangian.png of the controllers in chosen (None: all) that log a lambda; returns the
    paths written ([] when none of them does)."""
    import plot_lagrangian
    shown = {c: curves[c] for c in (chosen or curves) if c in curves}
    limits = {}
    for run in evaluated:
        if run.controller in shown and run.controller not in limits:
            limits[run.controller] = lagrangian.cost_limit(run.train_dir())
    path = os.path.join(out_dir, "curves", "lagrangian.png")
    if shown and plot_lagrangian.plot(shown, limits, path):
        return [path]
    return []


def collect(sweep_dir, out_dir, controllers=None, smooth_episodes=20, policies_dir=None, report_as=None,
            curves=None):
    """Writes eval.csv, summary.csv, summary.md, lagrangian.csv, training_curves.png (and with curves,
    curves/), curves/lagrangian.png and episodes/ into out_dir, and with policies_dir the evaluated runs'
    policies; returns the paths written. controllers:
    names to plot (None: all); curves: the controllers drawn together in training_curves.png, every other one
    beside the first of them in curves/<controller>.png (the sweep file's [sweep] curves; ignored with
    controllers); the tables always hold every evaluated run. report_as: {run_id: controller} for runs
    reported under another name than their label (the sweep file's report_as)."""
    rows, runs, skipped = gather(sweep_dir, report_as)
    labels = {r.controller for r in runs}
    unknown = [c for c in controllers or [] if c not in labels]
    if unknown:
        raise CollectError(f"--controllers: no run has label {', '.join(unknown)} "
                           f"(labels: {', '.join(sorted(labels))})")
    os.makedirs(out_dir, exist_ok=True)
    written = []
    path = os.path.join(out_dir, "eval.csv")
    optional = present_columns(rows)
    write_csv(path, OUT_EVAL_COLUMNS + optional, [dict({c: "" for c in optional}, **r) for r in rows])
    written.append(path)
    summary = summarise(rows)
    path = os.path.join(out_dir, "summary.csv")
    write_csv(path, summary_columns(optional), summary)
    written.append(path)

    evaluated = evaluated_runs(runs, skipped)
    lambdas, paths = write_lagrangian(evaluated, out_dir)
    written += paths
    notes = []
    if HERE not in sys.path:
        sys.path.insert(0, HERE)
    try:
        import plot_seed_curves
    except ModuleNotFoundError as e:
        if e.name not in ("matplotlib", "numpy"):
            raise
        plot_seed_curves = None
        notes.append(f"training curves not drawn: {e}")
    if plot_seed_curves is not None:
        lambda_figure = draw_lagrangian(evaluated, lambdas, out_dir, controllers or curves)
        figures, more = draw_curves(runs, out_dir, controllers, curves, smooth_episodes, plot_seed_curves,
                                    keep=lambda_figure)
        written += figures + lambda_figure
        notes += more
        stale = os.path.join(out_dir, "curves", "lagrangian.png")
        if not lambda_figure and not controllers and os.path.exists(stale):
            os.remove(stale)
            print(f"collect: removed {stale} (no controller logs a lambda now)", file=sys.stderr)
    if plot_seed_curves is not None:
        import episode_figures
        try:
            figures, kept, missing = episode_figures.draw_all(evaluated, os.path.join(out_dir, "episodes"),
                                                              controllers)
        except (OSError, ValueError, KeyError) as e:
            raise CollectError(f"episode figures: {e}") from None
        written += figures
        notes += missing
        if not controllers:  # every controller drawn or kept: the folder holds exactly those figures
            for path in remove_stale_figures(os.path.join(out_dir, "episodes"), set(figures) | set(kept)):
                print(f"collect: removed {path} (no run draws it now)", file=sys.stderr)
    if policies_dir:
        written += copy_policies(evaluated, policies_dir)
        for path, run_id, target in stale_policy_copies(evaluated, policies_dir):
            print(f"collect: {path} holds the policy of run {run_id}, copied now as {target}; "
                  f"delete the old copy", file=sys.stderr)
    path = os.path.join(out_dir, "summary.md")
    write_text(path, markdown(summary, read_paper_results(), skipped, notes, optional))
    written.insert(2, path)
    for run_id, reason in skipped:
        print(f"collect: {run_id}: {reason}", file=sys.stderr)
    return written


def main(argv=None):
    """Command line: collect.py SWEEP_DIR [--out DIR] [--controllers a,b] [--smooth N]."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sweep_dir", help="the sweep folder (holds runs/<run_id>/)")
    p.add_argument("--out", help="output folder (default SWEEP_DIR/collected)")
    p.add_argument("--controllers", help="comma-separated labels to plot (default: all)")
    p.add_argument("--curves", help="comma-separated labels drawn together in training_curves.png; every other "
                                    "one in curves/<label>.png beside the first (default: all in one figure)")
    p.add_argument("--smooth", type=int, default=20, help="moving-average window of the curves, in episodes")
    p.add_argument("--policies", help="copy each evaluated run's policy here as <controller>_s<seed>.lcp")
    p.add_argument("--report-as", action="append", default=[], metavar="RUN_ID=CONTROLLER",
                   help="report a run under another controller name than its label (repeatable)")
    a = p.parse_args(argv)
    if a.smooth < 1:
        p.error(f"--smooth must be at least 1, got {a.smooth}")
    report_as = {}
    for item in a.report_as:
        run_id, eq, name = item.partition("=")
        if not eq or not run_id or not name or "," in name or "|" in name:
            p.error(f"--report-as {item!r}: expected RUN_ID=CONTROLLER (no ',' or '|' in the name)")
        report_as[run_id] = name
    controllers = [c for c in a.controllers.split(",") if c] if a.controllers else None
    curves = [c for c in a.curves.split(",") if c] if a.curves else None
    try:
        written = collect(a.sweep_dir, a.out or os.path.join(a.sweep_dir, "collected"), controllers, a.smooth,
                          a.policies, report_as, curves)
    except CollectError as e:
        print(f"collect: error: {e}", file=sys.stderr)
        return 1
    for path in written:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
