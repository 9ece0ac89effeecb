"""collect's curves/lagrangian.png: lambda and Jc against environment steps, one colour per controller, the
median over its seeds with the interquartile band (25 to 75 %), on the steps every seed covers. The Jc panel
marks each controller's cost limit d (dashed) where it is above 0.
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

GRID_POINTS = 300  # steps on each controller's common grid
BAND = (25.0, 50.0, 75.0)  # percentiles over seeds: band low, line, band high
TITLE = "Lagrange multiplier, median over seeds (band: interquartile range, 25-75 %)"


def on_grid(seed_rows, column):
    """(grid, low, median, high) of column (1: lambda, 2: Jc) over the seeds, on the steps all of them cover;
    None when a seed lacks the column or their step ranges do not overlap."""
    curves = []
    for rows in seed_rows:
        points = [(r[0], r[column]) for r in rows if r[column] is not None]
        if len(points) < 2:
            return None
        curves.append(points)
    start, stop = max(c[0][0] for c in curves), min(c[-1][0] for c in curves)
    if stop <= start:
        return None
    grid = np.linspace(start, stop, GRID_POINTS)
    values = np.array([np.interp(grid, [p[0] for p in c], [p[1] for p in c]) for c in curves])
    low, mid, high = np.percentile(values, BAND, axis=0)
    return grid, low, mid, high


def plot(curves, limits, out_png, title=TITLE):
    """Draws {controller: {seed: [(step, lambda, Jc)]}} into out_png; limits: {controller: d or None}.
    Returns the controllers drawn (those whose seeds overlap in steps); writes nothing when none is."""
    fig, (ax_lam, ax_jc) = plt.subplots(2, 1, figsize=(11, 8), sharex=True)
    drawn, positive = [], True
    for index, (controller, seeds) in enumerate(curves.items()):
        color = f"C{index % 10}"
        rows = list(seeds.values())
        lam = on_grid(rows, 1)
        if lam is None:
            continue
        drawn.append(controller)
        n = len(rows)
        label = f"{controller} ({n} seed{'s' * (n > 1)})"
        grid, low, mid, high = lam
        positive = positive and bool(low.min() > 0)
        ax_lam.plot(grid, mid, color=color, lw=1.4, label=label)
        ax_lam.fill_between(grid, low, high, color=color, alpha=0.2, lw=0)
        jc = on_grid(rows, 2)
        if jc is not None:
            grid, low, mid, high = jc
            ax_jc.plot(grid, mid, color=color, lw=1.4, label=label)
            ax_jc.fill_between(grid, low, high, color=color, alpha=0.2, lw=0)
        d = limits.get(controller)
        if d is not None and d > 0:
            ax_jc.axhline(d, color=color, lw=1.0, ls="--", label=f"{controller}: d = {d:g}")
    if not drawn:
        plt.close(fig)
        return []
    if positive:
        ax_lam.set_yscale("log")
    else:  # a lambda of 0 (before the first update, or a method that keeps it there)
        ax_lam.set_yscale("symlog", linthresh=1e-3)
    ax_lam.set_ylabel("lambda" + (" (log scale)" if positive else " (linear below 0.001)"))
    ax_jc.set_ylabel("Jc: cost estimate lambda follows (dashed: d)")
    ax_jc.set_xlabel("environment steps")
    for ax in (ax_lam, ax_jc):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle(title)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(out_png)), exist_ok=True)
    tmp = out_png + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, out_png)
    return drawn
