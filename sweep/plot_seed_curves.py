"""Training curves of a sweep, one line per controller label: the mean over its seeds of episodic return,
episodic cost, lambda and collision rate against environment steps, with a min-max band over the seeds.

collect draws them (plot_runs) into training_curves.png and curves/<label>.png. Each seed's curve is smoothed
over episodes (plots/plot_training.py's moving average) and interpolated onto a grid of steps that every seed of
the label covers. The return axis is symmetric-log: the early returns of tens of thousands below zero would
flatten the late differences on a linear axis. The cost is the episode's TTC cost steps: episodes.csv's ttc_cost
where it has that column (its cost is then the cost the method constrains), else its cost. Evaluation-only runs
have no training to draw.
"""
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FuncFormatter, NullLocator  # noqa: E402

from plots.plot_training import read_csv, smooth  # noqa: E402

GRID_POINTS = 300  # steps on each label's common grid
# Symlog axes: (|value| below which the axis is linear, tick step there, share of the axis it gets).
SYMLOG = {"return": (100.0, 25.0, 2.5), "cost": (10.0, 2.0, 2.0), "collision": (10.0, 2.0, 2.0)}
PANELS = [("return", "episodic return (linear within +-100)"),
          ("cost", "episodic cost, TTC < 2.7 s steps (linear below 10)"),
          ("lambda", "lambda (log scale)"), ("collision", "collision rate, % (linear below 10)")]  # (key, y label)


def seed_curves(train_dir, smooth_episodes):
    """One seed's curves: {key: (steps, values)} for return, cost, collision (% , smoothed over episodes)
    and lambda (progress.csv rows with lambda > 0; absent for PASAC). Raises ValueError without episodes."""
    path = os.path.join(train_dir, "episodes.csv")
    # Episodes a bridge failure cut short (interrupted = 1) ended neither normally nor in a collision.
    eps = [e for e in read_csv(path) if e.get("interrupted", "0") != "1"]
    parsed = []  # (step, return, cost, collided) per finished episode
    cost_column = "ttc_cost" if eps and "ttc_cost" in eps[0] else "cost"
    for index, e in enumerate(eps):
        try:
            parsed.append((int(e["global_step"]), float(e["return"]), float(e[cost_column]),
                           float(e["collided"])))
        except (KeyError, TypeError, ValueError) as err:  # TypeError: a short row
            if index == len(eps) - 1:  # the line the trainer is writing right now
                break
            raise ValueError(f"{path}: episode row {index + 1}: bad or missing column: {err}") from None
    if not parsed:
        raise ValueError(f"{path} has no finished episodes")
    steps = [p[0] for p in parsed]
    curves = {"return": (steps, smooth([p[1] for p in parsed], smooth_episodes)),
              "cost": (steps, smooth([p[2] for p in parsed], smooth_episodes)),
              "collision": (steps, smooth([100.0 * p[3] for p in parsed], smooth_episodes))}
    progress = os.path.join(train_dir, "progress.csv")
    if os.path.exists(progress):
        lam = []
        for r in read_csv(progress):
            try:
                step, value = int(r["global_step"]), float(r.get("lagrangian/lambda", ""))
            except (KeyError, TypeError, ValueError):  # no lambda (PASAC: nan) or a line still being written
                continue
            if math.isfinite(value) and value > 0:
                lam.append((step, value))
        if lam:
            curves["lambda"] = ([s for s, _ in lam], [v for _, v in lam])
    return curves


def on_grid(seeds, key):
    """(grid, mean, low, high) of curve `key` over the seeds that have it, on the steps all of them cover;
    None when no seed has it or their step ranges do not overlap."""
    have = [c[key] for c in seeds if key in c]
    if not have:
        return None
    start, stop = max(x[0] for x, _ in have), min(x[-1] for x, _ in have)
    if stop <= start:
        return None
    grid = np.linspace(start, stop, GRID_POINTS)
    values = np.array([np.interp(grid, x, y) for x, y in have])
    return grid, values.mean(axis=0), values.min(axis=0), values.max(axis=0)


def symlog_axis(ax, linear_range, step, linear_share):
    """Makes ax's y axis symmetric-log, linear within +-linear_range with ticks every `step` there and
    at the powers of ten outside, all labelled as plain numbers."""
    ax.set_yscale("symlog", linthresh=linear_range, linscale=linear_share)
    low, high = ax.get_ylim()
    ticks = [t for t in np.arange(-linear_range, linear_range + step / 2, step) if low <= t <= high]
    data = [y for line in ax.lines for y in line.get_ydata()]
    if data and min(data) >= 0:  # a non-negative quantity: no room for the negative side
        low = -step / 2
    extent = max(-low, high)
    multiples = (1, 3) if extent < 100 * linear_range else (1,)  # 1-3 ticks over a short log range
    decade = linear_range
    while decade <= extent:
        ticks += [t for m in multiples for t in (-m * decade, m * decade) if abs(t) > linear_range and low <= t <= high]
        decade *= 10
    ticks += [t for t in (-linear_range, linear_range) if low <= t <= high]
    ax.set_yticks(sorted(set(ticks)))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.0f}" if abs(v) >= 1 or v == 0 else f"{v:g}"))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.set_ylim(low, high)


