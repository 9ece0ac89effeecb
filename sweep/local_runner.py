"""`sweep.sh run --local N`: the sweep's unfinished runs on this machine, N at a time.

Each run is a task (run_task.py) in a session of its own, with its own SUMO + bridge stacks on free
ports. Ctrl-C (or SIGTERM) stops starting runs and passes SIGINT to the running ones: their trainings
save a checkpoint and the next `run` resumes them. Finished runs are never run again. An evaluation of
another run's policy (a shield-off counterfactual) starts once that run has trained; when that run fails,
it is left for the next `run`.
"""
import os
import signal
import subprocess
import sys
import time

from sweep import run_state, run_task


def unfinished_runs(sweep):
    """The runs whose state is not done: started ones first (they hold a checkpoint), then the others in the
    sweep file's order, SUMO's driver last (it needs no training)."""
    states = {r.id: run_state.read_state(sweep, r).get("state") for r in sweep.runs}
    todo = [r for r in sweep.runs if states[r.id] != run_state.DONE]
    started = [r for r in todo if r.kind == "policy" and states[r.id]]
    fresh = [r for r in todo if r.kind == "policy" and not states[r.id]]
    return started + fresh + [r for r in todo if r.kind != "policy"]


def readiness(sweep, run, waiting_ids):
    """Whether a run can start now: "ready", "wait" (its policy's run is still queued or running:
    waiting_ids) or "blocked" (that run is neither trained nor going to be in this pass)."""
    if not run.source or run_state.is_trained(sweep, sweep.run(run.source)):
        return "ready"
    return "wait" if run.source in waiting_ids else "blocked"


def say(message):
    print(f"[{time.strftime('%Y-%m-%d %H:%M:%S')}] [sweep] {message}", flush=True)


def run_local(sweep, parallel):
    """Runs the unfinished runs, `parallel` at a time; returns 0 when all are done, 130 when stopped, 1 on failures."""
    for r in sweep.runs:  # a changed definition stops the sweep before anything starts; folders come with each task
        run_state.check_definition(sweep, r)
    todo = unfinished_runs(sweep)
    finished = len(sweep.runs) - len(todo)
    say(f"{sweep.name}: {len(sweep.runs)} runs, {finished} done already, {len(todo)} to run, {parallel} at a time "
        f"(folder {sweep.out_dir})")
    running = {}  # pid -> (Popen, Run, start time)
    failed, interrupted = [], []
    stop = {"requested": False}

    def on_signal(signum, _frame):
        if not stop["requested"]:
            say(f"{signal.Signals(signum).name}: stopping; the running trainings save a checkpoint")
        stop["requested"] = True
        for proc, _run, _t in running.values():
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGINT)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    queue = list(todo)
    blocked = []
    while queue or running:
        while queue and len(running) < parallel and not stop["requested"]:
            waiting_ids = {r.id for r in queue} | {r.id for _p, r, _t in running.values()}
            ready = [r for r in queue if readiness(sweep, r, waiting_ids) == "ready"]
            for r in [r for r in queue if readiness(sweep, r, waiting_ids) == "blocked"]:
                queue.remove(r)
                blocked.append(r.id)
                say(f"{r.id} not started: run {r.source}, whose policy it evaluates, did not train")
            if not ready:
                break  # the rest waits for a training under way
            run = ready[0]
            queue.remove(run)
            proc = subprocess.Popen(run_task.command(sys.executable, sweep.path, run.id), start_new_session=True,
                                    stdin=subprocess.DEVNULL, env=run_task.environment(os.environ))
            running[proc.pid] = (proc, run, time.time())
            say(f"started {run.id} (log {os.path.join(run_state.run_dir(sweep, run), 'task.log')})")
        if stop["requested"]:
            queue = []
        for pid, (proc, run, started) in list(running.items()):
            code = proc.poll()
            if code is None:
                continue
            del running[pid]
            minutes = (time.time() - started) / 60
            if code == 0:
                say(f"{run.id} done after {minutes:.1f} min")
            elif code == 75:
                say(f"{run.id} is being run by another sweep process: left to it")
            elif code == 130:
                interrupted.append(run.id)
                say(f"{run.id} interrupted after {minutes:.1f} min (resumes on the next run)")
            else:
                failed.append(run.id)
                reason = run_state.read_state(sweep, run).get("reason", "")
                say(f"{run.id} failed after {minutes:.1f} min (exit {code}): {reason}")
        time.sleep(0.5)
    left = len(unfinished_runs(sweep))
    say(f"{len(sweep.runs) - left} of {len(sweep.runs)} runs done"
        + (f"; failed: {', '.join(failed)}" if failed else "")
        + (f"; interrupted: {', '.join(interrupted)}" if interrupted else "")
        + (f"; not started (their policy's run did not train): {', '.join(blocked)}" if blocked else "")
        + ("; continue with the same command" if left else ""))
    if stop["requested"] or interrupted:
        return 130
    return 1 if failed or blocked else 0
