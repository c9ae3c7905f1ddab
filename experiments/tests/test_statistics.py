"""Mann–Whitney U, Vargha–Delaney Â12 and the paper's magnitude classes."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import scipy.stats
from hypothesis import given
from hypothesis import strategies as st

from wpgen_experiments.statistics import (
    ALPHA, MAGNITUDES, NO_DIFFERENCE, compare, magnitude, mann_whitney_u, vargha_delaney_a12,
)

samples = st.lists(st.integers(0, 6), min_size=1, max_size=12)      # small range: many ties


def pairwise_a12(a, b) -> float:
    """The definition: P(A > B) + 0.5 P(A = B) over all pairs."""
    wins = sum(1.0 if x > y else 0.5 if x == y else 0.0 for x, y in itertools.product(a, b))
    return wins / (len(a) * len(b))


# ---- Â12 -----------------------------------------------------------------------------------
def test_a12_of_hand_computed_samples():
    # 3 vs (1, 2, 3): 1 + 1 + 0.5; 4 and 5 beat all three: (2.5 + 3 + 3) / 9
    assert vargha_delaney_a12([3, 4, 5], [1, 2, 3]) == pytest.approx(8.5 / 9)
    assert vargha_delaney_a12([1, 2, 3], [4, 5, 6]) == 0.0
    assert vargha_delaney_a12([4, 5, 6], [1, 2, 3]) == 1.0


def test_a12_of_identical_samples_is_one_half():
    assert vargha_delaney_a12([2, 2, 2], [2, 2]) == 0.5
    assert vargha_delaney_a12([1, 2, 3], [1, 2, 3]) == 0.5


@given(samples, samples)
def test_a12_equals_its_pairwise_definition_ties_included(a, b):
    assert vargha_delaney_a12(a, b) == pytest.approx(pairwise_a12(a, b), abs=1e-12)


@given(samples, samples)
def test_a12_is_antisymmetric(a, b):
    assert vargha_delaney_a12(a, b) + vargha_delaney_a12(b, a) == pytest.approx(1.0, abs=1e-12)


def test_a12_refuses_empty_or_non_finite_samples():
    with pytest.raises(ValueError, match="empty"):
        vargha_delaney_a12([], [1.0])
    with pytest.raises(ValueError, match="non-finite"):
        vargha_delaney_a12([1.0, math.nan], [1.0])


# ---- Mann–Whitney U -------------------------------------------------------------------------
def test_u_and_exact_p_of_a_hand_computed_case():
    # complete separation of 3 and 3 values: U = 9, exact two-sided p = 2 / C(6, 3) = 0.1
    u, p = mann_whitney_u([4, 5, 6], [1, 2, 3])
    assert u == 9.0
    assert p == pytest.approx(0.1)


def test_p_with_ties_is_the_tie_corrected_normal_approximation():
    a = [1, 2, 2, 3, 3, 3, 4, 5]
    b = [3, 4, 4, 5, 5, 6, 6, 7]
    m, n = len(a), len(b)
    u = sum(1.0 if x > y else 0.5 if x == y else 0.0 for x, y in itertools.product(a, b))
    # by hand: mean m n / 2, variance with the tie term, continuity correction 0.5
    pooled = np.array(a + b)
    _, t = np.unique(pooled, return_counts=True)
    N = m + n
    var = m * n / 12.0 * ((N + 1) - np.sum(t ** 3 - t) / (N * (N - 1)))
    z = (abs(u - m * n / 2.0) - 0.5) / math.sqrt(var)
    p_hand = 2.0 * scipy.stats.norm.sf(z)
    got_u, got_p = mann_whitney_u(a, b)
    assert got_u == u
    assert got_p == pytest.approx(p_hand, rel=1e-9)


@given(samples, samples)
def test_u_and_p_match_scipy_and_u_over_mn_is_a12(a, b):
    u, p = mann_whitney_u(a, b)
    if len(set(a) | set(b)) > 1:
        ref = scipy.stats.mannwhitneyu(a, b, alternative="two-sided")
        assert u == pytest.approx(ref.statistic)
        assert p == pytest.approx(ref.pvalue)
    assert u / (len(a) * len(b)) == pytest.approx(vargha_delaney_a12(a, b))
    assert 0.0 <= p <= 1.0


def test_two_identical_constant_samples_give_p_one():
    assert mann_whitney_u([0.3, 0.3, 0.3], [0.3, 0.3]) == (3.0, 1.0)


# ---- magnitude ------------------------------------------------------------------------------
@pytest.mark.parametrize("a12, expected", [
    # negligible: the open interval (0.44, 0.56)
    (0.5, "negligible"), (0.4400001, "negligible"), (0.5599999, "negligible"),
    # small: (0.34, 0.44] and [0.56, 0.64)
    (0.44, "small"), (0.56, "small"), (0.3400001, "small"), (0.6399999, "small"),
    # medium: (0.29, 0.34] and [0.64, 0.71)
    (0.34, "medium"), (0.64, "medium"), (0.2900001, "medium"), (0.7099999, "medium"),
    # large: [0, 0.29] and [0.71, 1]
    (0.29, "large"), (0.71, "large"), (0.0, "large"), (1.0, "large"),
])
def test_magnitude_classes_have_the_papers_bounds(a12, expected):
    assert magnitude(a12) == expected


def test_magnitude_refuses_values_outside_zero_one():
    for bad in (-0.01, 1.01, math.nan):
        with pytest.raises(ValueError):
            magnitude(bad)


def test_magnitude_names_are_ordered_by_strength():
    assert MAGNITUDES == ("negligible", "small", "medium", "large")


# ---- the paper's decision rule ----------------------------------------------------------------
def test_compare_names_the_significantly_better_approach_and_its_strength():
    worse = np.linspace(0.1, 0.2, 10)
    better = np.linspace(0.5, 0.6, 10)
    c = compare("random", worse, "comb", better)
    assert c.significant and c.p_value < ALPHA
    assert c.a12 == 0.0
    assert (c.best, c.strength) == ("comb", "large")
    c = compare("comb", better, "random", worse)
    assert (c.best, c.strength, c.a12) == ("comb", "large", 1.0)


def test_compare_writes_nd_when_not_significant():
    c = compare("seed", [0.1, 0.3, 0.5], "rnd", [0.2, 0.4, 0.6])
    assert not c.significant
    assert c.best is None and c.strength is None
    assert (c.best_label, c.strength_label) == (NO_DIFFERENCE, NO_DIFFERENCE)
    assert (c.n_a, c.n_b) == (3, 3)
    assert c.median_a == pytest.approx(0.3) and c.median_b == pytest.approx(0.4)


def test_compare_uses_the_given_alpha():
    a, b = [4, 5, 6], [1, 2, 3]                 # exact p = 0.1
    assert not compare("a", a, "b", b).significant
    assert compare("a", a, "b", b, alpha=0.11).best == "a"
    with pytest.raises(ValueError, match="alpha"):
        compare("a", a, "b", b, alpha=1.5)
