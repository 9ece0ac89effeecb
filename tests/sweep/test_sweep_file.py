"""sweep/sweep_file.py and sweep/run_state.check_definition over sweep files and run folders built in a
temporary directory: the file's errors, report_as, and the refusal of a run folder trained with another
configuration than its entry resolves to now (with the real `agent print-config`; LC_BUILD_DIR names the
build folder)."""
import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

from sweep import config_check, run_state, run_status, sweep_file


class SweepDirTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="sweep_file_test_")
        self.addCleanup(shutil.rmtree, self.tmp)
        self.config = os.path.join(self.tmp, "base.toml")
        self.write(self.config, '[agent]\nalgorithm = "pasac_pidlag"\nlongitudinal_shield = true\n'
                                'longitudinal_shield_replay = "proposed"\nlongitudinal_shield_penalty = 0.1\n')

    def write(self, path, text):
        with open(path, "w") as f:
            f.write(text)

    def edit_config(self, old, new):
        """Replaces text in the entry's config file (old "" appends new)."""
        with open(self.config) as f:
            text = f.read()
        self.write(self.config, text.replace(old, new) if old else text + new)

    def sweep(self, runs_text):
        """A sweep file in the temporary folder with these [[runs]] tables; returns the loaded Sweep."""
        path = os.path.join(self.tmp, "s.toml")
        self.write(path, f'[sweep]\nname = "t"\nout = "{self.tmp}/out"\n[eval]\nsumo_driver = false\n' + runs_text)
        return sweep_file.load(path)

    def entry(self, label, sets=(), seeds=(1,), report_as=None):
        text = f'[[runs]]\nlabel = "{label}"\nconfig = "{self.config}"\nseeds = {list(seeds)}\n'
        if sets:
            text += "set = [" + ", ".join(f"'{s}'" for s in sets) + "]\n"
        if report_as is not None:
            text += f'report_as = "{report_as}"\n'
        return text

    def assert_refused(self, runs_text, *fragments):
        with self.assertRaises(sweep_file.SweepFileError) as e:
            self.sweep(runs_text)
        for fragment in fragments:
            self.assertIn(fragment, str(e.exception))


class ReportAsTest(SweepDirTest):
    def test_report_as_names_the_controller_and_leaves_the_definition_alone(self):
        plain = self.sweep(self.entry("pilot", ["agent.longitudinal_shield_penalty=1"])).run("pilot_s1")
        reported = self.sweep(self.entry("pilot", ["agent.longitudinal_shield_penalty=1"], report_as="rec")).run(
            "pilot_s1")
        self.assertEqual((plain.controller, reported.controller), ("pilot", "rec"))
        self.assertEqual(plain.definition(), reported.definition())  # renaming the rows does not retrain

    def test_two_runs_reported_as_one_seed_are_refused_by_name(self):
        self.assert_refused(self.entry("rec", seeds=[1, 2]) + self.entry("pilot", report_as="rec"),
                            "runs 'rec_s1' and 'pilot_s1' would both be reported as rec seed 1")
        sweep = self.sweep(self.entry("rec", seeds=[2]) + self.entry("pilot", report_as="rec"))
        self.assertEqual([r.controller for r in sweep.runs], ["rec", "rec"])

    def test_status_and_list_name_the_controller_a_run_is_reported_as(self):
        sweep = self.sweep(self.entry("rec", seeds=[2]) + self.entry("pilot", report_as="rec"))
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            run_status.print_status(sweep)
        lines = out.getvalue().splitlines()
        self.assertTrue(lines[0].startswith("rec_s2 ") and "pending" in lines[0], lines)
        self.assertTrue(lines[1].startswith("pilot_s1 (as rec) ") and "pending" in lines[1], lines)
        listed = subprocess.run([sys.executable, "-m", "sweep.sweep", "list", sweep.path],
                                capture_output=True, text=True, check=True).stdout.splitlines()
        self.assertTrue(listed[1].endswith("(reported as rec)") and not listed[0].endswith(")"), listed)

    def test_collect_reports_the_run_under_its_report_as(self):
        sweep = self.sweep(self.entry("rec", seeds=[2]) + self.entry("pilot", report_as="rec"))
        for run in sweep.runs:
            d = run_state.prepare_run(sweep, run)
            os.makedirs(os.path.join(d, "eval"))
            self.write(os.path.join(d, "eval", "eval.csv"),
                       "density,controller,episodes,avg_reward,collision_rate,avg_accel,avg_speed,avg_jerk,lane_changes\n"
                       f"15,{run.label},400,0.0{run.seed},0,0.1,15,0.3,100\n")
        out = os.path.join(self.tmp, "collected")
        subprocess.run([sys.executable, "-m", "sweep.sweep", "collect", sweep.path, "--out", out],
                       capture_output=True, text=True, check=True)
        with open(os.path.join(out, "eval.csv")) as f:
            rows = [line.split(",")[:4] for line in f.read().splitlines()[1:]]
        self.assertEqual(rows, [["rec", "1", "15", "400"], ["rec", "2", "15", "400"]])

    def test_bad_entries_are_named(self):
        self.assert_refused(self.entry("a") + "colour = 1\n", "runs[0]", "unknown key(s) ['colour']", "report_as")
        self.assert_refused(self.entry("a", report_as="a b"), "runs[0].report_as", "letters, digits")
        self.assert_refused(self.entry("a", report_as="sumo"), "runs[0].report_as", "SUMO's driver")
        self.assert_refused(self.entry("a") + self.entry("a"), "run id 'a_s1' comes twice")
        self.assert_refused(self.entry("a", seeds=[1, 1]), "a seed is listed twice")


