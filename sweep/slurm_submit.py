"""`sweep.sh run --slurm`: the sweep's unfinished runs as one Slurm job array, one task per run.

Each array task runs run_task.py for its run on its node (its own SUMO + bridge stacks there) and writes
into the sweep folder, which must be on a file system every node sees, with the repository and its
build/. Tasks are submitted with --requeue (Slurm requeues them when preempted or when their node
fails); with a --time limit, Slurm signals the batch script --signal-lead-s before the limit, the
training saves a checkpoint, and the task requeues itself. Either way the task continues from its
checkpoint. Evaluations of another run's policy whose run has not trained yet go into a second job array
that starts after the tasks that train those runs have ended (--dependency=afterany).
"""
import os
import shlex
import shutil
import subprocess
import time

from sweep import run_state, run_task
from sweep.sweep_file import REPO_ROOT


def slurm_tasks_in_queue(job_name):
    """{"<array job>_<index>": state} of the sweep's tasks Slurm still holds; None without squeue."""
    if not shutil.which("squeue"):
        return None
    try:
        out = subprocess.run(["squeue", "-h", "-r", "-n", job_name, "-o", "%i|%T"], capture_output=True,
                             text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if out.returncode != 0:
        return None
    tasks = {}
    for line in out.stdout.split():
        if "|" in line:
            job, state = line.split("|", 1)
            tasks[job] = state
    return tasks


def job_name(sweep):
    return f"lc-{sweep.name}"


def batch_script(sweep, runs_file, options, dependency=""):
    """The sbatch script for the runs listed in runs_file (one run id per line; array index = line - 1);
    dependency: an sbatch --dependency value ("" for none)."""
    with open(runs_file) as f:
        n = sum(1 for line in f if line.strip())
    array = f"0-{n - 1}" + (f"%{options['max_parallel']}" if options["max_parallel"] else "")
    logs = os.path.join(sweep.out_dir, "slurm", "logs")
    lines = ["#!/bin/bash",
             f"#SBATCH --job-name={job_name(sweep)}",
             f"#SBATCH --array={array}",
             f"#SBATCH --cpus-per-task={options['cpus_per_task']}",
             "#SBATCH --requeue",
             "#SBATCH --open-mode=append",
             f"#SBATCH --output={logs}/%A_%a.out"]
    if dependency:
        lines.append(f"#SBATCH --dependency={dependency}")
    if options["time"]:
        lines.append(f"#SBATCH --time={options['time']}")
        lines.append(f"#SBATCH --signal=B:USR1@{options['signal_lead_s']}")
    if options["partition"]:
        lines.append(f"#SBATCH --partition={options['partition']}")
    if options["mem"]:
        lines.append(f"#SBATCH --mem={options['mem']}")
    for extra in options["extra"]:
        lines.append(f"#SBATCH {extra}")
    q = shlex.quote
    lines += [
        f"# One run of sweep '{sweep.name}' per array task: SUMO + bridge stacks on this node, training (resumed",
        "# from its checkpoint after a requeue), then evaluation. Written by `launch_scripts/sweep.sh run --slurm`.",
        "set -u",
        f"run_id=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {q(runs_file)})",
        "export SUMO_HOME=\"${SUMO_HOME:-/usr/share/sumo}\"",
        f"export LC_BUILD_DIR=\"${{LC_BUILD_DIR:-{REPO_ROOT}/build}}\"",
        f"export PYTHONPATH={q(REPO_ROOT)}\"${{PYTHONPATH:+:$PYTHONPATH}}\"  # where python finds the sweep package",
        "echo \"[slurm] task ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID} (job ${SLURM_JOB_ID}) on $(hostname -s),"
        " restart ${SLURM_RESTART_COUNT:-0}: run $run_id\"",
        "requeue=0",
        " ".join(map(q, run_task.command(options["python"], sweep.path, "")[:-1])) + ' "$run_id" &',  # its line's run
        "task=$!",
        "# USR1: the time limit is near. TERM: cancelled, requeued or preempted. The task checkpoints on both.",
        "trap 'requeue=1; kill -TERM $task 2>/dev/null' USR1",
        "trap 'kill -TERM $task 2>/dev/null' TERM",
        "status=0",
        "wait $task || status=$?",
        "while kill -0 $task 2>/dev/null; do status=0; wait $task || status=$?; done",
        "if [ $requeue = 1 ] && [ $status = 130 ]; then",
        "  echo \"[slurm] time limit near: checkpoint saved, requeueing ${SLURM_JOB_ID}\"",
        "  scontrol requeue \"$SLURM_JOB_ID\"",
        "fi",
        "echo \"[slurm] run $run_id: task exit $status\"",
        "exit $status",
        ""]
    return "\n".join(lines)


def submit(sweep, options, dry_run=False):
    """Submits the runs that are neither done nor held by Slurm already; returns the exit code."""
    for r in sweep.runs:
        run_state.prepare_run(sweep, r)
    if not dry_run:
        for binary in ("agent", "traci_bridge", "rollout"):
            path = os.path.join(os.environ.get("LC_BUILD_DIR", os.path.join(REPO_ROOT, "build")), "bin", binary)
            if not os.access(path, os.X_OK):
                print(f"sweep: {path} is missing: build first (launch_scripts/build.sh), so that the tasks do not "
                      "all build it at once on their nodes")
                return 1
        if not shutil.which("sbatch"):
            print("sweep: sbatch not found: no Slurm client here (Debian: apt-get install slurm-client; or "
                  "sweep/slurm/local_cluster.sh start for a single-node cluster on this machine)")
            return 1
    queued = slurm_tasks_in_queue(job_name(sweep)) or {}
    todo, held = [], []
    for r in sweep.runs:
        st = run_state.read_state(sweep, r)
        if st.get("state") == run_state.DONE:
            continue
        if st.get("slurm_task") in queued:
            held.append(r.id)
            continue
        todo.append(r)
    todo = [r for r in todo if r.kind == "policy"] + [r for r in todo if r.kind != "policy"]
    if held:
        print(f"sweep: {len(held)} runs are in Slurm's queue already: {', '.join(held)}")
    if not todo:
        print(f"sweep: nothing to submit ({len(sweep.runs)} runs: done or queued)")
        return 0
    first, later = split_by_dependency(sweep, todo)
    stamp = time.strftime("%Y%m%d_%H%M%S")
    job = None
    if first:
        job = submit_array(sweep, first, options, dry_run, stamp)
        if job is None:
            return 1
    if later:
        # The trainings they wait for: in the array just submitted, or held in Slurm's queue already.
        jobs = {job} if job and any(r.source in {f.id for f in first} for r in later) else set()
        for r in later:
            task = run_state.read_state(sweep, sweep.run(r.source)).get("slurm_task", "")
            if r.source in held and task:
                jobs.add(task.split("_")[0])
        dependency = "afterany:" + ":".join(sorted(jobs)) if jobs else ""
        if dry_run and first:
            dependency = "afterany:<the job array above>"
        if submit_array(sweep, later, options, dry_run, stamp + "_evals", dependency) is None:
            return 1
    return 0


def split_by_dependency(sweep, todo):
    """(runs that can start now, evaluations of a policy whose run has not trained yet)."""
    later = [r for r in todo if r.source and not run_state.is_trained(sweep, sweep.run(r.source))]
    return [r for r in todo if r not in later], later


def submit_array(sweep, todo, options, dry_run, stamp, dependency=""):
    """Writes and submits one job array of these runs (with an sbatch --dependency); returns its job id
    ("" for a dry run), None when sbatch refused it."""
    slurm_dir = os.path.join(sweep.out_dir, "slurm")
    os.makedirs(os.path.join(slurm_dir, "logs"), exist_ok=True)
    runs_file = os.path.join(slurm_dir, f"array_{stamp}.runs")
    with open(runs_file, "w") as f:
        f.write("".join(r.id + "\n" for r in todo))
    script = batch_script(sweep, runs_file, options, dependency)
    script_path = os.path.join(slurm_dir, f"array_{stamp}.sbatch")
    with open(script_path, "w") as f:
        f.write(script)
    if dry_run:
        print(script, end="")
        print(f"# dry run: not submitted ({len(todo)} tasks; script kept in {script_path})")
        return ""
    submitted_unix = time.time()
    out = subprocess.run(["sbatch", "--parsable", script_path], capture_output=True, text=True, cwd=REPO_ROOT)
    if out.returncode != 0:
        print(f"sweep: sbatch refused the job array: {out.stderr.strip() or out.stdout.strip()}")
        return None
    job = out.stdout.strip().split(";")[0]
    for i, r in enumerate(todo):
        st = run_state.read_state(sweep, r)
        if float(st.get("updated_unix", 0)) >= submitted_unix:  # its task started already: keep what it wrote
            run_state.write_state(sweep, r, st["state"], slurm_task=f"{job}_{i}")
        else:
            run_state.write_state(sweep, r, "queued", slurm_task=f"{job}_{i}")
    with open(os.path.join(slurm_dir, "submissions.log"), "a") as f:
        f.write(f"{stamp} job {job}: {len(todo)} tasks, {script_path}"
                + (f", --dependency={dependency}" if dependency else "") + "\n")
    after = f", after {dependency.split(':', 1)[1]}" if dependency else ""
    print(f"sweep: submitted job array {job} ({len(todo)} tasks{after}: {', '.join(r.id for r in todo)}); "
          f"logs in {slurm_dir}/logs; follow with: launch_scripts/sweep.sh status {sweep.path}")
    return job
