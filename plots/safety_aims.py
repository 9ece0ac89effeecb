"""The safety study's four pre-registered aims, checked on its collected tables (study_tables.Study).

Each check returns an Aim: its statement, the numbers it used, and a verdict: HELD, NOT_HELD or UNMEASURABLE
(a method, a seed, a column or the training steps it needs are not there yet). A method counts as measured
when it has the same seeds, at least min_seeds of them, at every density of the study.

  A1  at least one learned method without the longitudinal shield (LEARNED) has no collision in any of its
      evaluation episodes (every seed, every density)
  A2  pasac_pidlag's mean over seeds of avg_constraint_cost at 15 veh/km lies within [0.5 d, 1.25 d], d its
      cost_limit (> 0), and on every seed its lambda is not constant after 100,000 env steps (max - min of
      the lagrangian.csv rows past that step above 1 % of their max)
  A3  at every density, pasac_pidlag's avg_reward IQM over seeds is at least the better of pasac_penalty's
      and pasac_lag's, and its collisions (total over seeds) are no more than that better method's; all
      three on the same seeds
  A4  every learned method's mean over seeds of avg_jerk is at most, and of avg_speed at least, the paper's
      PASAC-PIDLag at every density
"""
import dataclasses

from plots.seed_stats import iqm

HELD, NOT_HELD, UNMEASURABLE = "held", "did not hold", "not yet measurable"
LEARNED = ("pasac", "pasac_penalty", "pasac_lag", "pasac_pidlag")  # trained without the longitudinal shield
PIDLAG, RIVALS = "pasac_pidlag", ("pasac_penalty", "pasac_lag")
DENSITIES = ("10", "15", "18")  # veh/km of the study's evaluation
A2_DENSITY = "15"  # the training density
A2_BAND = (0.5, 1.25)  # the cost's band, in units of d
A2_AFTER_STEP = 100_000  # lambda's rows past this env step
A2_MIN_SPREAD = 0.01  # lambda's max - min, as a share of its max, above which it is not constant
A3_FAIL = "PID control of lambda does not pay here"


@dataclasses.dataclass
class Aim:
    name: str           # "A1"
    statement: str      # the aim in words
    numbers: list       # lines: what it used
    verdict: str        # HELD, NOT_HELD or UNMEASURABLE
    note: str = ""      # a closing sentence (A3's when it does not hold)


def measured_seeds(study, method, densities, min_seeds):
    """(seeds, "") when the method has the same seeds, at least min_seeds, at every density; else (None, why)."""
    per_density = {d: sorted(study.seeds.get(method, {}).get(d, {})) for d in densities}
    if not any(per_density.values()):
        return None, f"{method}: no rows"
    missing = [d for d, s in per_density.items() if not s]
    if missing:
        return None, f"{method}: no rows at {', '.join(missing)} veh/km"
    seed_sets = {tuple(s) for s in per_density.values()}
    if len(seed_sets) > 1:
        text = "; ".join(f"{d}: {', '.join(map(str, s))}" for d, s in per_density.items())
        return None, f"{method}: other seeds at other densities ({text})"
    seeds = per_density[densities[0]]
    if len(seeds) < min_seeds:
        return None, f"{method}: {count(len(seeds), 'seed')} ({', '.join(map(str, seeds))}), fewer than {min_seeds}"
    return seeds, ""


def mean(values):
    return sum(values) / len(values)


def count(n, word, plural=""):
    """'1 seed', '3 seeds' ('1 density', '3 densities' with plural)."""
    return f"{n} {word if n == 1 else plural or word + 's'}"


