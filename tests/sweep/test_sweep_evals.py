"""Evaluation-only runs of a sweep file (sweep/sweep_file.py): `shield_off = true` on a trained entry and
[[evals]] entries of policy files; how run, status, list, check and Slurm's submission treat them. No SUMO:
the runs that would evaluate are checked up to the evaluation's command."""
import contextlib
import hashlib
import io
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

from sweep import local_runner, run_state, run_status, slurm_submit, sweep_file

SHIELD_OFF = 'eval.longitudinal_shield="off"'


class EvalsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="sweep_evals_test_")
        self.addCleanup(shutil.rmtree, self.tmp)
        self.config = os.path.join(self.tmp, "base.toml")
        self.write(self.config, '[agent]\nalgorithm = "pasac_pidlag"\n')
        for seed in (1, 2):
            self.write(os.path.join(self.tmp, f"rec_s{seed}.lcp"), f"LCPOLICY policy {seed}")
            self.write(os.path.join(self.tmp, f"rec_s{seed}.toml"), "[env]\n")
        self.path = os.path.join(self.tmp, "s.toml")

    def write(self, path, text):
        with open(path, "w") as f:
            f.write(text)

    def sweep(self, body, eval_set="[]"):
        self.write(self.path, f'[sweep]\nname = "t"\nout = "{self.tmp}/out"\n[eval]\nsumo_driver = false\n'
                              f'set = {eval_set}\n' + body)
        return sweep_file.load(self.path)

    def trained_entry(self, label="rec", seeds=(1, 2), extra=""):
        return f'[[runs]]\nlabel = "{label}"\nconfig = "{self.config}"\nseeds = {list(seeds)}\n{extra}'

    def evals_entry(self, label="rec", seeds=(1, 2), extra="", policy=None, config=None):
        policy = policy or f"{self.tmp}/rec_s{{seed}}.lcp"
        config = config or f"{self.tmp}/rec_s{{seed}}.toml"
        return (f'[[evals]]\nlabel = "{label}"\npolicy = "{policy}"\nconfig = "{config}"\nseeds = {list(seeds)}\n'
                + extra)

    def assert_refused(self, body, *fragments):
        with self.assertRaises(sweep_file.SweepFileError) as e:
            self.sweep(body)
        for fragment in fragments:
            self.assertIn(fragment, str(e.exception))

    def command(self, *args):
        return subprocess.run([sys.executable, "-m", "sweep.sweep", *args, self.path],
                              capture_output=True, text=True)


