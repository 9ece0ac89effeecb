"""Reads a sweep file (TOML) and expands it into the runs of the sweep.

A sweep is a list of runs. A run is one training (a config file, `--set` overrides, a seed) followed by
its evaluation, the evaluation of SUMO's own driver (run id "sumo"), or an evaluation only: of a policy
file, or of another run's trained policy with other evaluation overrides (the counterfactual with the
longitudinal shield off). The file format is documented in sweep/README.md and in the example sweeps in
sweep/examples/.
"""
import dataclasses
import itertools
import os
import re
import tomllib

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LABEL_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
SUMO_DRIVER_ID = "sumo"  # the run id and label of SUMO's own driver
SHIELD_OFF_SUFFIX = "_shield_off"  # label (and controller) of a policy evaluated with its shield off
SHIELD_OFF_SET = 'eval.longitudinal_shield="off"'  # the agent eval override of those evaluations
POLICY_MAGIC = b"LCPOLICY"  # first bytes of an exported policy file (agent/core/binary_io.hpp)


class SweepFileError(ValueError):
    """A sweep file that cannot be used; the message names the file, the key and the fix."""


@dataclasses.dataclass(frozen=True)
class Run:
    id: str                 # run folder name: <label>_s<seed>, or "sumo"
    label: str              # controller label in the tables
    seed: int | None        # training seed (None for SUMO's driver)
    kind: str               # "policy" (train, then evaluate), "sumo_driver" or "eval" (evaluate only)
    config: str             # agent config file, relative to the repository root ("" for SUMO's driver and
                            # for an evaluation of another run's policy, which uses that run's train/config.toml)
    sets: tuple = ()        # agent --set overrides, in order (sweep-wide ones first): the training's for a
                            # "policy" run, the evaluation's for the others
    report_as: str = ""     # the controller name collect reports the run under ("": its label)
    policy: str = ""        # kind "eval": the policy file, relative to the repository root ("" with source)
    source: str = ""        # kind "eval": the id of the sweep's run whose trained policy it evaluates

    def config_path(self):
        """The config file, absolute (the file gives it relative to the repository root)."""
        return self.config if os.path.isabs(self.config) else os.path.join(REPO_ROOT, self.config)

    @property
    def controller(self):
        """The run's name in collect's tables and policy file names: report_as, else the label."""
        return self.report_as or self.label

    def policy_path(self):
        """Kind "eval" with a policy file: the file, absolute ("" otherwise)."""
        if not self.policy:
            return ""
        return self.policy if os.path.isabs(self.policy) else os.path.join(REPO_ROOT, self.policy)

    def definition(self):
        """What identifies the run: a second `run` refuses a run folder whose definition differs (report_as
        is not part of it: it renames the run's rows, it does not change the run)."""
        d = {"id": self.id, "label": self.label, "seed": self.seed, "kind": self.kind,
             "config": self.config, "set": list(self.sets)}
        if self.kind == "eval":
            d.update(policy=self.policy, source=self.source)
        return d


@dataclasses.dataclass(frozen=True)
class Sweep:
    path: str               # the sweep file, absolute
    name: str               # sweep name (Slurm job name lc-<name>)
    out_dir: str            # sweep folder, absolute
    train_bridges: int      # SUMO + bridge stacks per training run
    eval_bridges: int       # stacks per evaluation
    eval_densities: tuple   # veh/km
    eval_episodes: int      # episodes per density
    eval_sets: tuple        # agent eval --set overrides
    slurm: dict             # [slurm] defaults: partition, time, cpus_per_task, mem, max_parallel, extra
    runs: tuple             # Run, in file order (SUMO's driver first when evaluated)
    curves: tuple = ()      # controllers drawn together in collect's training_curves.png (): all of them

    def run(self, run_id):
        """The run with this id; SweepFileError naming the known ids otherwise."""
        for r in self.runs:
            if r.id == run_id:
                return r
        raise SweepFileError(f"{self.path}: no run '{run_id}' (runs: {', '.join(r.id for r in self.runs)})")


def _err(path, where, message):
    return SweepFileError(f"{path}: {where}: {message}")


def _take(table, key, kind, default, path, where):
    """table[key] checked against kind (a type or tuple of types); default when absent."""
    if key not in table:
        return default
    value = table[key]
    if isinstance(value, bool) and kind in (int, float, (int, float)):
        raise _err(path, f"{where}.{key}", f"expected a number, got {value!r}")
    if not isinstance(value, kind):
        names = kind.__name__ if isinstance(kind, type) else " or ".join(k.__name__ for k in kind)
        raise _err(path, f"{where}.{key}", f"expected {names}, got {value!r}")
    return value


