"""One run of a sweep, start to end: train (or resume from the checkpoint), then evaluate.

The same task runs under `sweep.sh run --local N` and as a Slurm array task. It is safe to start again at
any point: a finished run is skipped, a trained one goes straight to its evaluation, an interrupted
training resumes from train/checkpoints/latest.ckpt (the replay buffer included), an interrupted
evaluation starts over. A lock on the run folder keeps two tasks off the same run. An evaluation-only run
(kind "eval") evaluates a policy file, or the policy another run of the sweep trained (which has to be
trained first: the task fails, naming it, otherwise), and records the policy's SHA-256 in its state.

SIGINT or SIGTERM: the training saves a checkpoint and the task exits with 130 (state "interrupted").
"""
import fcntl
import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time

from sweep import run_state
from sweep.sweep_file import REPO_ROOT

EXIT_INTERRUPTED = 130
EXIT_BUSY = 75  # another task holds the run
TASK_MODULE = "sweep.sweep"  # a task is `python3 -m sweep.sweep task SWEEP_FILE RUN_ID` (command())


def command(python, sweep_path, run_id):
    """The command line of the task of one run, under the interpreter `python` (run it with environment())."""
    return [python, "-m", TASK_MODULE, "task", sweep_path, run_id]


def environment(env):
    """env with the repository root first on PYTHONPATH, where a task's interpreter finds this package."""
    paths = [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p and p != REPO_ROOT]
    return dict(env, PYTHONPATH=os.pathsep.join([REPO_ROOT] + paths))


