#!/usr/bin/python3
"""plots/seed_stats.py: the IQM, the stratified bootstrap, the sign-flip test and Holm's correction on small cases
whose answers are known."""
import itertools
import random
import unittest

from plots import seed_stats


class IqmTest(unittest.TestCase):
    def test_the_middle_half(self):
        self.assertEqual(seed_stats.iqm([100, 1, 3, 2, 4]), 3.0)  # one cut at each end of 5
        self.assertEqual(seed_stats.iqm([1, 2, 30]), 11.0)  # below 4 values: the mean
        self.assertEqual(seed_stats.iqm([-50, 1, 2, 3, 4, 5, 6, 90]), 3.5)  # two cut at each end of 8
        self.assertEqual(seed_stats.iqm([0.25]), 0.25)
        with self.assertRaises(ValueError):
            seed_stats.iqm([])


class BootstrapTest(unittest.TestCase):
    def test_the_interval_holds_the_iqm(self):
        rng = random.Random(5)
        cases = [[0.0, 1.0], [0.01, 0.02, 0.04, 0.03, 0.2], [14.2, 14.9, 15.1, 14.3, 14.8], [-40.0, 3, 5, 4, 6, 2]]
        cases += [[rng.gauss(0, 1) for _ in range(rng.randrange(2, 10))] for _ in range(15)]
        for values in cases:
            lo, hi = seed_stats.stratified_bootstrap([values])
            self.assertLessEqual(lo, seed_stats.iqm(values), values)
            self.assertLessEqual(seed_stats.iqm(values), hi, values)
            self.assertLessEqual(min(values), lo)
            self.assertLessEqual(hi, max(values))

    def test_identical_seeds_collapse_and_the_same_values_give_the_same_interval(self):
        self.assertEqual(seed_stats.stratified_bootstrap([[0.3] * 5]), (0.3, 0.3))
        values = [0.1, 0.5, 0.2, 0.9, 0.4]
        self.assertEqual(seed_stats.stratified_bootstrap([values]), seed_stats.stratified_bootstrap([values]))
        rng = random.Random(2)
        spread = [rng.gauss(0, 1) for _ in range(9)]
        self.assertNotEqual(seed_stats.stratified_bootstrap([spread], rng_seed=1),
                            seed_stats.stratified_bootstrap([spread], rng_seed=2))

    def test_strata_are_resampled_within_themselves(self):
        # Two strata of constant values: every resample holds 3 of each, so the IQM never moves.
        lo, hi = seed_stats.stratified_bootstrap([[0.0] * 3, [1.0] * 3])
        self.assertEqual((lo, hi), (0.5, 0.5))
        with self.assertRaises(ValueError):
            seed_stats.stratified_bootstrap([[1.0], []])


class SignFlipTest(unittest.TestCase):
    def test_five_seeds_all_better_give_two_in_thirty_two(self):
        self.assertEqual(seed_stats.sign_flip_p([0.3, 0.1, 0.2, 0.5, 0.4]), 2 / 32)
        self.assertEqual(seed_stats.sign_flip_p([-0.3, -0.1, -0.2, -0.5, -0.4]), 2 / 32)
        self.assertEqual(seed_stats.smallest_p(5), 2 / 32)

    def test_known_small_cases(self):
        self.assertEqual(seed_stats.sign_flip_p([3, 1, 1]), 2 / 8)  # only +-(3+1+1) reach 5
        self.assertEqual(seed_stats.sign_flip_p([1, -1]), 1.0)  # observed 0: every assignment reaches it
        self.assertEqual(seed_stats.sign_flip_p([0.0, 0.0, 0.0]), 1.0)
        self.assertEqual(seed_stats.sign_flip_p([2.0]), 1.0)
        self.assertEqual(seed_stats.sign_flip_p([]), 1.0)
        # 0.1 + 0.2 - 0.3 is not exactly 0 in floating point: the tolerance keeps ties ties.
        self.assertEqual(seed_stats.sign_flip_p([0.1, 0.2, 0.3]), seed_stats.sign_flip_p([1, 2, 3]))

    def test_exact_matches_a_brute_force_count(self):
        rng = random.Random(11)
        for n in (4, 7, 10):
            d = [rng.gauss(0.2, 1) for _ in range(n)]
            observed = abs(sum(d))
            hits = sum(abs(sum(s * x for s, x in zip(signs, d))) >= observed - 1e-12
                       for signs in itertools.product((1, -1), repeat=n))
            self.assertAlmostEqual(seed_stats.sign_flip_p(d), hits / 2 ** n, places=12)

    def test_beyond_sixteen_pairs_a_monte_carlo(self):
        p = seed_stats.sign_flip_p([1.0] * 20)
        self.assertEqual(p, 1 / (1 + seed_stats.MONTE_CARLO_FLIPS))  # no random assignment reaches all +1
        self.assertGreater(seed_stats.sign_flip_p([1.0, -1.0] * 10), 0.9)


class HolmTest(unittest.TestCase):
    def test_step_down(self):
        # sorted: 0.005 <= 0.05/4, 0.01 <= 0.05/3, 0.03 > 0.05/2: the last two stay
        self.assertEqual(seed_stats.holm([0.01, 0.04, 0.03, 0.005]), [True, False, False, True])
        self.assertEqual(seed_stats.holm([0.0625] * 3), [False] * 3)
        self.assertEqual(seed_stats.holm([0.001, 0.2], alpha=0.01), [True, False])
        self.assertEqual(seed_stats.holm([]), [])


if __name__ == "__main__":
    unittest.main()
