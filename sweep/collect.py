"""Gathers a sweep's evaluations: a per-seed table, a per-controller summary with bootstrap intervals over
seeds (beside the paper's numbers) and the training curves averaged over seeds.

usage: /usr/bin/python3 -m sweep.collect SWEEP_DIR [--out DIR] [--controllers a,b,c] [--curves a,b] [--smooth 20]
                                         [--policies DIR] [--report-as RUN_ID=CONTROLLER ...]
(from the repository root, or with it on PYTHONPATH)

Reads SWEEP_DIR/runs/<run_id>/ (sweep/runs.py: run.json, state.json, eval/eval.csv, train/).
Writes into DIR (default SWEEP_DIR/collected):
  eval.csv              one row per (controller, seed, density), the run's eval.csv values unchanged; the
                        safety columns (runs.OPTIONAL_COLUMNS) too when some run's eval.csv has them
  summary.csv           per (controller, density): seeds, episode and collision totals, every metric's
                        mean over seeds with a 95 % percentile bootstrap interval (seeds resampled); for
                        the safety columns present: their means likewise, cost_limit, the counts' totals
                        (sweep/summary.py, sweep/bootstrap.py)
  summary.md            the summary as Markdown tables, one per density (and one of the safety columns
                        when present), with the paper's rows, and a list of the runs left out
  training_curves.png   mean over seeds and min-max band of return, cost, lambda and collision rate
                        (sweep/plot_seed_curves.py)
  lagrangian.csv        with some run's progress.csv giving lambda: controller, seed, global_step,
                        lambda, Jc of every evaluated training run that has them (sweep/lagrangian.py)
  curves/lagrangian.png lambda and Jc against steps, median over seeds and interquartile band
                        (sweep/plot_lagrangian.py)
  curves/<label>.png    with --curves (the sweep file's [sweep] curves): training_curves.png draws those
                        labels, and every other label gets its own figure beside the first of them
  episodes/             the paper's figures 3, 5 and 7 per controller, from its runs' evaluation traces
                        (sweep/episode_figures.py); without --controllers, figures no run draws any
                        more are removed
With --policies DIR, every evaluated run's exported actor (train/policy.lcp) is copied to
DIR/<controller>_s<seed>.lcp, the file its rows were evaluated with (sweep/policy_copies.py). A run's controller
is its label unless --report-as (the sweep file's report_as) names it otherwise; an older copy of a run's policy
under another <name>_s<seed>.lcp is named on stderr (DIR may hold other policies, so nothing there is deleted).
Runs without eval/eval.csv, or whose state.json (written by the sweep tool) is not "done", are left out
of the tables and listed. The tables need only the standard library; the curves and figures need
matplotlib and are skipped (and reported) without it.
"""
import argparse
import csv
import os
import sys

from sweep import lagrangian
from sweep.policy_copies import copy_policies, stale_policy_copies
from sweep.runs import CollectError, OUT_EVAL_COLUMNS, evaluated_runs, gather, present_columns
from sweep.summary import markdown, number_text, read_paper_results, summarise, summary_columns


def write_csv(path, columns, rows):
    """Writes dict rows under a header, via a temporary file so a reader never sees half a file."""
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        for r in rows:
            w.writerow([number_text(r[c]) for c in columns])
    os.replace(tmp, path)


def write_text(path, text):
    """Writes a text file via a temporary file."""
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def remove_stale_figures(folder, drawn):
    """Deletes the .png files of folder (episodes/, curves/) that this collect did not draw (a controller renamed
    or gone, an episode kind its runs no longer have); returns their paths."""
    removed = []
    for name in sorted(os.listdir(folder)) if os.path.isdir(folder) else []:
        path = os.path.join(folder, name)
        if name.endswith(".png") and path not in drawn:
            os.remove(path)
            removed.append(path)
    return removed


