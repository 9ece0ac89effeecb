"""The on-disk state of a sweep's runs: the run folder layout and each run's state.json.

<sweep>/runs/<run_id>/run.json      the run's definition (id, label, seed, kind, config, set)
<sweep>/runs/<run_id>/state.json    where the run is: queued, training, evaluating, interrupted, failed, done
<sweep>/runs/<run_id>/task.log      everything its training and evaluation printed
<sweep>/runs/<run_id>/train/        the agent's run folder (config.toml, progress.csv, checkpoints/, policy.lcp)
<sweep>/runs/<run_id>/eval/         the evaluation (eval.csv, eval.md, eval_episodes.csv)
"""
import hashlib
import json
import os
import socket
import time
import tomllib

from sweep import config_check

DONE = "done"
STATES = ("queued", "training", "evaluating", "interrupted", "failed", DONE)


def runs_dir(sweep):
    return os.path.join(sweep.out_dir, "runs")


def run_dir(sweep, run):
    return os.path.join(runs_dir(sweep), run.id)


def _write_json(path, value):
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(value, f, indent=1, sort_keys=True)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        return None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise RuntimeError(f"{path}: unreadable ({e}); delete it to start this run afresh") from None


def check_definition(sweep, run, rewrite=True):
    """Refuses a run folder made for another run, or whose training used another configuration than the
    entry's config file and overrides resolve to now. Returns None without a run.json, "same" when it holds the
    entry's definition, "reworded" for a trained run whose entry now names its configuration otherwise (other
    overrides that resolve to what it trained with): it keeps its folder, and (with rewrite) its run.json takes
    the new definition. An evaluation-only run whose policy file changed since its evaluation is refused too."""
    d = run_dir(sweep, run)
    path = os.path.join(d, "run.json")
    existing = _read_json(path)
    if existing is None:
        return None
    trained_config = os.path.join(d, "train", "config.toml")
    trained = run.kind == "policy" and os.path.isfile(trained_config)
    if trained:
        config_check.check(run, trained_config)
    if run.kind == "eval":
        _check_evaluated_policy(sweep, run)
    if existing != run.definition():
        same_run = all(existing.get(k) == v for k, v in run.definition().items() if k not in ("config", "set"))
        if not (trained and same_run):
            raise RuntimeError(
                f"{path} was made for another definition of run '{run.id}':\n  on disk: {json.dumps(existing)}\n"
                f"  in {sweep.path}: {json.dumps(run.definition())}\n"
                f"give the changed entry another label, or delete {d} to "
                f"{'evaluate' if run.kind == 'eval' else 'train'} it again")
        if rewrite:
            _write_json(path, run.definition())  # what it trained with, as the entry names it now
        return "reworded"
    return "same"


def is_trained(sweep, run):
    """Whether a training run has its policy: done, or trained and evaluating (or stopped in its evaluation)."""
    st = read_state(sweep, run)
    return st.get("state") == DONE or bool(st.get("trained"))


def evaluated_policy(sweep, run):
    """Kind "eval": the policy file it evaluates (the source run's train/policy.lcp, or its file)."""
    if run.source:
        return os.path.join(run_dir(sweep, sweep.run(run.source)), "train", "policy.lcp")
    return run.policy_path()


def _check_evaluated_policy(sweep, run):
    """Refuses an evaluation-only run whose policy file changed since it was evaluated (the SHA-256 its
    state.json records): its rows would stand for a policy they do not come from."""
    recorded = read_state(sweep, run).get("policy_sha256")
    path = evaluated_policy(sweep, run)
    if not recorded or not os.path.isfile(path):
        return
    with open(path, "rb") as f:
        now = hashlib.sha256(f.read()).hexdigest()
    if now != recorded:
        raise RuntimeError(f"run '{run.id}' evaluated another policy than {path} holds now (SHA-256 {recorded[:12]}... "
                           f"then, {now[:12]}... now): delete {run_dir(sweep, run)} to evaluate it again")


def prepare_run(sweep, run):
    """Creates the run folder and its run.json; refuses a folder that holds another definition."""
    d = run_dir(sweep, run)
    if check_definition(sweep, run) is None:
        os.makedirs(d, exist_ok=True)
        _write_json(os.path.join(d, "run.json"), run.definition())
    return d


def read_state(sweep, run):
    """The run's state.json as a dict ({} before the run first started)."""
    return _read_json(os.path.join(run_dir(sweep, run), "state.json")) or {}


def write_state(sweep, run, state, **fields):
    """Sets the run's state (and any fields), keeping the others; stamps host, pid and time."""
    if state not in STATES:
        raise ValueError(state)
    current = read_state(sweep, run)
    current.update(fields)
    current["state"] = state
    current["updated_unix"] = round(time.time(), 1)
    _write_json(os.path.join(run_dir(sweep, run), "state.json"), current)
    return current


def this_host():
    return socket.gethostname().split(".")[0]


def pid_alive(pid):
    try:
        os.kill(int(pid), 0)
    except (ProcessLookupError, ValueError, TypeError):
        return False
    except PermissionError:
        return True
    return True


def training_progress(sweep, run):
    """(step, total_steps, sps) of the run's training from its progress.csv, or None before the first row."""
    train = os.path.join(run_dir(sweep, run), "train")
    try:
        with open(os.path.join(train, "progress.csv"), "rb") as f:
            f.seek(0, os.SEEK_END)
            f.seek(max(0, f.tell() - 4096))
            lines = f.read().decode(errors="replace").strip().splitlines()
        with open(os.path.join(train, "progress.csv")) as f:
            header = f.readline().strip().split(",")
        last = dict(zip(header, lines[-1].split(",")))
        step = int(float(last["global_step"]))
        sps = float(last.get("charts/SPS", "nan"))
    except (OSError, KeyError, ValueError, IndexError):
        return None
    total = None
    try:
        with open(os.path.join(train, "config.toml"), "rb") as f:
            total = tomllib.load(f).get("train", {}).get("total_steps")
    except (OSError, tomllib.TOMLDecodeError):
        pass
    return step, total, sps