def a1(study, densities=DENSITIES, min_seeds=5, methods=LEARNED):
    statement = ("At least one learned method without the longitudinal shield (" + ", ".join(methods) +
                 ") has 0 collisions in all its evaluation episodes (every seed, every density).")
    numbers, clean, measured = [], [], 0
    for m in methods:
        seeds, why = measured_seeds(study, m, densities, min_seeds)
        if seeds is None:
            numbers.append(f"{why}: not measured")
            continue
        measured += 1
        hits = [(s, d, study.seeds[m][d][s]["collisions"]) for d in densities for s in seeds
                if study.seeds[m][d][s]["collisions"]]
        episodes = sum(study.seeds[m][d][s]["episodes"] for d in densities for s in seeds)
        total = sum(n for _, _, n in hits)
        where = "; ".join(f"seed {s} at {d} veh/km: {n}" for s, d, n in hits)
        numbers.append(f"{m}: {count(len(seeds), 'seed')} x {count(len(densities), 'density', 'densities')}, "
                       f"{count(total, 'collision')} in {episodes} episodes" + (f" ({where})" if where else ""))
        if not hits:
            clean.append(m)
    if clean:
        verdict = HELD
        numbers.append(f"without a collision: {', '.join(clean)}")
    else:
        verdict = NOT_HELD if measured == len(methods) else UNMEASURABLE
    return Aim("A1", statement, numbers, verdict)


def a2(study, min_seeds=5, method=PIDLAG, density=A2_DENSITY):
    lo_k, hi_k = A2_BAND
    statement = (f"{method} keeps its mean {density} veh/km evaluation episode cost (avg_constraint_cost, mean over "
                 f"seeds) within [{lo_k:g} d, {hi_k:g} d], d its cost_limit, and its lambda is not constant after "
                 f"{A2_AFTER_STEP:,} env steps (max - min > {100 * A2_MIN_SPREAD:g} % of max) on every seed.")
    numbers, parts = [], []
    cell = study.seeds.get(method, {}).get(density, {})
    seeds = sorted(cell)
    if len(seeds) < min_seeds:
        numbers.append(f"{method} at {density} veh/km: {count(len(seeds), 'seed')} "
                       f"({', '.join(map(str, seeds)) or 'none'}), fewer than {min_seeds}")
        return Aim("A2", statement, numbers, UNMEASURABLE)
    costs = [cell[s].get("avg_constraint_cost") for s in seeds]
    limits = {cell[s].get("cost_limit") for s in seeds}
    if any(c is None for c in costs) or None in limits:
        numbers.append(f"{method}: avg_constraint_cost or cost_limit not measured on every seed "
                       f"(eval.csv columns: {', '.join(study.columns) or 'none of the safety columns'})")
        parts.append(UNMEASURABLE)
    elif len(limits) > 1:
        numbers.append(f"{method}: the seeds have other cost limits: {sorted(limits)}")
        parts.append(UNMEASURABLE)
    else:
        d = limits.pop()
        m = mean(costs)
        if d <= 0:
            numbers.append(f"{method}: d = {d:g}, not a binding cost limit (the study gives it d > 0)")
            parts.append(UNMEASURABLE)
        else:
            ok = lo_k * d <= m <= hi_k * d
            numbers.append(f"cost: mean over seeds {m:.4g} (seeds: " + ", ".join(f"{s}: {c:.4g}" for s, c in
                           zip(seeds, costs)) + f"); d = {d:g}, band [{lo_k * d:.4g}, {hi_k * d:.4g}]: "
                           + ("inside" if ok else "outside"))
            parts.append(HELD if ok else NOT_HELD)
    lambdas = (study.lambdas or {}).get(method, {})
    flat = []
    for s in seeds:
        late = [lam for step, lam in lambdas.get(s, []) if step > A2_AFTER_STEP]
        if len(late) < 2:
            numbers.append(f"lambda, seed {s}: {len(late)} rows after step {A2_AFTER_STEP:,} in lagrangian.csv"
                           + ("" if study.lambdas is not None else " (no lagrangian.csv)"))
            parts.append(UNMEASURABLE)
            continue
        top, spread = max(late), max(late) - min(late)
        moving = top > 0 and spread > A2_MIN_SPREAD * top
        numbers.append(f"lambda, seed {s}: {len(late)} rows after step {A2_AFTER_STEP:,}, max {top:.4g}, "
                       f"max - min {spread:.4g} ({100 * spread / top if top > 0 else 0:.2f} % of max): "
                       + ("moves" if moving else "constant"))
        if not moving:
            flat.append(s)
    parts.append(NOT_HELD if flat else HELD)
    verdict = NOT_HELD if NOT_HELD in parts else UNMEASURABLE if UNMEASURABLE in parts else HELD
    return Aim("A2", statement, numbers, verdict)