def _strings(table, key, path, where):
    values = _take(table, key, list, [], path, where)
    for v in values:
        if not isinstance(v, str) or "=" not in v:
            raise _err(path, f"{where}.{key}", f"expected a list of \"section.key=value\" strings, got {v!r}")
    return tuple(values)


def _seeds(table, path, where):
    seeds = _take(table, "seeds", list, None, path, where)
    if not seeds:
        raise _err(path, f"{where}.seeds", "give a non-empty list of seeds, e.g. seeds = [1, 2, 3]")
    for s in seeds:
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise _err(path, f"{where}.seeds", f"seeds are integers >= 0, got {s!r}")
    if len(set(seeds)) != len(seeds):
        raise _err(path, f"{where}.seeds", f"a seed is listed twice: {seeds}")
    return seeds


def _config_path(value, path, where):
    full = value if os.path.isabs(value) else os.path.join(REPO_ROOT, value)
    if not os.path.isfile(full):
        raise _err(path, where, f"config file '{value}' not found (paths are relative to the repository root)")
    return value


def _check_label(label, path, where):
    if not LABEL_RE.match(label):
        raise _err(path, where, f"label '{label}' must be letters, digits, '_', '.' or '-'")
    if label == SUMO_DRIVER_ID:
        raise _err(path, where, f"label '{SUMO_DRIVER_ID}' is SUMO's driver (set eval.sumo_driver = true instead)")
    return label


def _value_text(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float, str)):
        return str(v)
    raise TypeError(v)


def shield_off_copy(run, eval_sets):
    """The evaluation of a run's policy (trained or a file) with its longitudinal shield off: label and
    controller <label>_shield_off, the sweep's evaluation overrides and then eval.longitudinal_shield="off"."""
    label = run.label + SHIELD_OFF_SUFFIX
    report_as = run.report_as + SHIELD_OFF_SUFFIX if run.report_as else ""
    if run.kind == "policy":
        return Run(f"{label}_s{run.seed}", label, run.seed, "eval", "", eval_sets + (SHIELD_OFF_SET,), report_as,
                   source=run.id)
    return Run(f"{label}_s{run.seed}", label, run.seed, "eval", run.config, run.sets + (SHIELD_OFF_SET,), report_as,
               policy=run.policy)


def _with_shield_off(runs, entry, path, where, eval_sets):
    """The entry's runs, each followed by its shield-off evaluation when the entry says shield_off = true."""
    if not _take(entry, "shield_off", bool, False, path, where):
        return runs
    return [x for r in runs for x in (r, shield_off_copy(r, eval_sets))]


def _expand_list_entry(entry, index, path, common_sets, eval_sets):
    where = f"runs[{index}]"
    label = _check_label(_take(entry, "label", str, None, path, where) or "", path, f"{where}.label")
    config = _config_path(_take(entry, "config", str, None, path, where) or "", path, f"{where}.config")
    sets = common_sets + _strings(entry, "set", path, where)
    known = ("label", "config", "set", "seeds", "report_as", "shield_off")
    unknown = set(entry) - set(known)
    if unknown:
        raise _err(path, where, f"unknown key(s) {sorted(unknown)} (known: {', '.join(known)})")
    report_as = _take(entry, "report_as", str, "", path, where)
    if report_as:
        _check_label(report_as, path, f"{where}.report_as")
    runs = [Run(f"{label}_s{s}", label, s, "policy", config, sets, report_as) for s in _seeds(entry, path, where)]
    return _with_shield_off(runs, entry, path, where, eval_sets)


def _seed_path(template, seed, path, where, what):
    """A file path of an [[evals]] entry for one seed ({seed} replaced), checked to exist."""
    try:
        value = template.format(seed=seed)
    except (KeyError, IndexError, ValueError):
        raise _err(path, where, f"'{template}': the only placeholder is {{seed}}") from None
    full = value if os.path.isabs(value) else os.path.join(REPO_ROOT, value)
    if not os.path.isfile(full):
        raise _err(path, where, f"{what} '{value}' (seed {seed}) not found (paths are relative to the repository root)")
    return value, full


