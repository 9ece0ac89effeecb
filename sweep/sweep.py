"""Sweeps: many trainings (configurations x seeds), each followed by its evaluation, and evaluations of policies
without training (policy files, or a trained run's policy with its longitudinal shield off), on this machine or
on a Slurm cluster, continued after any interruption with the same command; then one set of tables.

usage (through launch_scripts/sweep.sh):
  sweep.sh run SWEEP_FILE --local N          run the unfinished runs here, N at a time
  sweep.sh run SWEEP_FILE --slurm [--partition P] [--time T] [--cpus-per-task C] [--mem M]
                          [--max-parallel K] [--signal-lead-s S] [--sbatch-arg ARG ...] [--dry-run]
                                             submit the unfinished runs as one Slurm job array
  sweep.sh status SWEEP_FILE                 one line per run
  sweep.sh collect SWEEP_FILE [--out DIR] [--policies DIR]
                                             per-seed table, summaries with 95 % bootstrap intervals, curves,
                                             episode figures; with --policies each run's policy as
                                             DIR/<controller>_s<seed>.lcp (controller: report_as
                                             or the label)
  sweep.sh list SWEEP_FILE                   the runs the file expands to (id, config or policy, --set overrides)
  sweep.sh check SWEEP_FILE                  whether every started run's folder still matches its entry (after
                                             an edit of the file or of a config), changing nothing
  sweep.sh checkpoints SWEEP_FILE            the newest checkpoint of every started, unfinished run, one path a
                                             line: with the committed folders, what another machine needs to
                                             resume them exactly
The sweep file format: sweep/README.md.
"""
import argparse
import os
import signal
import sys

from sweep import run_state, sweep_file


