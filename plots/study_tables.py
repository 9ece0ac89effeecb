"""A study's collected tables, by method and seed: what `sweep.sh collect` writes into its folder.

- eval.csv: one row per (controller, seed, density); the columns of every evaluation (METRICS) and the
  safety columns of newer ones (SAFETY_METRICS, cost_limit, the lane-change counts), nan or empty where not
  measured. SUMO's driver (no seed) is left out: it has no seeds to pair.
- lagrangian.csv (optional): controller, seed, global_step, lambda, Jc of the training runs that log lambda.
"""
import math
import os

from plots.table_io import TableError, density_key, number, read_rows

METRICS = ("avg_reward", "collision_rate", "avg_accel", "avg_speed", "avg_jerk", "lane_changes")
SAFETY_METRICS = ("avg_cost", "avg_constraint_cost", "shield_capped_frac", "shield_cut_mean_mps2")
OTHER_COLUMNS = ("cost_limit", "lane_changes_refused", "lane_changes_masked")
NEEDED = ("controller", "seed", "density", "episodes", "collision_rate") + METRICS


def tables_dir(study_dir):
    """The folder that holds the study's eval.csv: study_dir itself or its collected/."""
    for candidate in (study_dir, os.path.join(study_dir, "collected")):
        if os.path.isfile(os.path.join(candidate, "eval.csv")):
            return candidate
    raise TableError(f"{study_dir}: no eval.csv here or in collected/ (launch_scripts/sweep.sh collect writes it)")


def _optional(path, line, column, text):
    """A safety cell's value, None for nan or an empty cell."""
    if text is None or text.strip().lower() in ("", "nan", "-nan"):
        return None
    return number(path, line, column, text)


class Study:
    """seeds[controller][density][seed] = {column: value (None where not measured), "collisions": int};
    columns: the optional columns the file has; lambdas[controller][seed] = [(step, lambda)] (None without
    lagrangian.csv)."""

    def __init__(self, folder):
        self.folder = folder
        self.eval_path = os.path.join(folder, "eval.csv")
        self.seeds, self.columns = {}, []
        rows = read_rows(self.eval_path, NEEDED)
        if rows:
            header = rows[0][1].keys()
            self.columns = [c for c in SAFETY_METRICS + OTHER_COLUMNS if c in header]
        for line, row in rows:
            if row["seed"] == "":
                continue
            try:
                seed = int(row["seed"])
            except ValueError:
                raise TableError(f"{self.eval_path}:{line}: seed is {row['seed']!r}, not an integer") from None
            values = {m: number(self.eval_path, line, m, row[m]) for m in METRICS}
            values.update({c: _optional(self.eval_path, line, c, row.get(c)) for c in self.columns})
            episodes = number(self.eval_path, line, "episodes", row["episodes"])
            values["episodes"] = int(episodes)
            values["collisions"] = round(values["collision_rate"] * episodes)
            cell = self.seeds.setdefault(row["controller"], {}).setdefault(
                density_key(row["density"], self.eval_path, line), {})
            if seed in cell:
                raise TableError(f"{self.eval_path}:{line}: {row['controller']} seed {seed} appears twice")
            cell[seed] = values
        self.lambdas = self._read_lambdas(os.path.join(folder, "lagrangian.csv"))

    @staticmethod
    def _read_lambdas(path):
        if not os.path.isfile(path):
            return None
        found = {}
        for line, row in read_rows(path, ["controller", "seed", "global_step", "lambda"]):
            step = number(path, line, "global_step", row["global_step"])
            lam = float(row["lambda"]) if row["lambda"] not in ("", None) else math.nan
            if math.isfinite(lam):
                found.setdefault(row["controller"], {}).setdefault(int(row["seed"]), []).append((step, lam))
        return found

    def metrics(self):
        """The metrics the report covers: every evaluation's, then the safety ones the file has."""
        return list(METRICS) + [c for c in SAFETY_METRICS if c in self.columns]

    def densities(self):
        """Every density of the table, ascending (text)."""
        return sorted({d for cells in self.seeds.values() for d in cells}, key=float)

    def seed_values(self, controller, density, column):
        """{seed: value} of a controller at a density (value None where not measured); {} without rows."""
        return {s: v.get(column) for s, v in self.seeds.get(controller, {}).get(density, {}).items()}

    def seed_list(self, controller):
        """Every seed the controller has at some density, ascending."""
        return sorted({s for cell in self.seeds.get(controller, {}).values() for s in cell})
