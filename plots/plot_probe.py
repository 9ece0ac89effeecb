"""Response curves of policies from `agent probe --sweep` tables: the actor's acceleration and lane-change probability
against one swept state entry, one line per value of a second one.

Each table is one policy probed on the same traced state (`agent probe --policy P --trace T --episode E --step S
--sweep X=... [--sweep GROUP=...]`). The figure has one column per policy: the deterministic acceleration the
actor commands (accel_actor_mps2, before any shield) on top, the probability it gives a lane change (p_change,
before the mask) below.

usage: /usr/bin/python3 -m plots.plot_probe --x d_F0 [--group d_R1] --out FIG.png LABEL=PROBE_CSV [LABEL=PROBE_CSV ...]
"""
import argparse
import sys

from plots.table_io import TableError, number, read_rows

UNITS = {"v": "m/s", "d": "m", "a": "m/s^2"}  # by the first letter of a state entry's name


def read_curves(path, x, group=None):
    """{group value (None without a group): [(x, accel_actor_mps2, p_change), ...] in x order} of a probe table."""
    wanted = [x, "accel_actor_mps2", "p_change"] + ([group] if group else [])
    curves = {}
    for line, row in read_rows(path, wanted, " (a table of agent probe?)"):
        key = number(path, line, group, row[group]) if group else None
        point = (number(path, line, x, row[x]), number(path, line, "accel_actor_mps2", row["accel_actor_mps2"]),
                 number(path, line, "p_change", row["p_change"]))
        curves.setdefault(key, []).append(point)
    if not curves:
        raise TableError(f"{path}: no rows")
    for key, points in curves.items():
        points.sort()
        if len({p[0] for p in points}) < 2:
            where = f" at {group} = {key:g}" if group else ""
            raise TableError(f"{path}: {x} takes one value{where}: sweep it (agent probe --sweep {x}=FROM:TO:COUNT)")
    return curves


def axis_label(name):
    """A state entry's name with its unit."""
    return f"{name} ({UNITS.get(name[0], '')})"


def plot(tables, x, group, out):
    """Draws [(label, curves)] side by side and saves the figure to out."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, len(tables), figsize=(4.2 * len(tables), 6.4), sharex=True, sharey="row", squeeze=False)
    for k, (label, curves) in enumerate(tables):
        keys = sorted(curves, key=lambda g: (g is None, g))
        colours = plt.cm.viridis([i / max(1, len(keys) - 1) for i in range(len(keys))])
        for key, colour in zip(keys, colours):
            xs, accel, p_change = zip(*curves[key])
            name = f"{group} = {key:g}" if group else None
            axes[0][k].plot(xs, accel, color=colour, label=name)
            axes[1][k].plot(xs, p_change, color=colour, label=name)
        axes[0][k].set_title(label)
        axes[0][k].axhline(0.0, color="grey", linewidth=0.5)
        axes[1][k].set_xlabel(axis_label(x))
        axes[1][k].set_ylim(-0.02, 1.02)
    axes[0][0].set_ylabel("actor's acceleration (m/s^2)")
    axes[1][0].set_ylabel("lane-change probability")
    if group:
        axes[0][-1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(prog="python3 -m plots.plot_probe", description=__doc__.splitlines()[0])
    parser.add_argument("--x", required=True, help="the swept state entry on the x axis, e.g. d_F0")
    parser.add_argument("--group", help="a second swept state entry: one line per value, e.g. d_R1")
    parser.add_argument("--out", required=True, help="figure to write (.png)")
    parser.add_argument("tables", nargs="+", metavar="LABEL=PROBE_CSV", help="a policy's label and its probe table")
    args = parser.parse_args(argv)
    tables = []
    for item in args.tables:
        label, sep, path = item.partition("=")
        if not sep or not label or not path:
            raise TableError(f"{item!r}: expected LABEL=PROBE_CSV")
        tables.append((label, read_curves(path, args.x, args.group)))
    plot(tables, args.x, args.group, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except (TableError, OSError) as e:
        sys.exit(f"plot_probe.py: {e}")