class CurvesKeyTest(SweepDirTest):
    def sweep_with(self, sweep_lines, runs_text):
        """A sweep file whose [sweep] table has these extra lines."""
        path = os.path.join(self.tmp, "c.toml")
        self.write(path, f'[sweep]\nname = "t"\nout = "{self.tmp}/out"\n{sweep_lines}\n[eval]\nsumo_driver = false\n'
                   + runs_text)
        return sweep_file.load(path)

    def test_curves_name_controllers_by_label_or_report_as(self):
        runs = self.entry("rec", seeds=[2]) + self.entry("pilot", report_as="rec") + self.entry("abl")
        self.assertEqual(self.sweep_with('curves = ["abl", "rec"]', runs).curves, ("abl", "rec"))
        self.assertEqual(self.sweep(runs).curves, ())

    def test_bad_curves_and_unknown_sweep_keys_are_named(self):
        runs = self.entry("rec") + self.entry("pilot", report_as="rec2")
        for lines, fragments in (
                ('curves = ["pilot"]', ("sweep.curves", "'pilot' is no entry's label or report_as",
                                        "controllers: rec, rec2")),
                ('curves = ["rec", "rec"]', ("sweep.curves", "listed twice")),
                ('curves = [1]', ("sweep.curves", "expected a list of controller names")),
                ('curves = "rec"', ("sweep.curves",)),
                ('colour = 1', ("sweep", "unknown key(s) ['colour']", "known: name, out, curves"))):
            with self.subTest(lines=lines):
                with self.assertRaises(sweep_file.SweepFileError) as e:
                    self.sweep_with(lines, runs)
                for fragment in fragments:
                    self.assertIn(fragment, str(e.exception))


