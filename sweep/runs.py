"""A sweep folder as collect reads it: its runs (run.json, state.json) and their evaluation tables.

<sweep_dir>/runs/<run_id>/run.json        {"id", "label", "seed", "kind", ...}: seed null for SUMO's driver, kind
                                          "eval" for an evaluation without training (RUN_KINDS)
<sweep_dir>/runs/<run_id>/state.json      written by the sweep tool: {"state": ..., "reason": ...}
<sweep_dir>/runs/<run_id>/eval/eval.csv   agent eval's table, one row per density (EVAL_COLUMNS, and the
                                          OPTIONAL_COLUMNS of newer evaluations)
<sweep_dir>/runs/<run_id>/train/          the training (episodes.csv, progress.csv, config.toml, policy.lcp)

gather() turns the evaluated runs into per-seed rows (OUT_EVAL_COLUMNS); a run without eval/eval.csv, or whose
state.json says it is not done, is left out and named. Every malformed input is a CollectError naming the file.
Standard library only.
"""
import csv
import json
import math
import os

EVAL_COLUMNS = ["density", "controller", "episodes", "avg_reward", "collision_rate", "avg_accel", "avg_speed",
                "avg_jerk", "lane_changes"]  # the columns every agent eval's eval.csv has
# The safety columns of newer evaluations (older eval.csv files lack them; other columns are ignored):
SAFETY_MEANS = ["avg_cost", "avg_constraint_cost", "shield_capped_frac", "shield_cut_mean_mps2"]  # with intervals
SAFETY_TOTALS = ["lane_changes_refused", "lane_changes_masked"]  # counts over a run's episodes: totals over seeds
OPTIONAL_COLUMNS = ["avg_cost", "avg_constraint_cost", "cost_limit", "shield_capped_frac", "shield_cut_mean_mps2",
                    "lane_changes_refused", "lane_changes_masked"]  # in the order they follow EVAL_COLUMNS
OUT_EVAL_COLUMNS = ["controller", "seed", "density", "episodes", "avg_reward", "collision_rate", "avg_accel",
                    "avg_speed", "avg_jerk", "lane_changes"]  # collected eval.csv header
METRICS = ["avg_reward", "collision_rate", "avg_accel", "avg_speed", "avg_jerk", "lane_changes"]  # summarised
RUN_KINDS = ("policy", "sumo_driver", "eval")  # run.json kinds: a trained policy, SUMO's own driver, an
                                               # evaluation only (a policy file, or another run's policy)


class CollectError(RuntimeError):
    """Bad sweep input: the message names the file and the problem."""


class Run:
    """One run of the sweep as run.json describes it."""

    def __init__(self, run_id, label, seed, kind, path, controller=None):
        self.run_id = run_id  # folder name under runs/
        self.label = label  # the run's label, which its evaluation named its traces by
        self.controller = controller or label  # its name in every table, curve and policy file (report_as)
        self.seed = seed  # training seed (int), None for SUMO's driver
        self.kind = kind  # one of RUN_KINDS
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
