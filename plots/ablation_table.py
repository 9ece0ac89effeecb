"""The ablations of a sweep against their reference, seed by seed: what each left-out change costs or buys.

Reads SEEDS_DIR/eval.csv (one row per controller, seed and density, as `sweep.sh collect` writes it). An
ablation is the reference configuration with one change left out, trained with the same seeds, so each of
its seeds is compared with the reference's run of the same seed: a difference of the same sign on every
seed is an effect of the change, not of the seed. Per ablation and density the table gives

  collisions  the ablation's collisions over all its seeds' episodes, and the reference's on the same seeds
  reward, speed, jerk
              the ablation's mean over its seeds, then in brackets the mean difference to the reference on
              the same seeds and each seed's difference (ablation - reference)

and the reference's rows give its mean over all its seeds with its lowest and highest seed: a training run
soon forgets its seed, so one seed's difference is to be read against that spread.

A seed of the ablation that the reference has not (yet) got is left out of the comparison and named.

Usage:
  /usr/bin/python3 -m plots.ablation_table results/seeds [--reference recommended]
      [--ablations recommended_no_lag,recommended_cap01] [--out results/seeds/ablations.md]
By default the ablations are the controllers named <reference>_no_<change>. Prints the markdown (and writes
it to --out); exits 2 on bad input.
"""
import argparse
import os
import sys

from plots.table_io import TableError, collisions, density_key, emit, number, read_rows

METRICS = (("avg_reward", "avg reward", 3), ("avg_speed", "avg speed (m/s)", 2), ("avg_jerk", "avg jerk (m/s^3)", 3))


def read_eval(path):
    """{controller: {density: {seed: {"collisions", "episodes", metric: value}}}} of eval.csv."""
    needed = ["controller", "seed", "density", "episodes", "collision_rate"] + [m for m, _, _ in METRICS]
    table = {}
    for line, row in read_rows(path, needed):
        values = {m: number(path, line, m, row[m]) for m, _, _ in METRICS}
        values["collisions"], values["episodes"] = collisions(path, line, row)
        density = density_key(row["density"], path, line)
        seed = row["seed"].strip()
        by_seed = table.setdefault(row["controller"], {}).setdefault(density, {})
        if seed in by_seed:
            raise TableError(f"{path}:{line}: a second row of {row['controller']} seed {seed} at {density} veh/km")
        by_seed[seed] = values
    return table


def signed(value, digits):
    """'+0.012' / '-0.012'; a difference that rounds to zero is '+0.000', never '-0.000'."""
    rounded = round(value, digits)
    return f"{rounded if rounded != 0 else 0.0:+.{digits}f}"


def seed_order(seed):
    """Sort key: numeric seeds by value, then any others by text."""
    return (0, int(seed), "") if seed.isdigit() else (1, 0, seed)


def ablation_rows(table, reference, ablation, path):
    """(markdown rows, [unpaired seeds]) of one ablation against the reference."""
    if ablation not in table:
        raise TableError(f"{path}: no rows of {ablation} (controllers: {', '.join(sorted(table))})")
    rows, unpaired = [], set()
    for density in sorted(table[ablation], key=float):
        ours = table[ablation][density]
        theirs = table[reference].get(density, {})
        seeds = sorted((s for s in ours if s in theirs), key=seed_order)
        unpaired.update(s for s in ours if s not in theirs)
        if not seeds:
            continue
        hits = sum(ours[s]["collisions"] for s in seeds)
        ref_hits = sum(theirs[s]["collisions"] for s in seeds)
        episodes = sum(ours[s]["episodes"] for s in seeds)
        ref_episodes = sum(theirs[s]["episodes"] for s in seeds)
        cells = [f"`{ablation}`", density, ", ".join(seeds),
                 f"{hits} / {episodes} (reference {ref_hits} / {ref_episodes})"]
        for metric, _, digits in METRICS:
            mean = sum(ours[s][metric] for s in seeds) / len(seeds)
            diffs = [ours[s][metric] - theirs[s][metric] for s in seeds]
            text = f"{mean:.{digits}f} ({signed(sum(diffs) / len(diffs), digits)}"
            if len(diffs) > 1:
                text += "; " + ", ".join(signed(d, digits) for d in diffs)
            cells.append(text + ")")
        rows.append(cells)
    return rows, sorted(unpaired, key=seed_order)


def reference_row(by_seed, reference, density):
    """The reference over all its seeds at a density: mean [lowest, highest seed], for the spread a seed has."""
    seeds = sorted(by_seed, key=seed_order)
    cells = [f"`{reference}` (all its seeds)", density, ", ".join(seeds),
             f"{sum(v['collisions'] for v in by_seed.values())} / {sum(v['episodes'] for v in by_seed.values())}"]
    for metric, _, digits in METRICS:
        values = [by_seed[s][metric] for s in seeds]
        cells.append(f"{sum(values) / len(values):.{digits}f} [{min(values):.{digits}f}, {max(values):.{digits}f}]")
    return cells


def ablation_table(seeds_dir, reference, ablations=None):
    """The markdown table of the ablations (default: every <reference>_no_* controller) against the reference."""
    path = os.path.join(seeds_dir, "eval.csv")
    table = read_eval(path)
    if reference not in table:
        raise TableError(f"{path}: no rows of the reference {reference} (controllers: {', '.join(sorted(table))})")
    if ablations is None:
        ablations = sorted(c for c in table if c.startswith(reference + "_no_"))
        if not ablations:
            raise TableError(f"{path}: no controller named {reference}_no_<change>; name them with --ablations")
    header = ["ablation", "density (veh/km)", "seeds", "collisions"] + [title for _, title, _ in METRICS]
    lines = [f"# The ablations of `{reference}`", "",
             "Each ablation against the reference's runs of the same seeds. Collisions: totals over those seeds' "
             "episodes. Other cells: the ablation's mean over its seeds (the mean difference ablation - reference; "
             "each seed's difference). The reference's own rows: its mean over all its seeds [its lowest, highest seed], "
             "the spread that one seed's difference is to be read against.", "",
             "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for density in sorted(table[reference], key=float):
        lines.append("| " + " | ".join(reference_row(table[reference][density], reference, density)) + " |")
    notes = []
    for ablation in ablations:
        rows, unpaired = ablation_rows(table, reference, ablation, path)
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        if unpaired:
            notes.append(f"`{ablation}` seed(s) {', '.join(unpaired)}: no run of `{reference}` with that seed, "
                         "left out.")
    if notes:
        lines += [""] + notes
    return "\n".join(lines) + "\n"


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m plots.ablation_table", description=__doc__.split("\n\n")[0])
    p.add_argument("seeds_dir", help="the collected tables' folder (eval.csv), e.g. results/seeds")
    p.add_argument("--reference", default="recommended", help="the configuration the ablations leave a change out of")
    p.add_argument("--ablations", help="comma-separated controllers to compare (default: <reference>_no_*)")
    p.add_argument("--out", help="also write the markdown here")
    a = p.parse_args(argv)
    ablations = [x.strip() for x in a.ablations.split(",") if x.strip()] if a.ablations else None
    try:
        text = ablation_table(a.seeds_dir, a.reference, ablations)
    except TableError as e:
        print(f"ablation_table: error: {e}", file=sys.stderr)
        return 2
    emit(text, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
