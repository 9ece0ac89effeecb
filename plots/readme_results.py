"""The headline results table of README.md, from the multi-seed study's collected summary.

Reads SUMMARY (results/seeds/summary.csv, as `sweep.sh collect` writes it: the mean over seeds of every metric with
its 95 % bootstrap interval, and the total collisions and episodes) and the paper's table (sweep/paper_results.csv),
and prints one markdown table: a row per controller of ROWS below, each cell the values at 10 / 15 / 18 veh/km on
three lines, the mean over seeds [its 95 % interval] (one seed: its value alone), collisions as totals over all
seeds' episodes, then the paper's two rows.

Usage:
  /usr/bin/python3 -m plots.readme_results [--summary results/seeds/summary.csv] [--paper sweep/paper_results.csv]
      [--write README.md | --check README.md]
Prints the table; --write instead replaces the lines between `<!-- results:begin -->` and `<!-- results:end -->` in the
file with it; --check exits 1 when that block differs from it (what the test does with the committed README).
Exits 2 on bad input (a missing file, column, row or marker).
"""
import argparse
import os
import sys

from plots.table_io import TableError, density_key, number, read_rows

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SUMMARY = os.path.join(ROOT, "results", "seeds", "summary.csv")
PAPER_RESULTS = os.path.join(ROOT, "sweep", "paper_results.csv")
BEGIN = "<!-- results:begin -->"
END = "<!-- results:end -->"
DENSITIES = ("10", "15", "18")

# (controller in summary.csv, what the row is): the study's controllers in the README's order
ROWS = (
    ("recommended", "PASAC-PIDLag, recommended configuration"),
    ("pasac_recommended", "PASAC, the same changes"),
    ("pasac_pidlag", "PASAC-PIDLag, paper settings, mode 0"),
    ("pasac", "PASAC, paper settings, mode 0"),
    ("pasac_pidlag_lcm512", "PASAC-PIDLag, paper settings, mode 512"),
    ("pasac_lcm512", "PASAC, paper settings, mode 512"),
    ("sumo", "SUMO's own driver"),
)
# (controller in paper_results.csv, row label)
PAPER_ROWS = (("paper_pasac_pidlag", "PASAC-PIDLag, the paper"), ("paper_pasac", "PASAC, the paper"))
# (metric, decimals) of the table's value columns
METRICS = (("avg_reward", 3), ("avg_speed", 2), ("avg_jerk", 3))
HEADER = ("| controller | seeds | collisions / episodes | avg reward | avg speed (m/s) | avg jerk (m/s^3) |\n"
          "|---|---|---|---|---|---|\n")


def fmt(value, decimals):
    """value with the given decimals, never "-0.000"."""
    text = f"{value:.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def count(value):
    """An integer count with thousands separators (2000 -> "2,000")."""
    return f"{int(round(value)):,}"


def read_summary(path):
    """{(controller, density): {column: float}} of summary.csv."""
    needed = ["controller", "density", "seeds", "episodes_total", "collisions_total"]
    needed += [f"{m}_{p}" for m, _ in METRICS for p in ("mean", "lo", "hi")]
    cells = {}
    for line, row in read_rows(path, needed, " (is it a summary.csv of `sweep.sh collect`?)"):
        cells[(row["controller"], density_key(row["density"], path, line))] = {
            k: number(path, line, k, row[k]) for k in needed[2:]}
    return cells


def read_paper(path):
    """{(controller, density): ({metric: float, "collision_rate": float}, note)} of the paper's table."""
    needed = ["controller", "density", "collision_rate"] + [m for m, _ in METRICS]
    cells = {}
    for line, row in read_rows(path, needed):
        values = {k: number(path, line, k, row[k]) for k in needed[2:]}
        cells[(row["controller"], density_key(row["density"], path, line))] = (values, row.get("note") or "")
    return cells


def lookup(cells, controller, path):
    """The rows of one controller at every density, or TableError naming the first missing one."""
    for d in DENSITIES:
        if (controller, d) not in cells:
            raise TableError(f"{path}: no row for controller {controller} at {d} veh/km")
    return [cells[(controller, d)] for d in DENSITIES]