def _expand_eval_entry(entry, index, path, eval_sets):
    """An [[evals]] entry: existing policy files evaluated with their configs, one run per seed."""
    where = f"evals[{index}]"
    known = ("label", "policy", "config", "seeds", "set", "report_as", "shield_off")
    unknown = set(entry) - set(known)
    if unknown:
        raise _err(path, where, f"unknown key(s) {sorted(unknown)} (known: {', '.join(known)})")
    label = _check_label(_take(entry, "label", str, None, path, where) or "", path, f"{where}.label")
    report_as = _take(entry, "report_as", str, "", path, where)
    if report_as:
        _check_label(report_as, path, f"{where}.report_as")
    for key in ("policy", "config"):
        if not _take(entry, key, str, "", path, where):
            raise _err(path, f"{where}.{key}", f"give the {key} file, e.g. {key} = \"results/policies/x_s{{seed}}."
                                               f"{'lcp' if key == 'policy' else 'toml'}\"")
    sets = eval_sets + _strings(entry, "set", path, where)
    runs = []
    for seed in _seeds(entry, path, where):
        policy, full = _seed_path(entry["policy"], seed, path, f"{where}.policy", "policy file")
        with open(full, "rb") as f:
            if f.read(len(POLICY_MAGIC)) != POLICY_MAGIC:
                raise _err(path, f"{where}.policy", f"'{policy}' (seed {seed}) is not an exported policy "
                                                    f"(no {POLICY_MAGIC.decode()} header)")
        config, _ = _seed_path(entry["config"], seed, path, f"{where}.config", "config file")
        runs.append(Run(f"{label}_s{seed}", label, seed, "eval", config, sets, report_as, policy=policy))
    return _with_shield_off(runs, entry, path, where, eval_sets)


def _expand_grid_entry(entry, index, path, common_sets, eval_sets):
    where = f"grid[{index}]"
    known = ("label", "configs", "set", "seeds", "axes", "shield_off")
    unknown = set(entry) - set(known)
    if unknown:
        raise _err(path, where, f"unknown key(s) {sorted(unknown)} (known: {', '.join(known)})")
    configs = _take(entry, "configs", list, None, path, where)
    if not configs or not all(isinstance(c, str) for c in configs):
        raise _err(path, f"{where}.configs", "give a non-empty list of config files")
    configs = [_config_path(c, path, f"{where}.configs") for c in configs]
    axes = _take(entry, "axes", dict, {}, path, where)
    for key, values in axes.items():
        if "." not in key:
            raise _err(path, f"{where}.axes", f"axis '{key}' must be a config key 'section.key'")
        if not isinstance(values, list) or not values:
            raise _err(path, f"{where}.axes.{key}", "give a non-empty list of values")
        for v in values:
            if not isinstance(v, (bool, int, float, str)):
                raise _err(path, f"{where}.axes.{key}", f"values are numbers, booleans or strings, got {v!r}")
    template = _take(entry, "label", str, None, path, where)
    if template is None:
        template = "{config}" + "".join(f"_{k.split('.')[-1]}{{{k}}}" for k in axes)
    seeds = _seeds(entry, path, where)
    sets = common_sets + _strings(entry, "set", path, where)
    runs = []
    keys = list(axes)
    for config in configs:
        for combo in itertools.product(*(axes[k] for k in keys)):
            fields = {"config": os.path.splitext(os.path.basename(config))[0]}
            fields.update({k: _value_text(v) for k, v in zip(keys, combo)})
            try:
                label = re.sub(r"\{([^{}]+)\}", lambda m: fields[m.group(1)], template)
            except KeyError as e:
                raise _err(path, f"{where}.label", f"placeholder {{{e.args[0]}}} is neither 'config' nor an axis") from None
            _check_label(label, path, f"{where}.label")
            combo_sets = tuple(f"{k}={_value_text(v)}" for k, v in zip(keys, combo))
            runs += [Run(f"{label}_s{s}", label, s, "policy", config, sets + combo_sets) for s in seeds]
    return _with_shield_off(runs, entry, path, where, eval_sets)