def parse_args(argv):
    p = argparse.ArgumentParser(prog="sweep.sh", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run or continue the sweep")
    run.add_argument("sweep_file")
    where = run.add_mutually_exclusive_group(required=True)
    where.add_argument("--local", type=int, metavar="N", help="run here, N runs at a time (each with its own stacks)")
    where.add_argument("--slurm", action="store_true", help="submit one Slurm job array, one task per run")
    run.add_argument("--partition", help="Slurm partition (default: [slurm] partition, else the cluster's default)")
    run.add_argument("--time", help="Slurm time limit per task, e.g. 2:00:00; tasks checkpoint and requeue before it")
    run.add_argument("--cpus-per-task", type=int, help="Slurm CPUs per task (default: [slurm] cpus_per_task, 2)")
    run.add_argument("--mem", help="Slurm memory per task, e.g. 4G")
    run.add_argument("--max-parallel", type=int, help="at most this many tasks at once (sbatch --array=...%%K)")
    run.add_argument("--signal-lead-s", type=int, default=120,
                     help="with --time: seconds before the limit at which a task checkpoints and requeues (120)")
    run.add_argument("--sbatch-arg", action="append", default=[], help="one more #SBATCH line, e.g. --sbatch-arg=--qos=long")
    run.add_argument("--dry-run", action="store_true", help="with --slurm: print the batch script, submit nothing")
    for name, text in (("status", "one line per run"), ("list", "the runs the file expands to"),
                       ("check", "whether the started runs' folders match their entries"),
                       ("checkpoints", "the newest checkpoint of every started, unfinished run")):
        s = sub.add_parser(name, help=text)
        s.add_argument("sweep_file")
    col = sub.add_parser("collect", help="tables and curves from the evaluated runs")
    col.add_argument("sweep_file")
    col.add_argument("--out", help="output folder (default: <sweep folder>/collected)")
    col.add_argument("--policies", help="also copy each evaluated run's policy here as <label>_s<seed>.lcp")
    task = sub.add_parser("task", help="(internal) one run to its end: train or resume, then evaluate")
    task.add_argument("sweep_file")
    task.add_argument("run_id")
    return p.parse_args(argv)


def check_runs(sweep):
    """One line per run: whether its folder matches its entry; folders no entry names. 0 if all match, 1 if not."""
    refused = 0
    for r in sweep.runs:
        try:
            match = run_state.check_definition(sweep, r, rewrite=False)
        except RuntimeError as e:
            refused += 1
            print(f"{r.id}: REFUSED: {e}")
            continue
        if match is None:
            print(f"{r.id}: not started")
        elif match == "reworded":
            print(f"{r.id}: matches (trained with what the entry resolves to; run.json takes the entry's new wording)")
        else:
            print(f"{r.id}: matches")
    runs_dir = os.path.join(sweep.out_dir, "runs")
    named = {r.id for r in sweep.runs}
    for folder in sorted(os.listdir(runs_dir)) if os.path.isdir(runs_dir) else []:
        if folder not in named and os.path.isdir(os.path.join(runs_dir, folder)):
            print(f"{folder}: a folder no entry names (collect still reads it)")
    print(f"{len(sweep.runs)} runs, {refused} refused")
    return 1 if refused else 0


def list_checkpoints(sweep):
    """Prints the latest.ckpt of every started, unfinished run; names on stderr the runs still training (their
    checkpoint is replaced while they go on) and the started runs without one. Returns 0."""
    for r in sweep.runs:
        st = run_state.read_state(sweep, r)
        if st.get("state") in (None, run_state.DONE) or r.kind != "policy" or st.get("trained"):
            continue  # not started, finished, or trained (an evaluation needs only train/policy.lcp)
        path = os.path.join(run_state.run_dir(sweep, r), "train", "checkpoints", "latest.ckpt")
        if not os.path.isfile(path):
            print(f"sweep: {r.id} has no checkpoint yet: another machine trains it from step 0", file=sys.stderr)
            continue
        from sweep import run_status
        if run_status.describe(sweep, r, None)[0] == "running":  # the same check as `status`
            print(f"sweep: {r.id} is still training: stop the sweep first (SIGINT) for a checkpoint of its last step",
                  file=sys.stderr)
        print(path)
    return 0


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        sweep = sweep_file.load(args.sweep_file)
    except sweep_file.SweepFileError as e:
        print(f"sweep: {e}", file=sys.stderr)
        return 2
    try:
        if args.command in ("list", "status"):
            signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `status | head` ends quietly
        if args.command == "list":
            for r in sweep.runs:
                reported = f"  (reported as {r.controller})" if r.report_as else ""
                if r.kind == "eval":
                    policy = f"the policy of {r.source}" if r.source else r.policy
                    config = f"  --config {r.config}" if r.config else ""
                    print(f"{r.id}  (evaluation only) {policy}{config}  {' '.join(r.sets)}{reported}")
                else:
                    print(f"{r.id}  {r.config or '(SUMO driver)'}  {' '.join(r.sets)}{reported}")
            return 0
        if args.command == "check":
            return check_runs(sweep)
        if args.command == "checkpoints":
            return list_checkpoints(sweep)
        if args.command == "status":
            from sweep import run_status
            return run_status.print_status(sweep)
        if args.command == "collect":
            from sweep import collect
            out = args.out or os.path.join(sweep.out_dir, "collected")
            report_as = {r.id: r.controller for r in sweep.runs if r.controller != r.label}
            written = collect.collect(sweep.out_dir, out, policies_dir=args.policies, report_as=report_as,
                                      curves=list(sweep.curves) or None)
            for path in written:
                print(path)
            return 0
        if args.command == "task":
            from sweep import run_task
            return run_task.main(sweep, args.run_id)
        if args.local is not None:
            if args.local < 1:
                print("sweep: --local N needs N >= 1", file=sys.stderr)
                return 2
            from sweep import local_runner
            return local_runner.run_local(sweep, args.local)
        from sweep import slurm_submit
        defaults = sweep.slurm
        options = {
            "partition": args.partition if args.partition is not None else defaults["partition"],
            "time": args.time if args.time is not None else defaults["time"],
            "cpus_per_task": args.cpus_per_task or defaults["cpus_per_task"],
            "mem": args.mem if args.mem is not None else defaults["mem"],
            "max_parallel": args.max_parallel if args.max_parallel is not None else defaults["max_parallel"],
            "signal_lead_s": args.signal_lead_s,
            "extra": list(defaults["extra"]) + args.sbatch_arg,
            "python": os.environ.get("LC_PYTHON", sys.executable),
        }
        return slurm_submit.submit(sweep, options, dry_run=args.dry_run)
    except RuntimeError as e:
        print(f"sweep: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