class Task:
    def __init__(self, sweep, run):
        self.sweep, self.run = sweep, run
        self.dir = run_state.prepare_run(sweep, run)
        self.log_path = os.path.join(self.dir, "task.log")
        self.child = None       # the running train.sh / eval.sh
        self.stopping = False   # a stop signal arrived

    def say(self, message):
        """One line to stdout and to task.log."""
        line = f"[{time.strftime('%Y-%m-%d %H:%M:%S')}] [sweep {self.run.id}] {message}"
        print(line, flush=True)
        with open(self.log_path, "a") as f:
            f.write(line + "\n")

    def on_signal(self, signum, _frame):
        self.stopping = True
        if self.child and self.child.poll() is None:
            # train.sh / eval.sh forward it to the agent (which checkpoints) and stop their stacks.
            os.kill(self.child.pid, signal.SIGINT)

    def call(self, cmd):
        """Runs cmd with its output in task.log; returns its exit code."""
        self.say("$ " + " ".join(cmd))
        env = dict(os.environ)
        env.setdefault("SUMO_HOME", "/usr/share/sumo")

        def child_signals():
            # A background job of a non-interactive shell starts with SIGINT ignored, and a shell cannot trap
            # a signal ignored on entry: give the scripts the default dispositions back.
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)

        with open(self.log_path, "a") as log:
            self.child = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                          cwd=REPO_ROOT, env=env, preexec_fn=child_signals)
            while True:
                try:
                    code = self.child.wait()
                    break
                except InterruptedError:
                    continue
        self.child = None
        return code

    def last_error(self):
        """The last error-looking line of task.log, for the failed state's reason."""
        try:
            with open(self.log_path, errors="replace") as f:
                lines = f.read().splitlines()[-400:]
        except OSError:
            return ""
        for line in reversed(lines):
            low = line.lower()
            if "[sweep " in line:
                continue
            if "error" in low or "failed" in low or "cannot" in low or "no such" in low:
                return line.strip()[:300]
        return lines[-1].strip()[:300] if lines else ""

    def train(self, state):
        """Trains or resumes; returns the exit code."""
        train_dir = os.path.join(self.dir, "train")
        script = os.path.join(REPO_ROOT, "launch_scripts", "train.sh")
        bridges = ["--bridges", str(self.sweep.train_bridges)]
        if os.path.isfile(os.path.join(train_dir, "checkpoints", "latest.ckpt")):
            self.say(f"resuming the training from {train_dir}/checkpoints/latest.ckpt")
            return self.call([script, *bridges, "--resume", train_dir])
        if os.path.isdir(train_dir):
            # Stopped before its first checkpoint: nothing in it can be continued.
            self.say(f"{train_dir} holds no checkpoint: starting the training again")
            shutil.rmtree(train_dir)
        cmd = [script, *bridges, "--config", self.run.config_path(), "--seed", str(self.run.seed), "--runs-dir", self.dir,
               "--run-name", "train"]
        for s in self.run.sets:
            cmd += ["--set", s]
        return self.call(cmd)

    def eval_inputs(self):
        """Kind "eval": (policy file, config file) it evaluates; RuntimeError naming what is missing."""
        run = self.run
        if not run.source:
            policy, config = run.policy_path(), run.config_path()
        else:
            source = self.sweep.run(run.source)
            train_dir = os.path.join(run_state.run_dir(self.sweep, source), "train")
            policy, config = os.path.join(train_dir, "policy.lcp"), os.path.join(train_dir, "config.toml")
            if not run_state.is_trained(self.sweep, source):
                raise RuntimeError(f"run {source.id} has not trained its policy yet (evaluate after it)")
        for what, path in (("policy file", policy), ("config file", config)):
            if not os.path.isfile(path):
                raise RuntimeError(f"the {what} {path} is missing")
        return policy, config

    def evaluate(self, inputs=None):
        """Evaluates the trained policy, SUMO's driver or (kind "eval") inputs = (policy, config) into eval/;
        returns the exit code."""
        eval_dir = os.path.join(self.dir, "eval")
        if os.path.isdir(eval_dir):
            shutil.rmtree(eval_dir)  # an evaluation cut short starts over
        sweep = self.sweep
        cmd = [os.path.join(REPO_ROOT, "launch_scripts", "eval.sh"), "--bridges", str(sweep.eval_bridges),
               "--out", eval_dir, "--episodes", str(sweep.eval_episodes),
               "--densities", ",".join(f"{d:g}" for d in sweep.eval_densities)]
        sets = sweep.eval_sets
        if self.run.kind == "sumo_driver":
            cmd += ["--sumo-driver-only"]
        elif self.run.kind == "eval":
            policy, config = inputs
            cmd += ["--no-sumo-driver", "--policy", f"{self.run.label}={policy}", "--config", config]
            sets = self.run.sets  # the sweep's [eval] set, then the entry's
        else:
            train_dir = os.path.join(self.dir, "train")
            # The run's own [env] settings hold in its evaluation too.
            cmd += ["--no-sumo-driver", "--policy", f"{self.run.label}={train_dir}/policy.lcp",
                    "--config", os.path.join(train_dir, "config.toml")]
        for s in sets:
            cmd += ["--set", s]
        return self.call(cmd)

    def execute(self):
        """Runs the task to its end; returns the exit code (0 done, 130 interrupted, 75 busy, 1 failed)."""
        lock = open(os.path.join(self.dir, "lock"), "w")
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            state = run_state.read_state(self.sweep, self.run)
            self.say(f"another task is running this run (host {state.get('host')}, pid {state.get('pid')}): skipped")
            return EXIT_BUSY
        state = run_state.read_state(self.sweep, self.run)
        if state.get("state") == run_state.DONE:
            self.say("done already: skipped")
            return 0
        signal.signal(signal.SIGINT, self.on_signal)
        signal.signal(signal.SIGTERM, self.on_signal)
        job = os.environ.get("SLURM_JOB_ID", "")
        if os.environ.get("SLURM_ARRAY_JOB_ID"):
            job = f"{os.environ['SLURM_ARRAY_JOB_ID']}_{os.environ.get('SLURM_ARRAY_TASK_ID', '')} (job {job})"
        common = {"host": run_state.this_host(), "pid": os.getpid(), "slurm_job": job,
                  "attempts": int(state.get("attempts", 0)) + 1, "reason": ""}
        inputs = None  # kind "eval": (policy, config) it evaluates
        if self.run.kind == "policy" and not state.get("trained"):
            state = run_state.write_state(self.sweep, self.run, "training", **common)
            start = time.time()
            code = self.train(state)
            train_s = float(state.get("train_s", 0.0)) + time.time() - start
            if self.stopping or code == EXIT_INTERRUPTED:
                run_state.write_state(self.sweep, self.run, "interrupted", train_s=round(train_s, 1),
                                      reason="stopped during training (resumes from its checkpoint)")
                self.say("training interrupted; the next run resumes it from its checkpoint")
                return EXIT_INTERRUPTED
            if code != 0:
                reason = f"training exited with {code}: {self.last_error()}"
                run_state.write_state(self.sweep, self.run, "failed", train_s=round(train_s, 1), reason=reason)
                self.say(f"failed: {reason} (see {self.log_path})")
                return 1
            state = run_state.write_state(self.sweep, self.run, "evaluating", trained=True, train_s=round(train_s, 1))
        elif self.run.kind == "eval":
            try:
                inputs = self.eval_inputs()
            except RuntimeError as e:
                run_state.write_state(self.sweep, self.run, "failed", **dict(common, reason=str(e)))
                self.say(f"failed: {e}")
                return 1
            with open(inputs[0], "rb") as f:
                digest = hashlib.sha256(f.read()).hexdigest()
            state = run_state.write_state(self.sweep, self.run, "evaluating", policy_sha256=digest, **common)
        else:
            state = run_state.write_state(self.sweep, self.run, "evaluating", **common)
        start = time.time()
        code = self.evaluate(inputs)
        eval_s = round(time.time() - start, 1)
        if self.stopping or code == EXIT_INTERRUPTED:
            run_state.write_state(self.sweep, self.run, "interrupted", reason="stopped during evaluation (runs again)")
            self.say("evaluation interrupted; the next run evaluates again")
            return EXIT_INTERRUPTED
        if code != 0 or not os.path.isfile(os.path.join(self.dir, "eval", "eval.csv")):
            reason = f"evaluation exited with {code}: {self.last_error()}"
            run_state.write_state(self.sweep, self.run, "failed", reason=reason)
            self.say(f"failed: {reason} (see {self.log_path})")
            return 1
        run_state.write_state(self.sweep, self.run, run_state.DONE, eval_s=eval_s, reason="")
        trained = f"training {state.get('train_s', 0) / 60:.1f} min, " if self.run.kind == "policy" else ""
        self.say(f"done ({trained}evaluation {eval_s / 60:.1f} min)")
        return 0


def main(sweep, run_id):
    """Entry point of `sweep.sh task SWEEP_FILE RUN_ID` (command())."""
    try:
        return Task(sweep, sweep.run(run_id)).execute()
    except RuntimeError as e:
        print(f"sweep: {e}", file=sys.stderr)
        return 1
