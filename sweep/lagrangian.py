"""The Lagrange multiplier of a sweep's training runs, as their progress.csv logs it: lambda and Jc (the cost
estimate lambda is driven by) against environment steps, for collect's lagrangian.csv and curves/lagrangian.png.

A run without those columns, or whose lambda is nan on every row (PASAC), has none. Standard library only.
"""
import csv
import math
import os
import tomllib

LAMBDA_COLUMN = "lagrangian/lambda"  # progress.csv
JC_COLUMN = "lagrangian/Jc"
COLUMNS = ["controller", "seed", "global_step", "lambda", "Jc"]  # lagrangian.csv


def _finite(text):
    """A cell's finite value, None for nan, an empty or a malformed cell."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def read_progress(train_dir):
    """[(step, lambda, Jc or None)] of the rows of train_dir/progress.csv with a finite lambda ([] without the
    file or the column). A row cut short (the one the trainer is writing) is left out."""
    path = os.path.join(train_dir, "progress.csv")
    if not os.path.isfile(path):
        return []
    rows = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if LAMBDA_COLUMN not in (reader.fieldnames or []):
            return []
        for r in reader:
            step, lam = _finite(r.get("global_step")), _finite(r.get(LAMBDA_COLUMN))
            if step is None or lam is None:
                continue
            rows.append((int(step), lam, _finite(r.get(JC_COLUMN))))
    return rows


def cost_limit(train_dir):
    """The run's d (pid.cost_limit of its train/config.toml), None when it has none."""
    try:
        with open(os.path.join(train_dir, "config.toml"), "rb") as f:
            value = tomllib.load(f).get("pid", {}).get("cost_limit")
    except (OSError, tomllib.TOMLDecodeError):
        return None
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def by_controller(runs):
    """{controller: {seed: [(step, lambda, Jc)]}} of the training runs (sweep.runs.Run, kind "policy") that
    log a lambda, in controller and seed order."""
    found = {}
    for run in sorted(runs, key=lambda r: (r.controller, r.seed or 0)):
        if run.kind != "policy":
            continue
        rows = read_progress(run.train_dir())
        if rows:
            found.setdefault(run.controller, {})[run.seed] = rows
    return found


def table_rows(curves):
    """lagrangian.csv's rows (dicts by COLUMNS) of by_controller's curves; Jc empty where nan."""
    return [{"controller": c, "seed": seed, "global_step": step, "lambda": lam, "Jc": "" if jc is None else jc}
            for c, seeds in curves.items() for seed, rows in seeds.items() for step, lam, jc in rows]
