"""Whether a run folder was trained with the configuration its sweep entry gives today.

A run's definition (run.json) names its config file, not what the file says, so an edited config file would
otherwise pass unnoticed: a finished run would stand in the tables for a configuration it never trained. The
check resolves the entry as the trainer would (`agent print-config --config C --set ... --set train.seed=N`)
and compares every key with the run's own train/config.toml, as the agent reads that file now (so that a value
an older agent wrote in a form the agent still reads, such as eval.longitudinal_shield = false for "policy",
counts as what it means). A key the run's file lacks (added to the agent after the run trained) must be at its
default, which by the project's rule keeps the earlier behaviour.
"""
import os
import subprocess
import tomllib

from sweep.sweep_file import REPO_ROOT


def agent_binary():
    """The agent program the sweep trains with ($LC_BUILD_DIR or build/, as launch_scripts/ use)."""
    return os.path.join(os.environ.get("LC_BUILD_DIR", os.path.join(REPO_ROOT, "build")), "bin", "agent")


def _print_config(args):
    """The config `agent print-config ARGS` prints, parsed; RuntimeError naming the command otherwise."""
    binary = agent_binary()
    if not os.access(binary, os.X_OK):
        raise RuntimeError(f"{binary} not found: build the programs first (launch_scripts/build.sh)")
    cmd = [binary, "print-config", *args]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {done.stderr.strip() or done.stdout.strip()}")
    return tomllib.loads(done.stdout)


def flatten(doc):
    """{"section.key": value} of a config document's two levels."""
    return {f"{section}.{key}": value for section, table in doc.items() if isinstance(table, dict)
            for key, value in table.items()}


def differences(expected, recorded, defaults):
    """[(key, expected value, recorded value or None)] where the run's file disagrees with the expected
    config; all three are flat {"section.key": value}. A key absent from the run's file counts only when the
    expected value is not the default."""
    found = []
    for key, value in expected.items():
        if key in recorded:
            if recorded[key] != value:
                found.append((key, value, recorded[key]))
        elif defaults.get(key) != value:
            found.append((key, value, None))
    return found


def key_aliases():
    """{old "section.key": new "section.key"} of the keys the agent reads under an older name (`agent print-config
    --aliases`); {} from an agent without them."""
    try:
        return dict(_print_config(["--aliases"]).get("aliases", {}))
    except RuntimeError:
        return {}


def as_read_now(train_config_path, recorded):
    """The run file's keys (flat, a key that moved to another table under its name today) with the values the agent
    reads from it now; the file's own values where the agent cannot read the file (a key it no longer knows: the
    comparison then names that key)."""
    try:
        read = flatten(_print_config(["--config", train_config_path]))
    except RuntimeError:
        return recorded
    renamed = key_aliases()
    now = {}
    for key, value in recorded.items():
        key = renamed.get(key, key)
        now[key] = read.get(key, value)
    return now


def check(run, train_config_path):
    """Raises RuntimeError listing every key where train_config_path disagrees with what `run` resolves to."""
    try:
        with open(train_config_path, "rb") as f:
            recorded = flatten(tomllib.load(f))
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise RuntimeError(f"{train_config_path}: cannot read the run's config: {e}") from None
    recorded = as_read_now(train_config_path, recorded)
    args = ["--config", run.config_path()]
    for s in (*run.sets, f"train.seed={run.seed}"):
        args += ["--set", s]
    expected = flatten(_print_config(args))
    defaults = flatten(_print_config(["--algorithm", str(expected.get("agent.algorithm", "pasac_pidlag"))]))
    found = differences(expected, recorded, defaults)
    if found:
        lines = [f"  {key}: {value!r} now, {'absent (trained before the key existed)' if was is None else repr(was)}"
                 f" in the run" for key, value, was in found]
        raise RuntimeError(
            f"run '{run.id}' was trained with another configuration than {run.config} and its overrides give "
            f"now ({train_config_path}):\n" + "\n".join(lines) +
            "\ngive the entry the overrides it trained with, or another label for the new configuration "
            "(sweep/README.md, \"Changing a configuration\")")