def legend_text(label, seeds, unfinished=0, left_out=0):
    """The legend entry of a label: its seed count, how many of the drawn runs still train or evaluate,
    and how many such runs were left out because finished seeds of the label are drawn."""
    text = f"{label} ({len(seeds)} seed{'s' * (len(seeds) > 1)}"
    if left_out:
        return text + f"; {left_out} more still running, not drawn)"
    return text + (f", {unfinished} still running)" if unfinished else ")")


def plot_groups(groups, out_png, title="Training, mean over seeds (band: min-max)", legends=None):
    """Draws {label: [seed curves]} into out_png, one colour per label in every panel; legends: {label:
    legend entry} (default: legend_text of its seeds)."""
    fig, axes = plt.subplots(2, 2, figsize=(13, 8.5), sharex=True)
    panel_axes = dict(zip([k for k, _ in PANELS], axes.flat))
    for index, (label, seeds) in enumerate(groups.items()):
        color = f"C{index % 10}"
        for key, _ in PANELS:
            curve = on_grid(seeds, key)
            if curve is None:
                continue
            grid, mean, low, high = curve
            ax = panel_axes[key]
            ax.plot(grid, mean, color=color, lw=1.4, label=(legends or {}).get(label) or legend_text(label, seeds))
            ax.fill_between(grid, low, high, color=color, alpha=0.18, lw=0)
    for key, ylabel in PANELS:
        ax = panel_axes[key]
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    for key, (linear_range, step, linear_share) in SYMLOG.items():
        symlog_axis(panel_axes[key], linear_range, step, linear_share)
    panel_axes["return"].axhline(0.0, color="k", lw=0.6)
    if panel_axes["lambda"].lines:
        panel_axes["lambda"].set_yscale("log")
    else:
        panel_axes["lambda"].text(0.5, 0.5, "no lambda (PASAC only)", ha="center",
                                  transform=panel_axes["lambda"].transAxes)
    panel_axes["return"].legend(fontsize=8, loc="lower right")
    for ax in axes[1]:
        ax.set_xlabel("environment steps")
    fig.suptitle(title)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(out_png)), exist_ok=True)
    tmp = out_png + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, out_png)


def plot_runs(runs, out_png, controllers=None, smooth_episodes=20, title=None):
    """Plots the runs (sweep.runs.Run) grouped by label, only `controllers` if given (in that order), into
    out_png (title: the figure's, default "Training, mean over seeds ..."). A label with finished runs is
    drawn from those alone (a run still training would cut the common grid short), one with none from its
    runs as far as they got; the legend counts both. Returns (labels plotted, [(run_id, reason)] of runs
    without curves); writes nothing when no run has curves. Raises ValueError for a label in `controllers`
    that no run has."""
    labels = sorted({r.controller for r in runs})
    if controllers:
        unknown = [c for c in controllers if c not in labels]
        if unknown:
            raise ValueError(f"--controllers: no run has label {', '.join(unknown)} (labels: {', '.join(labels)})")
        labels = list(dict.fromkeys(controllers))
    finished, running, missing = {}, {}, []  # label -> [seed curves]
    for run in sorted(runs, key=lambda r: (r.controller, r.seed is not None, r.seed or 0)):
        if run.controller not in labels or run.kind != "policy":
            continue
        if not os.path.exists(os.path.join(run.train_dir(), "episodes.csv")):
            missing.append((run.run_id, "no train/episodes.csv"))
            continue
        try:
            curves = seed_curves(run.train_dir(), smooth_episodes)
        except (OSError, ValueError) as e:  # named relative to the run folder: the report lies beside it
            missing.append((run.run_id, str(e).replace(run.path + os.sep, "")))
            continue
        (running if run.unfinished() else finished).setdefault(run.controller, []).append(curves)
    groups, legends = {}, {}
    for label in labels:
        done, going = finished.get(label, []), running.get(label, [])
        if done or going:
            groups[label] = done or going
            legends[label] = legend_text(label, groups[label], 0 if done else len(going), len(going) if done else 0)
    if groups:
        plot_groups(groups, out_png, legends=legends, **({"title": title} if title else {}))
    return list(groups), missing