def load(path):
    """Reads and checks a sweep file; returns a Sweep. Raises SweepFileError naming the problem."""
    path = os.path.abspath(path)
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except FileNotFoundError:
        raise SweepFileError(f"{path}: no such sweep file") from None
    except tomllib.TOMLDecodeError as e:
        raise SweepFileError(f"{path}: not valid TOML: {e}") from None
    unknown = set(doc) - {"sweep", "train", "eval", "slurm", "runs", "grid", "evals"}
    if unknown:
        raise _err(path, "top level", f"unknown table(s) {sorted(unknown)} (known: sweep, train, eval, slurm, runs, "
                                      "grid, evals)")
    sweep_t = _take(doc, "sweep", dict, {}, path, "top level")
    train_t = _take(doc, "train", dict, {}, path, "top level")
    eval_t = _take(doc, "eval", dict, {}, path, "top level")
    slurm_t = _take(doc, "slurm", dict, {}, path, "top level")

    unknown = set(sweep_t) - {"name", "out", "curves"}
    if unknown:
        raise _err(path, "sweep", f"unknown key(s) {sorted(unknown)} (known: name, out, curves)")
    name = _take(sweep_t, "name", str, os.path.splitext(os.path.basename(path))[0], path, "sweep")
    if not LABEL_RE.match(name):
        raise _err(path, "sweep.name", f"'{name}' must be letters, digits, '_', '.' or '-'")
    out = _take(sweep_t, "out", str, f"sweeps/{name}", path, "sweep")
    out_dir = out if os.path.isabs(out) else os.path.join(REPO_ROOT, out)

    train_bridges = _take(train_t, "bridges", int, 1, path, "train")
    common_sets = _strings(train_t, "set", path, "train")
    eval_bridges = _take(eval_t, "bridges", int, 2, path, "eval")
    for where, b in (("train.bridges", train_bridges), ("eval.bridges", eval_bridges)):
        if not 1 <= b <= 8:
            raise _err(path, where, f"must be 1..8, got {b}")
    densities = _take(eval_t, "densities", list, [10, 15, 18], path, "eval")
    if not densities or not all(isinstance(d, (int, float)) and not isinstance(d, bool) and d >= 0 for d in densities):
        raise _err(path, "eval.densities", f"expected a non-empty list of densities >= 0 veh/km, got {densities!r}")
    episodes = _take(eval_t, "episodes", int, 400, path, "eval")
    if episodes < 1:
        raise _err(path, "eval.episodes", f"must be >= 1, got {episodes}")
    sumo_driver = _take(eval_t, "sumo_driver", bool, True, path, "eval")
    eval_sets = _strings(eval_t, "set", path, "eval")

    slurm = {"partition": "", "time": "", "cpus_per_task": 2, "mem": "", "max_parallel": 0, "extra": []}
    for key, value in slurm_t.items():
        if key not in slurm:
            raise _err(path, "slurm", f"unknown key '{key}' (known: {', '.join(slurm)})")
        kind = type(slurm[key])
        slurm[key] = _take(slurm_t, key, kind, slurm[key], path, "slurm")

    runs = [Run(SUMO_DRIVER_ID, SUMO_DRIVER_ID, None, "sumo_driver", "", eval_sets)] if sumo_driver else []
    for i, entry in enumerate(_take(doc, "runs", list, [], path, "top level")):
        runs += _expand_list_entry(entry, i, path, common_sets, eval_sets)
    for i, entry in enumerate(_take(doc, "grid", list, [], path, "top level")):
        runs += _expand_grid_entry(entry, i, path, common_sets, eval_sets)
    for i, entry in enumerate(_take(doc, "evals", list, [], path, "top level")):
        runs += _expand_eval_entry(entry, i, path, eval_sets)
    if not any(r.kind in ("policy", "eval") for r in runs):
        raise _err(path, "runs", "no policy to train or evaluate: add a [[runs]], [[grid]] or [[evals]] table")
    seen = {}
    for r in runs:
        if r.id in seen:
            raise _err(path, "runs", f"run id '{r.id}' comes twice: give the entries different labels")
        seen[r.id] = r
    reported = {}
    for r in runs:
        key = (r.controller, r.seed)
        if key in reported:
            raise _err(path, "runs", f"runs '{reported[key].id}' and '{r.id}' would both be reported as "
                                     f"{r.controller} seed {r.seed}: give one of them another label or report_as")
        reported[key] = r
    curves = _take(sweep_t, "curves", list, [], path, "sweep")
    if not all(isinstance(c, str) for c in curves):
        raise _err(path, "sweep.curves", f"expected a list of controller names, got {curves!r}")
    controllers = sorted({r.controller for r in runs if r.kind == "policy"})
    for c in curves:
        if c not in controllers:
            raise _err(path, "sweep.curves", f"'{c}' is no entry's label or report_as (controllers: {', '.join(controllers)})")
    if len(set(curves)) != len(curves):
        raise _err(path, "sweep.curves", f"a controller is listed twice in {list(curves)}")
    return Sweep(path, name, out_dir, train_bridges, eval_bridges, tuple(float(d) for d in densities), episodes,
                 eval_sets, slurm, tuple(runs), tuple(curves))
