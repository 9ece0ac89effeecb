"""collect --policies: every evaluated run's exported actor copied out as <controller>_s<seed>.lcp, and the older
copies a renamed controller left behind. Standard library only.
"""
import os
import re

from sweep.runs import CollectError
from sweep.sweep_file import POLICY_MAGIC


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