def draw_curves(runs, out_dir, controllers, curves, smooth_episodes, plot_seed_curves, keep=()):
    """Draws training_curves.png into out_dir: `controllers` (None: all), or with `curves` (and no
    controllers) the controllers listed there that have runs, and then every other controller in
    curves/<controller>.png beside the first of them, removing the figures there that no controller draws
    now (but those in keep). Returns (paths written, notes for summary.md)."""
    png = os.path.join(out_dir, "training_curves.png")
    labels = sorted({r.controller for r in runs if r.kind == "policy"})
    grouped = bool(curves) and not controllers  # curves/ drawn: the main figure holds the listed labels
    main = [c for c in curves if c in labels] if grouped else controllers
    plotted, missing = [], []
    if main or not grouped:  # a grouped sweep none of whose listed labels has runs yet draws no main figure
        try:
            plotted, missing = plot_seed_curves.plot_runs(runs, png, main, smooth_episodes)
        except ValueError as e:
            raise CollectError(str(e)) from None
    written, missing = ([png] if plotted else []), dict(missing)
    notes = [] if plotted else [f"training curves not drawn: no run of {', '.join(main or curves or labels)} "
                                f"has a train/episodes.csv"]
    if grouped:
        folder = os.path.join(out_dir, "curves")
        reference = main[:1]
        for label in [c for c in labels if c not in curves]:
            path = os.path.join(folder, f"{label}.png")
            title = f"{label} against {reference[0]}" if reference else label
            plotted, more = plot_seed_curves.plot_runs(runs, path, reference + [label], smooth_episodes,
                                                       title=f"Training of {title}, mean over seeds (band: min-max)")
            missing.update(more)
            if label in plotted:
                written.append(path)
        for path in remove_stale_figures(folder, set(written) | set(keep)):
            print(f"collect: removed {path} (no controller draws it now)", file=sys.stderr)
    notes += [f"`{run_id}`: no training curve ({reason})" for run_id, reason in missing.items()]
    return written, notes


def write_lagrangian(evaluated, out_dir):
    """Writes lagrangian.csv of the evaluated training runs that log a lambda (removes an older one when none
    does); returns (by_controller's curves, the paths written)."""
    curves = lagrangian.by_controller(evaluated)
    path = os.path.join(out_dir, "lagrangian.csv")
    if curves:
        write_csv(path, lagrangian.COLUMNS, lagrangian.table_rows(curves))
        return curves, [path]
    if os.path.exists(path):
        os.remove(path)
    return curves, []


def draw_lagrangian(evaluated, curves, out_dir, chosen):
    """Draws curves/lagrangian.png of the controllers in chosen (None: all) that log a lambda; returns the
    paths written ([] when none of them does)."""
    from sweep import plot_lagrangian  # matplotlib: collect() calls this only when it is there
    shown = {c: curves[c] for c in (chosen or curves) if c in curves}
    limits = {}
    for run in evaluated:
        if run.controller in shown and run.controller not in limits:
            limits[run.controller] = lagrangian.cost_limit(run.train_dir())
    path = os.path.join(out_dir, "curves", "lagrangian.png")
    if shown and plot_lagrangian.plot(shown, limits, path):
        return [path]
    return []