def study_row(controller, what, rows):
    seeds = {int(r["seeds"]) for r in rows}
    one = seeds == {1}
    if controller == "sumo":
        seeds_cell = "one run"
    elif len(seeds) == 1:
        seeds_cell = str(seeds.pop())
    else:
        seeds_cell = " / ".join(str(int(r["seeds"])) for r in rows)
    hits = " / ".join(count(r["collisions_total"]) for r in rows)
    episodes = {count(r["episodes_total"]) for r in rows}
    if len(episodes) == 1:
        collisions_cell = f"{hits} of {episodes.pop()} each"
    else:
        collisions_cell = f"{hits} of " + " / ".join(count(r["episodes_total"]) for r in rows)
    cells = []
    for metric, decimals in METRICS:
        lines = []
        for r in rows:
            text = fmt(r[f"{metric}_mean"], decimals)
            if not one:
                text += f" [{fmt(r[f'{metric}_lo'], decimals)}, {fmt(r[f'{metric}_hi'], decimals)}]"
            lines.append(text)
        cells.append("<br>".join(lines))
    return f"| `{controller}` ({what}) | {seeds_cell} | {collisions_cell} | " + " | ".join(cells) + " |\n"


def paper_row(label, rows):
    rates = " / ".join(format(round(values["collision_rate"] * 100, 4), "g") for values, _ in rows) + " %"
    cells = []
    for metric, decimals in METRICS:
        lines = []
        for values, note in rows:
            text = fmt(values[metric], decimals)
            if metric == "avg_jerk" and "sic" in note:
                text += " (sic)"
            lines.append(text)
        cells.append("<br>".join(lines))
    return f"| {label} | paper | {rates} | " + " | ".join(cells) + " |\n"


def table(summary_path=SUMMARY, paper_path=PAPER_RESULTS):
    """The markdown table, header included."""
    summary = read_summary(summary_path)
    paper = read_paper(paper_path)
    text = HEADER
    for controller, what in ROWS:
        text += study_row(controller, what, lookup(summary, controller, summary_path))
    for controller, label in PAPER_ROWS:
        text += paper_row(label, lookup(paper, controller, paper_path))
    return text


def split_block(path):
    """(text before the block, the block, text after it) of a file with the two markers, each on its own line."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError as e:
        raise TableError(f"{path}: cannot read: {e.strerror}") from None
    lines = text.splitlines(keepends=True)
    begins = [i for i, line in enumerate(lines) if line.strip() == BEGIN]
    ends = [i for i, line in enumerate(lines) if line.strip() == END]
    if len(begins) != 1 or len(ends) != 1 or ends[0] < begins[0]:
        raise TableError(f"{path}: needs one line {BEGIN} and, after it, one line {END}")
    b, e = begins[0], ends[0]
    return "".join(lines[:b + 1]), "".join(lines[b + 1:e]), "".join(lines[e:])


def write_block(path, block):
    """Replace the block between the markers of path with block (through a temporary file)."""
    before, _, after = split_block(path)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(before + block + after)
    os.replace(tmp, path)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m plots.readme_results", description=__doc__.split("\n\n")[0])
    ap.add_argument("--summary", default=SUMMARY, help="summary.csv of the study (default results/seeds/summary.csv)")
    ap.add_argument("--paper", default=PAPER_RESULTS, help="the paper's table (default sweep/paper_results.csv)")
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--write", metavar="FILE", help="replace the block between the markers in FILE")
    group.add_argument("--check", metavar="FILE", help="exit 1 when FILE's block differs from the table")
    args = ap.parse_args(argv)
    try:
        text = table(args.summary, args.paper)
        if args.write:
            write_block(args.write, text)
            return 0
        if args.check:
            if split_block(args.check)[1] != text:
                sys.stdout.write(text)
                print(f"readme_results: the block of {args.check} differs from the table above; "
                      f"regenerate it with /usr/bin/python3 -m plots.readme_results --write {args.check}",
                      file=sys.stderr)
                return 1
            return 0
    except TableError as e:
        print(f"readme_results: {e}", file=sys.stderr)
        return 2
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
