"""`sweep.sh status`: one line per run: pending, running (step, SPS), done, interrupted or failed (why)."""
import time

from sweep import run_state
from sweep.slurm_submit import job_name, slurm_tasks_in_queue


def _progress_text(sweep, run):
    p = run_state.training_progress(sweep, run)
    if not p:
        return ""
    step, total, sps = p
    if total:
        return f"step {step:,}/{total:,} ({100 * step / total:.0f} %), {sps:.0f} SPS"
    return f"step {step:,}, {sps:.0f} SPS"


def describe(sweep, run, queue):
    """(state word, detail) for one run; queue: Slurm's tasks of the sweep, or None without Slurm."""
    st = run_state.read_state(sweep, run)
    state = st.get("state", "")
    task = st.get("slurm_task", "")
    in_queue = queue.get(task) if (queue is not None and task) else None
    progress = _progress_text(sweep, run)
    if state == run_state.DONE:
        if run.kind != "policy":
            return "done", f"evaluation only, {st.get('eval_s', 0) / 60:.1f} min"
        return "done", f"training {st.get('train_s', 0) / 60:.1f} min, evaluation {st.get('eval_s', 0) / 60:.1f} min"
    if not state:
        if run.source and not run_state.is_trained(sweep, sweep.run(run.source)):
            return "pending", f"not started; evaluates the policy of {run.source} once that has trained"
        return "pending", "not started"
    if in_queue == "PENDING":
        return "pending", f"slurm task {task} waiting for a node" + (f"; at {progress}" if progress else "")
    if state in ("training", "evaluating"):
        alive = None
        if st.get("host") == run_state.this_host() and not st.get("slurm_job"):
            alive = run_state.pid_alive(st.get("pid"))
        elif queue is not None and task:
            alive = in_queue in ("RUNNING", "COMPLETING", "CONFIGURING")
        what = progress if state == "training" else "evaluating"
        where = f"host {st.get('host')}" + (f", slurm {task}" if task else f", pid {st.get('pid')}")
        if alive is None:
            age_min = (time.time() - float(st.get("updated_unix", 0))) / 60
            return "running?", f"{what} ({where}; state written {age_min:.0f} min ago, cannot check the process)"
        if alive:
            return "running", f"{what} ({where})"
        return "interrupted", f"its process is gone ({where})" + (f"; at {progress}" if progress else "") + \
            "; resumes on the next run"
    if state == "queued":
        if in_queue:
            return "running", f"slurm task {task} {in_queue.lower()}, starting"
        if queue is None:
            return "queued", f"slurm task {task} (no squeue here to check)"
        return "interrupted", f"slurm task {task} left the queue before it started; resumes on the next run"
    if state == "interrupted":
        return "interrupted", st.get("reason", "") + (f"; at {progress}" if progress else "")
    return state, st.get("reason", "")


def print_status(sweep):
    """Prints the table; returns 0 when every run is done, else 3."""
    queue = slurm_tasks_in_queue(job_name(sweep))
    rows = [(r.id + (f" (as {r.controller})" if r.report_as else ""), *describe(sweep, r, queue)) for r in sweep.runs]
    width = max(len(r[0]) for r in rows)
    counts = {}
    for run_id, state, detail in rows:
        counts[state] = counts.get(state, 0) + 1
        print(f"{run_id:<{width}}  {state:<11}  {detail}")
    print(f"{sweep.name}: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())) + f" (folder {sweep.out_dir})")
    return 0 if counts.get("done", 0) == len(rows) else 3