class SweepFileTest(EvalsTest):
    def test_shield_off_follows_each_trained_run(self):
        sweep = self.sweep(self.trained_entry(extra="shield_off = true\n"), eval_set='["env.time_limit_s=30"]')
        self.assertEqual([r.id for r in sweep.runs], ["rec_s1", "rec_shield_off_s1", "rec_s2", "rec_shield_off_s2"])
        off = sweep.run("rec_shield_off_s2")
        self.assertEqual((off.kind, off.source, off.policy, off.config, off.seed), ("eval", "rec_s2", "", "", 2))
        self.assertEqual(off.sets, ("env.time_limit_s=30", SHIELD_OFF))  # the sweep's [eval] set, then the shield
        self.assertEqual(off.controller, "rec_shield_off")
        self.assertEqual(off.definition(), {"id": "rec_shield_off_s2", "label": "rec_shield_off", "seed": 2,
                                            "kind": "eval", "config": "", "set": ["env.time_limit_s=30", SHIELD_OFF],
                                            "policy": "", "source": "rec_s2"})
        self.assertNotIn("policy", sweep.run("rec_s1").definition())  # a trained run's definition is as before

    def test_report_as_carries_over_and_a_grid_takes_it_too(self):
        sweep = self.sweep(self.trained_entry("pilot", seeds=[1], extra='report_as = "rec"\nshield_off = true\n'))
        self.assertEqual(sweep.run("pilot_shield_off_s1").controller, "rec_shield_off")
        sweep = self.sweep(f'[[grid]]\nconfigs = ["{self.config}"]\nseeds = [3]\nshield_off = true\n')
        self.assertEqual([r.id for r in sweep.runs], ["base_s3", "base_shield_off_s3"])

    def test_evals_entries_name_their_files_per_seed(self):
        sweep = self.sweep(self.evals_entry(extra='set = ["eval.trace_episodes=0"]\nshield_off = true\n'))
        self.assertEqual([r.id for r in sweep.runs], ["rec_s1", "rec_shield_off_s1", "rec_s2", "rec_shield_off_s2"])
        plain, off = sweep.run("rec_s2"), sweep.run("rec_shield_off_s2")
        self.assertEqual((plain.kind, plain.policy, plain.config, plain.source),
                         ("eval", f"{self.tmp}/rec_s2.lcp", f"{self.tmp}/rec_s2.toml", ""))
        self.assertEqual(plain.sets, ("eval.trace_episodes=0",))
        self.assertEqual(off.sets, ("eval.trace_episodes=0", SHIELD_OFF))
        self.assertEqual((off.policy, off.config), (plain.policy, plain.config))
        self.assertEqual(sweep.curves, ())  # nothing trains: no curves, and a sweep of evaluations alone is fine

    def test_missing_or_wrong_files_are_refused_by_name(self):
        self.assert_refused(self.evals_entry(seeds=[1, 3]), "evals[0].policy", f"policy file '{self.tmp}/rec_s3.lcp' "
                            "(seed 3) not found")
        os.remove(os.path.join(self.tmp, "rec_s2.toml"))
        self.assert_refused(self.evals_entry(), "evals[0].config", f"config file '{self.tmp}/rec_s2.toml' (seed 2) "
                            "not found")
        self.write(os.path.join(self.tmp, "rec_s2.toml"), "")
        self.write(os.path.join(self.tmp, "rec_s2.lcp"), "not a policy")
        self.assert_refused(self.evals_entry(), "evals[0].policy", "(seed 2) is not an exported policy")
        self.assert_refused(self.evals_entry(policy=f"{self.tmp}/rec_s{{run}}.lcp"), "the only placeholder is {seed}")
        self.assert_refused('[[evals]]\nlabel = "x"\nconfig = "c"\nseeds = [1]\n', "evals[0].policy", "give the policy")
        self.assert_refused(self.evals_entry(seeds=[1], extra="colour = 1\n"), "evals[0]", "unknown key(s) ['colour']")
        self.assert_refused(self.evals_entry(seeds=[1], extra='shield_off = "yes"\n'), "evals[0].shield_off",
                            "expected bool")
        self.assert_refused(self.trained_entry(seeds=[1]) + self.evals_entry(seeds=[1]), "run id 'rec_s1' comes twice")
        self.assert_refused(self.trained_entry("rec_shield_off", seeds=[1]) + self.trained_entry(
            seeds=[1], extra="shield_off = true\n"), "run id 'rec_shield_off_s1' comes twice")
        self.assert_refused('', "no policy to train or evaluate")

    def test_list_and_status_name_them(self):
        self.sweep(self.trained_entry(seeds=[1], extra="shield_off = true\n") + self.evals_entry("file", seeds=[2]))
        listed = self.command("list").stdout.splitlines()
        self.assertEqual(listed[1], f"rec_shield_off_s1  (evaluation only) the policy of rec_s1  {SHIELD_OFF}")
        self.assertEqual(listed[2],
                         f"file_s2  (evaluation only) {self.tmp}/rec_s2.lcp  --config {self.tmp}/rec_s2.toml  ")
        sweep = sweep_file.load(self.path)
        self.assertEqual(run_status.describe(sweep, sweep.run("rec_shield_off_s1"), None),
                         ("pending", "not started; evaluates the policy of rec_s1 once that has trained"))
        self.assertEqual(run_status.describe(sweep, sweep.run("file_s2"), None), ("pending", "not started"))
        run_state.prepare_run(sweep, sweep.run("file_s2"))
        run_state.write_state(sweep, sweep.run("file_s2"), "done", eval_s=90)
        self.assertEqual(run_status.describe(sweep, sweep.run("file_s2"), None), ("done", "evaluation only, 1.5 min"))


