"""Means over seeds and their percentile bootstrap intervals, as collect's summary gives them.

The seeds of one (controller, density) cell are resampled with replacement BOOTSTRAP_RESAMPLES times with a
random.Random fixed by the number of seeds and BOOTSTRAP_SEED, so that a cell's interval depends on its own
values only and the same runs give the same file. Standard library only.
"""
import functools
import math
import random

BOOTSTRAP_RESAMPLES = 10_000  # resamples of the seeds per (controller, density)
BOOTSTRAP_LEVEL = 0.95  # coverage of the percentile interval
BOOTSTRAP_SEED = 20_240_101  # RNG seed of the resamples (mixed with the number of seeds)


def mean_of(values):
    """Mean of a non-empty list, exact for equal values and clamped into [min, max]."""
    low, high = min(values), max(values)
    if low == high:
        return low
    return min(max(math.fsum(values) / len(values), low), high)


def quantile(sorted_values, q):
    """The q-quantile (0..1) of sorted values, interpolated linearly between order statistics."""
    position = q * (len(sorted_values) - 1)
    below = math.floor(position)
    above = min(below + 1, len(sorted_values) - 1)
    weight = position - below
    return sorted_values[below] + weight * (sorted_values[above] - sorted_values[below])


@functools.lru_cache(maxsize=64)
def resample_draws(n, rng_seed=BOOTSTRAP_SEED, resamples=BOOTSTRAP_RESAMPLES):
    """The bootstrap's resamples of n seeds: `resamples` tuples of n indices drawn with replacement, fixed
    by (n, rng_seed), so a cell's interval depends on its own values only."""
    rng = random.Random(rng_seed * 1_000_003 + n)
    indices = range(n)
    return tuple(tuple(rng.choices(indices, k=n)) for _ in range(resamples))


def bootstrap_intervals(columns, rng_seed=BOOTSTRAP_SEED, resamples=BOOTSTRAP_RESAMPLES, level=BOOTSTRAP_LEVEL):
    """Percentile bootstrap intervals (lo, hi) of the mean of each column; all columns are resampled with
    the same draws of seeds (rows), so the columns stay paired. Columns are equally long, non-empty."""
    n = len(columns[0])
    if n == 0 or any(len(c) != n for c in columns):
        raise ValueError("bootstrap_intervals needs non-empty columns of equal length")
    draws = resample_draws(n, rng_seed, resamples)
    tail = (1.0 - level) / 2.0
    intervals = []
    for column in columns:
        low, high = min(column), max(column)
        if low == high:
            intervals.append((low, low))
            continue
        pick = column.__getitem__
        sample = sorted([sum(map(pick, draw)) / n for draw in draws])
        lo = min(max(quantile(sample, tail), low), high)
        hi = min(max(quantile(sample, 1.0 - tail), low), high)
        intervals.append((lo, hi))
    return intervals


def bootstrap_interval(values, rng_seed=BOOTSTRAP_SEED, resamples=BOOTSTRAP_RESAMPLES, level=BOOTSTRAP_LEVEL):
    """Percentile bootstrap interval (lo, hi) of the mean of one list of values, reproducible by rng_seed."""
    return bootstrap_intervals([list(values)], rng_seed, resamples, level)[0]