class ConfigDriftTest(SweepDirTest):
    """A run folder whose train/config.toml was written by `agent print-config` for the entry as it was."""

    def trained(self, sweep, run_id, extra_sets=(), drop_keys=()):
        """Creates the run's folder as the sweep would, with the config the trainer would have written;
        extra_sets: overrides it trained with beyond the entry's; drop_keys: "section.key" lines left out,
        as in a run trained before those keys existed."""
        run = sweep.run(run_id)
        run_state.prepare_run(sweep, run)
        args = [config_check.agent_binary(), "print-config", "--config", self.config]
        for s in (*run.sets, f"train.seed={run.seed}", *extra_sets):
            args += ["--set", s]
        text = subprocess.run(args, check=True, capture_output=True, text=True).stdout
        section, kept = "", []
        for line in text.splitlines():
            if line.startswith("["):
                section = line.strip("[]")
            elif "=" in line and not line.startswith("#") and f"{section}.{line.split('=')[0].strip()}" in drop_keys:
                continue
            kept.append(line)
        train = os.path.join(run_state.run_dir(sweep, run), "train")
        os.makedirs(train)
        self.write(os.path.join(train, "config.toml"), "\n".join(kept) + "\n")
        return run

    def test_the_same_configuration_passes_and_an_edited_config_file_is_refused(self):
        sweep = self.sweep(self.entry("rec"))
        run = self.trained(sweep, "rec_s1")
        self.assertTrue(run_state.check_definition(sweep, run))
        self.edit_config("penalty = 0.1", "penalty = 1")
        with self.assertRaises(RuntimeError) as e:
            run_state.check_definition(sweep, run)
        message = str(e.exception)
        self.assertIn("run 'rec_s1' was trained with another configuration", message)
        self.assertIn("shield.longitudinal_penalty: 1.0 now, 0.1 in the run", message)
        self.assertNotIn("longitudinal_shield_replay", message)  # only the keys that differ

    def test_the_overrides_it_trained_with_keep_its_folder_and_rewrite_its_definition(self):
        run = self.trained(self.sweep(self.entry("rec")), "rec_s1")
        self.edit_config("penalty = 0.1", "penalty = 1")
        sweep = self.sweep(self.entry("rec", ["agent.longitudinal_shield_penalty=0.1"], report_as="rec_v1"))
        self.assertTrue(run_state.check_definition(sweep, sweep.run("rec_s1")))
        with open(os.path.join(run_state.run_dir(sweep, run), "run.json")) as f:
            self.assertEqual(json.load(f)["set"], ["agent.longitudinal_shield_penalty=0.1"])
        self.assertEqual(sweep.run("rec_s1").controller, "rec_v1")

    def test_a_key_the_run_predates_counts_only_away_from_its_default(self):
        sweep = self.sweep(self.entry("rec"))
        run = self.trained(sweep, "rec_s1", drop_keys=("agent.lane_change_head_loss",))
        self.assertTrue(run_state.check_definition(sweep, run))  # absent, and the entry keeps the default
        self.edit_config("", 'lane_change_head_loss = "forward_kl"\n')
        with self.assertRaises(RuntimeError) as e:
            run_state.check_definition(sweep, run)
        self.assertIn("agent.lane_change_head_loss: 'forward_kl' now, absent (trained before the key existed)",
                      str(e.exception))

    def test_a_value_an_older_agent_wrote_counts_as_what_the_agent_reads_it_as(self):
        sweep = self.sweep(self.entry("rec"))
        run = self.trained(sweep, "rec_s1")
        path = os.path.join(run_state.run_dir(sweep, run), "train", "config.toml")
        with open(path) as f:
            text = f.read()
        if 'longitudinal_shield = "policy"' not in text:
            self.skipTest("this agent has no eval.longitudinal_shield modes")
        self.write(path, text.replace('longitudinal_shield = "policy"', "longitudinal_shield = false"))
        self.assertTrue(run_state.check_definition(sweep, run))  # false: "policy" to the agent now
        self.write(path, text.replace('longitudinal_shield = "policy"', "longitudinal_shield = true"))
        with self.assertRaises(RuntimeError) as e:
            run_state.check_definition(sweep, run)
        self.assertIn("eval.longitudinal_shield: 'policy' now, 'on' in the run", str(e.exception))

    def test_another_seed_in_the_run_is_refused(self):
        sweep = self.sweep(self.entry("rec"))
        self.trained(sweep, "rec_s1", extra_sets=("train.seed=7",))
        with self.assertRaises(RuntimeError) as e:
            run_state.check_definition(sweep, sweep.run("rec_s1"))
        self.assertIn("train.seed: 1 now, 7 in the run", str(e.exception))

    def test_a_changed_definition_and_an_unreadable_run_config_are_named(self):
        sweep = self.sweep(self.entry("rec"))
        untrained = sweep.run("rec_s1")
        run_state.prepare_run(sweep, untrained)  # a folder and run.json, no training yet
        changed = self.sweep(self.entry("rec", ["env.jerk_weight=0.05"]))
        with self.assertRaises(RuntimeError) as e:
            run_state.check_definition(changed, changed.run("rec_s1"))
        self.assertIn("was made for another definition of run 'rec_s1'", str(e.exception))
        shutil.rmtree(run_state.run_dir(sweep, untrained))
        run = self.trained(sweep, "rec_s1")
        with self.assertRaises(RuntimeError) as e:
            run_state.check_definition(changed, changed.run("rec_s1"))
        self.assertIn("env.jerk_weight: 0.05 now, 0.005 in the run", str(e.exception))
        path = os.path.join(run_state.run_dir(sweep, run), "train", "config.toml")
        self.write(path, "[agent\n")
        with self.assertRaises(RuntimeError) as e:
            run_state.check_definition(sweep, run)
        self.assertIn(f"{path}: cannot read the run's config", str(e.exception))

    def test_check_lists_each_run_and_changes_nothing(self):
        sweep = self.sweep(self.entry("rec", seeds=(1, 2)))
        run = self.trained(sweep, "rec_s1")
        os.makedirs(os.path.join(self.tmp, "out", "runs", "old_variant_s1"))
        self.edit_config("penalty = 0.1", "penalty = 1")
        self.sweep(self.entry("rec", ["agent.longitudinal_shield_penalty=0.1"], seeds=(1, 2)))
        run_json = os.path.join(run_state.run_dir(sweep, run), "run.json")
        with open(run_json) as f:
            before = f.read()
        done = self.check_command()
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("rec_s1: matches (trained with what the entry resolves to", done.stdout)
        self.assertIn("rec_s2: not started", done.stdout)
        self.assertIn("old_variant_s1: a folder no entry names", done.stdout)
        with open(run_json) as f:
            self.assertEqual(f.read(), before)  # check writes nothing
        self.sweep(self.entry("rec", seeds=(1, 2)))  # the entry without the override: penalty 1 now, 0.1 trained
        done = self.check_command()
        self.assertEqual(done.returncode, 1)
        self.assertIn("rec_s1: REFUSED", done.stdout)
        self.assertIn("shield.longitudinal_penalty: 1.0 now, 0.1 in the run", done.stdout)
        self.assertIn("2 runs, 1 refused", done.stdout)

    def test_checkpoints_lists_what_a_resume_elsewhere_needs(self):
        sweep = self.sweep(self.entry("rec", seeds=(1, 2, 3, 4, 5)))
        folders = {}
        for run_id, state in (("rec_s1", {"state": "done", "trained": True}),
                              ("rec_s2", {"state": "interrupted"}),
                              ("rec_s3", {"state": "evaluating", "trained": True}),
                              ("rec_s4", {"state": "training", "host": run_state.this_host(), "pid": os.getpid()})):
            run = sweep.run(run_id)
            folders[run_id] = run_state.prepare_run(sweep, run)
            os.makedirs(os.path.join(folders[run_id], "train", "checkpoints"))
            self.write(os.path.join(folders[run_id], "train", "checkpoints", "latest.ckpt"), "x")
            run_state.write_state(sweep, run, "training")
            with open(os.path.join(folders[run_id], "state.json"), "w") as f:
                json.dump(state, f)
        os.remove(os.path.join(folders["rec_s4"], "train", "checkpoints", "latest.ckpt"))
        done = self.command("checkpoints")
        self.assertEqual(done.returncode, 0, done.stderr)
        # only the interrupted run: s1 is done, s3 trained (its evaluation reads policy.lcp), s5 not started
        self.assertEqual(done.stdout.splitlines(), [os.path.join(folders["rec_s2"], "train", "checkpoints", "latest.ckpt")])
        self.assertIn("rec_s4 has no checkpoint yet", done.stderr)
        self.write(os.path.join(folders["rec_s4"], "train", "checkpoints", "latest.ckpt"), "x")
        done = self.command("checkpoints")
        self.assertEqual(len(done.stdout.splitlines()), 2)
        self.assertIn("rec_s4 is still training: stop the sweep first", done.stderr)  # this process is its pid

    def check_command(self):
        return self.command("check")

    def command(self, name):
        return subprocess.run([sys.executable, "-m", "sweep.sweep", name,
                               os.path.join(self.tmp, "s.toml")], capture_output=True, text=True)


if __name__ == "__main__":
    unittest.main()