class RunningTest(EvalsTest):
    def test_the_runner_waits_for_the_training_and_drops_what_cannot_run(self):
        sweep = self.sweep(self.trained_entry(seeds=[1], extra="shield_off = true\n") + self.evals_entry(seeds=[2]))
        off, trained, file_eval = sweep.run("rec_shield_off_s1"), sweep.run("rec_s1"), sweep.run("rec_s2")
        self.assertEqual([r.id for r in local_runner.unfinished_runs(sweep)], ["rec_s1", "rec_shield_off_s1", "rec_s2"])
        self.assertEqual(local_runner.readiness(sweep, off, {"rec_s1"}), "wait")
        self.assertEqual(local_runner.readiness(sweep, off, set()), "blocked")
        self.assertEqual(local_runner.readiness(sweep, file_eval, set()), "ready")
        run_state.prepare_run(sweep, trained)
        run_state.write_state(sweep, trained, "evaluating", trained=True)
        self.assertEqual(local_runner.readiness(sweep, off, set()), "ready")  # trained: its policy is there

    def test_a_task_before_its_training_fails_naming_it(self):
        sweep = self.sweep(self.trained_entry(seeds=[1], extra="shield_off = true\n"))
        done = subprocess.run([sys.executable, "-m", "sweep.sweep", "task", self.path,
                               "rec_shield_off_s1"], capture_output=True, text=True)
        self.assertEqual(done.returncode, 1, done.stdout + done.stderr)
        state = run_state.read_state(sweep, sweep.run("rec_shield_off_s1"))
        self.assertEqual(state["state"], "failed")
        self.assertEqual(state["reason"], "run rec_s1 has not trained its policy yet (evaluate after it)")
        self.assertIn("pending", run_status.describe(sweep, sweep.run("rec_s1"), None))
        train = os.path.join(run_state.run_dir(sweep, sweep.run("rec_s1")), "train")
        run_state.prepare_run(sweep, sweep.run("rec_s1"))
        run_state.write_state(sweep, sweep.run("rec_s1"), "done", trained=True)
        os.makedirs(train)
        self.write(os.path.join(train, "config.toml"), "")
        done = subprocess.run([sys.executable, "-m", "sweep.sweep", "task", self.path,
                               "rec_shield_off_s1"], capture_output=True, text=True)
        self.assertIn(f"the policy file {train}/policy.lcp is missing",
                      run_state.read_state(sweep, sweep.run("rec_shield_off_s1"))["reason"])

    def test_a_policy_file_changed_after_its_evaluation_is_refused(self):
        sweep = self.sweep(self.evals_entry(seeds=[1]))
        run = sweep.run("rec_s1")
        run_state.prepare_run(sweep, run)
        with open(run.policy_path(), "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()
        run_state.write_state(sweep, run, "done", policy_sha256=digest)
        self.assertEqual(run_state.check_definition(sweep, run), "same")
        self.write(run.policy_path(), "LCPOLICY retrained")
        with self.assertRaises(RuntimeError) as e:
            run_state.check_definition(sweep, run)
        self.assertIn(f"run 'rec_s1' evaluated another policy than {run.policy_path()} holds now", str(e.exception))
        self.assertIn("to evaluate it again", str(e.exception))
        changed = self.sweep(self.evals_entry(seeds=[1], extra='set = ["eval.trace_episodes=1"]\n'))
        self.write(run.policy_path(), "LCPOLICY policy 1")
        with self.assertRaises(RuntimeError) as e:
            run_state.check_definition(changed, changed.run("rec_s1"))
        self.assertIn("was made for another definition of run 'rec_s1'", str(e.exception))

    def test_slurm_puts_the_evaluations_of_untrained_runs_in_a_second_array(self):
        sweep = self.sweep(self.trained_entry(seeds=[1, 2], extra="shield_off = true\n") + self.evals_entry("f", [1]))
        run_state.prepare_run(sweep, sweep.run("rec_s2"))
        run_state.write_state(sweep, sweep.run("rec_s2"), "done", trained=True)
        todo = [r for r in sweep.runs if r.id != "rec_s2"]
        first, later = slurm_submit.split_by_dependency(sweep, todo)
        self.assertEqual([r.id for r in first], ["rec_s1", "rec_shield_off_s2", "f_s1"])
        self.assertEqual([r.id for r in later], ["rec_shield_off_s1"])
        out = io.StringIO()
        options = {"partition": "", "time": "", "cpus_per_task": 2, "mem": "", "max_parallel": 0, "signal_lead_s": 120,
                   "extra": [], "python": sys.executable}
        with contextlib.redirect_stdout(out):
            self.assertEqual(slurm_submit.submit(sweep, options, dry_run=True), 0)
        scripts = out.getvalue().split("#!/bin/bash")[1:]
        self.assertEqual(len(scripts), 2)
        self.assertNotIn("--dependency", scripts[0])
        # Each task runs the package with the repository root on PYTHONPATH, from wherever the node starts it.
        root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        self.assertIn(f"export PYTHONPATH={root}\"${{PYTHONPATH:+:$PYTHONPATH}}\"", scripts[0])
        self.assertIn(f"{sys.executable} -m sweep.sweep task {self.path} \"$run_id\" &", scripts[0])
        self.assertIn("#SBATCH --dependency=afterany:<the job array above>", scripts[1])
        runs_files = sorted(f for f in os.listdir(os.path.join(self.tmp, "out", "slurm")) if f.endswith(".runs"))
        with open(os.path.join(self.tmp, "out", "slurm", runs_files[-1])) as f:
            self.assertEqual(f.read(), "rec_shield_off_s1\n")


if __name__ == "__main__":
    unittest.main()
