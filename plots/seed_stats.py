"""Statistics for a handful of seeds: the interquartile mean, its stratified-bootstrap interval, an exact paired
sign-flip permutation test and Holm's step-down correction.

- IQM: the mean of the middle half of the values, floor(n / 4) cut at each end (the 25 % trimmed mean, as
  rliable computes it); for n < 4 nothing is cut and it is the mean.
- Stratified bootstrap: each stratum (a method's seeds) is resampled with replacement within itself, the
  statistic is taken over the resampled strata together, and the interval is the percentile interval of those
  resamples. The RNG is NumPy's default_rng seeded with [rng_seed, n], so an interval depends on its own
  values alone.
- Sign-flip test: for paired differences d_1..d_n (the same seed under two methods), under the null hypothesis
  each d_i is as likely to be -d_i; the two-sided p-value is the share of the 2^n sign assignments whose
  |sum| is at least the observed |sum|, all of them for n <= EXACT_MAX_PAIRS, else a Monte Carlo over
  MONTE_CARLO_FLIPS random assignments, p = (1 + hits) / (1 + draws).
- Holm: the p-values sorted ascending, the k-th (from 1) compared with alpha / (m - k + 1), rejecting up to
  the first that is above.
"""
import numpy as np

BOOTSTRAP_RESAMPLES = 50_000  # resamples per interval
BOOTSTRAP_SEED = 20_240_101  # first word of each interval's RNG seed
LEVEL = 0.95  # coverage of the percentile interval
EXACT_MAX_PAIRS = 16  # up to this many pairs the test enumerates every sign assignment
MONTE_CARLO_FLIPS = 100_000  # random sign assignments beyond that
TOLERANCE = 1e-12  # relative: a flipped sum this close to the observed one counts as reaching it


def iqm(values):
    """The interquartile mean of a non-empty sequence."""
    x = np.sort(np.asarray(values, dtype=float))
    if x.size == 0:
        raise ValueError("iqm of no values")
    cut = x.size // 4
    return float(x[cut:x.size - cut].mean())


def _iqm_rows(samples):
    """The IQM of each row of a 2-D array."""
    x = np.sort(samples, axis=1)
    cut = x.shape[1] // 4
    return x[:, cut:x.shape[1] - cut].mean(axis=1)


def stratified_bootstrap(strata, resamples=BOOTSTRAP_RESAMPLES, rng_seed=BOOTSTRAP_SEED, level=LEVEL):
    """(lo, hi): the percentile interval of the IQM over the strata (lists of values, each resampled with
    replacement within itself) taken together."""
    strata = [np.asarray(s, dtype=float) for s in strata]
    if not strata or any(s.size == 0 for s in strata):
        raise ValueError("stratified_bootstrap needs non-empty strata")
    n = sum(s.size for s in strata)
    rng = np.random.default_rng([rng_seed, n])
    parts = [s[rng.integers(0, s.size, size=(resamples, s.size))] for s in strata]
    stats = _iqm_rows(np.concatenate(parts, axis=1))
    tail = 100.0 * (1.0 - level) / 2.0
    lo, hi = np.percentile(stats, [tail, 100.0 - tail])
    return float(lo), float(hi)


def sign_flip_p(differences, rng_seed=BOOTSTRAP_SEED):
    """Two-sided p-value of the paired sign-flip test of the differences (see the module's text); 1.0 for
    none."""
    d = np.asarray(differences, dtype=float)
    n = d.size
    if n == 0:
        return 1.0
    observed = abs(d.sum())
    reach = observed - TOLERANCE * max(1.0, observed)
    if n <= EXACT_MAX_PAIRS:
        codes = np.arange(2 ** n, dtype=np.int64)[:, None] >> np.arange(n, dtype=np.int64)
        signs = 1.0 - 2.0 * (codes & 1)
        return float(np.mean(np.abs(signs @ d) >= reach))
    rng = np.random.default_rng([rng_seed, n])
    signs = rng.choice([-1.0, 1.0], size=(MONTE_CARLO_FLIPS, n))
    hits = int(np.sum(np.abs(signs @ d) >= reach))
    return (1 + hits) / (1 + MONTE_CARLO_FLIPS)


def smallest_p(n):
    """The smallest two-sided p-value the exact test can give with n pairs (2 / 2^n; 1 for n = 0)."""
    return 1.0 if n == 0 else min(1.0, 2.0 / 2 ** n)


def holm(p_values, alpha=0.05):
    """[True where Holm's step-down rejects at family-wise alpha], in the order of p_values."""
    order = sorted(range(len(p_values)), key=lambda i: p_values[i])
    m = len(p_values)
    rejected = [False] * m
    for rank, i in enumerate(order):
        if p_values[i] > alpha / (m - rank):
            break
        rejected[i] = True
    return rejected