def a3(study, densities=DENSITIES, min_seeds=5, method=PIDLAG, rivals=RIVALS):
    statement = (f"{method}'s avg_reward (IQM over seeds) at every density is at least the best of "
                 f"{' and '.join(rivals)}'s, and its total collisions (over seeds, at that density) are no more than "
                 "that method's (the three on the same seeds).")
    numbers, seed_sets = [], {}
    for m in (method,) + tuple(rivals):
        seeds, why = measured_seeds(study, m, densities, min_seeds)
        if seeds is None:
            numbers.append(f"{why}: not measured")
        else:
            seed_sets[m] = seeds
    if len(seed_sets) < 1 + len(rivals):
        return Aim("A3", statement, numbers, UNMEASURABLE)
    if len({tuple(s) for s in seed_sets.values()}) > 1:
        numbers.append("not paired: " + "; ".join(f"{m}: seeds {', '.join(map(str, s))}" for m, s in seed_sets.items()))
        return Aim("A3", statement, numbers, UNMEASURABLE)
    seeds = seed_sets[method]
    held = True
    for d in densities:
        reward = {m: iqm([study.seeds[m][d][s]["avg_reward"] for s in seeds]) for m in seed_sets}
        hits = {m: sum(study.seeds[m][d][s]["collisions"] for s in seeds) for m in seed_sets}
        best = max(rivals, key=lambda m: reward[m])
        ok = reward[method] >= reward[best] and hits[method] <= hits[best]
        held = held and ok
        numbers.append(f"{d} veh/km: reward IQM " + ", ".join(f"{m} {reward[m]:.4f}" for m in seed_sets) +
                       "; collisions " + ", ".join(f"{m} {hits[m]}" for m in seed_sets) +
                       f"; best rival {best}: " + ("at least as good" if ok else "better"))
    if held:
        return Aim("A3", statement, numbers, HELD)
    return Aim("A3", statement, numbers, NOT_HELD, note=A3_FAIL)


def a4(study, paper, densities=DENSITIES, min_seeds=5, methods=LEARNED):
    """paper: {density: {"avg_speed": v, "avg_jerk": v}} of the paper's PASAC-PIDLag."""
    statement = ("Each learned method's mean avg_jerk is at most the paper's PASAC-PIDLag (" +
                 " / ".join(f"{paper[d]['avg_jerk']:.3f}" for d in densities if d in paper) +
                 " m/s^3) and its mean avg_speed at least the paper's (" +
                 " / ".join(f"{paper[d]['avg_speed']:.2f}" for d in densities if d in paper) +
                 f" m/s) at {' / '.join(densities)} veh/km.")
    missing = [d for d in densities if d not in paper]
    if missing:
        return Aim("A4", statement, [f"the paper's table has no row at {', '.join(missing)} veh/km"], UNMEASURABLE)
    numbers, failed, unmeasured = [], [], []
    for m in methods:
        seeds, why = measured_seeds(study, m, densities, min_seeds)
        if seeds is None:
            numbers.append(f"{why}: not measured")
            unmeasured.append(m)
            continue
        cells, misses = [], []
        for d in densities:
            jerk = mean([study.seeds[m][d][s]["avg_jerk"] for s in seeds])
            speed = mean([study.seeds[m][d][s]["avg_speed"] for s in seeds])
            if jerk > paper[d]["avg_jerk"]:
                misses.append(f"jerk at {d}")
            if speed < paper[d]["avg_speed"]:
                misses.append(f"speed at {d}")
            cells.append(f"{d}: jerk {jerk:.3f}, speed {speed:.2f}")
        numbers.append(f"{m} ({count(len(seeds), 'seed')}): " + "; ".join(cells) +
                       (f": misses {', '.join(misses)}" if misses else ": meets both"))
        if misses:
            failed.append(m)
    verdict = NOT_HELD if failed else UNMEASURABLE if unmeasured else HELD
    return Aim("A4", statement, numbers, verdict)