def collect(sweep_dir, out_dir, controllers=None, smooth_episodes=20, policies_dir=None, report_as=None,
            curves=None):
    """Writes eval.csv, summary.csv, summary.md, lagrangian.csv, training_curves.png (and with curves,
    curves/), curves/lagrangian.png and episodes/ into out_dir, and with policies_dir the evaluated runs'
    policies; returns the paths written. controllers:
    names to plot (None: all); curves: the controllers drawn together in training_curves.png, every other one
    beside the first of them in curves/<controller>.png (the sweep file's [sweep] curves; ignored with
    controllers); the tables always hold every evaluated run. report_as: {run_id: controller} for runs
    reported under another name than their label (the sweep file's report_as)."""
    rows, runs, skipped = gather(sweep_dir, report_as)
    labels = {r.controller for r in runs}
    unknown = [c for c in controllers or [] if c not in labels]
    if unknown:
        raise CollectError(f"--controllers: no run has label {', '.join(unknown)} "
                           f"(labels: {', '.join(sorted(labels))})")
    os.makedirs(out_dir, exist_ok=True)
    written = []
    path = os.path.join(out_dir, "eval.csv")
    optional = present_columns(rows)
    write_csv(path, OUT_EVAL_COLUMNS + optional, [dict({c: "" for c in optional}, **r) for r in rows])
    written.append(path)
    summary = summarise(rows)
    path = os.path.join(out_dir, "summary.csv")
    write_csv(path, summary_columns(optional), summary)
    written.append(path)

    evaluated = evaluated_runs(runs, skipped)
    lambdas, paths = write_lagrangian(evaluated, out_dir)
    written += paths
    notes = []
    try:  # the figures need matplotlib; the tables do not
        from sweep import plot_seed_curves
    except ModuleNotFoundError as e:
        if e.name not in ("matplotlib", "numpy"):
            raise
        plot_seed_curves = None
        notes.append(f"training curves not drawn: {e}")
    if plot_seed_curves is not None:
        lambda_figure = draw_lagrangian(evaluated, lambdas, out_dir, controllers or curves)
        figures, more = draw_curves(runs, out_dir, controllers, curves, smooth_episodes, plot_seed_curves,
                                    keep=lambda_figure)
        written += figures + lambda_figure
        notes += more
        stale = os.path.join(out_dir, "curves", "lagrangian.png")
        if not lambda_figure and not controllers and os.path.exists(stale):
            os.remove(stale)
            print(f"collect: removed {stale} (no controller logs a lambda now)", file=sys.stderr)
    if plot_seed_curves is not None:
        from sweep import episode_figures
        try:
            figures, kept, missing = episode_figures.draw_all(evaluated, os.path.join(out_dir, "episodes"),
                                                              controllers)
        except (OSError, ValueError, KeyError) as e:
            raise CollectError(f"episode figures: {e}") from None
        written += figures
        notes += missing
        if not controllers:  # every controller drawn or kept: the folder holds exactly those figures
            for path in remove_stale_figures(os.path.join(out_dir, "episodes"), set(figures) | set(kept)):
                print(f"collect: removed {path} (no run draws it now)", file=sys.stderr)
    if policies_dir:
        written += copy_policies(evaluated, policies_dir)
        for path, run_id, target in stale_policy_copies(evaluated, policies_dir):
            print(f"collect: {path} holds the policy of run {run_id}, copied now as {target}; "
                  f"delete the old copy", file=sys.stderr)
    path = os.path.join(out_dir, "summary.md")
    write_text(path, markdown(summary, read_paper_results(), skipped, notes, optional))
    written.insert(2, path)
    for run_id, reason in skipped:
        print(f"collect: {run_id}: {reason}", file=sys.stderr)
    return written


def main(argv=None):
    """Command line: python3 -m sweep.collect SWEEP_DIR [options] (the module's docstring)."""
    p = argparse.ArgumentParser(prog="python3 -m sweep.collect", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sweep_dir", help="the sweep folder (holds runs/<run_id>/)")
    p.add_argument("--out", help="output folder (default SWEEP_DIR/collected)")
    p.add_argument("--controllers", help="comma-separated labels to plot (default: all)")
    p.add_argument("--curves", help="comma-separated labels drawn together in training_curves.png; every other "
                                    "one in curves/<label>.png beside the first (default: all in one figure)")
    p.add_argument("--smooth", type=int, default=20, help="moving-average window of the curves, in episodes")
    p.add_argument("--policies", help="copy each evaluated run's policy here as <controller>_s<seed>.lcp")
    p.add_argument("--report-as", action="append", default=[], metavar="RUN_ID=CONTROLLER",
                   help="report a run under another controller name than its label (repeatable)")
    a = p.parse_args(argv)
    if a.smooth < 1:
        p.error(f"--smooth must be at least 1, got {a.smooth}")
    report_as = {}
    for item in a.report_as:
        run_id, eq, name = item.partition("=")
        if not eq or not run_id or not name or "," in name or "|" in name:
            p.error(f"--report-as {item!r}: expected RUN_ID=CONTROLLER (no ',' or '|' in the name)")
        report_as[run_id] = name
    controllers = [c for c in a.controllers.split(",") if c] if a.controllers else None
    curves = [c for c in a.curves.split(",") if c] if a.curves else None
    try:
        written = collect(a.sweep_dir, a.out or os.path.join(a.sweep_dir, "collected"), controllers, a.smooth,
                          a.policies, report_as, curves)
    except CollectError as e:
        print(f"collect: error: {e}", file=sys.stderr)
        return 1
    for path in written:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
