#!/usr/bin/python3
"""Training curves (the paper's figure 2): episodic return, episodic cost, lambda and collision rate
against environment steps, one line per run.

usage: /usr/bin/python3 -m plots.plot_training --run LABEL=runs/NAME [--run LABEL=runs/NAME ...]
                                              --out results/training_curves.png [--smooth 20]
Each run folder holds episodes.csv (one row per finished training episode) and progress.csv.
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def smooth(values, window):
    """Trailing moving average over `window` points."""
    out, acc = [], []
    for v in values:
        acc.append(v)
        if len(acc) > window:
            acc.pop(0)
        out.append(sum(acc) / len(acc))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run", action="append", required=True, help="LABEL=RUN_DIR (repeatable)")
    p.add_argument("--out", required=True, help="PNG file to write")
    p.add_argument("--smooth", type=int, default=20, help="moving-average window, in episodes")
    a = p.parse_args()

    fig, axes = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
    (ax_ret, ax_cost), (ax_lam, ax_col) = axes
    for index, spec in enumerate(a.run):
        color = f"C{index}"  # one colour per run in every panel
        label, _, run_dir = spec.partition("=")
        if not run_dir:
            raise SystemExit(f"--run expects LABEL=RUN_DIR, got {spec!r}")
        # Episodes a bridge failure cut short (interrupted = 1) ended neither normally nor in a collision.
        eps = [e for e in read_csv(os.path.join(run_dir, "episodes.csv")) if e.get("interrupted", "0") != "1"]
        if not eps:
            raise SystemExit(f"{run_dir}/episodes.csv has no episodes")
        x = [int(e["global_step"]) for e in eps]
        ax_ret.plot(x, smooth([float(e["return"]) for e in eps], a.smooth), label=label, color=color)
        ax_cost.plot(x, smooth([float(e["cost"]) for e in eps], a.smooth), label=label, color=color)
        ax_col.plot(x, smooth([float(e["collided"]) for e in eps], a.smooth), label=label, color=color)
        prog = read_csv(os.path.join(run_dir, "progress.csv"))
        lam = [(int(r["global_step"]), float(r["lagrangian/lambda"])) for r in prog
               if r.get("lagrangian/lambda", "") not in ("", "nan") and float(r["lagrangian/lambda"]) > 0]
        if lam:
            ax_lam.plot([s for s, _ in lam], [v for _, v in lam], label=label, color=color)
    ax_ret.set_ylabel("episodic return (all five terms)")
    ax_cost.set_ylabel("episodic cost (TTC < 2.7 s steps)")
    ax_lam.set_ylabel("lambda (log scale)")
    ax_lam.set_yscale("log")
    ax_col.set_ylabel(f"collision rate ({a.smooth}-episode mean)")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
        ax.legend()
    for ax in axes[1]:
        ax.set_xlabel("environment steps")
    fig.suptitle("Training at 15 veh/km")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
