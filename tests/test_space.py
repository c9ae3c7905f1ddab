"""The search space and the initial populations (paper, sections 3.2-3.3).

Specification: the decision vector is waypoints 2..N, the box is +-Δ around the
plan (depth clipped to [0, max_depth]), feasibility is bounds + minWPdist between
consecutive waypoints, and every drawn individual is feasible (death penalty).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pytest_wpgen import Waypoints
from pytest_wpgen.engine import SearchSpace
from pytest_wpgen.engine.seeding import (MUTANT_CHANGE, SEEDING_FORMS, SEEDINGS, closeness_seed_raw, closeness_seeds,
                                        initial_population, plan_mutant_raw, plan_mutants)
from pytest_wpgen.engine.space import InfeasibleDraw

from .search_strategies import generator, seeds, spaces

SHIP_PLAN = [[0, 0], [2000, 0], [5000, 5000], [3000, 8000], [6000, 12000], [10000, 12000]]
AUV_PLAN = [[0, 0, 0], [-20, 200, 10], [-100, 600, 100], [0, 950, 100], [200, 1300, 50], [200, 1800, 50],
            [400, 2200, 50]]


def ship_space() -> SearchSpace:
    return SearchSpace(plan=SHIP_PLAN, delta=400.0, min_wp_distance=401.0)


def auv_space() -> SearchSpace:
    return SearchSpace(plan=AUV_PLAN, delta=150.0, min_wp_distance=6.0, max_depth=100.0)


# ---- encoding -------------------------------------------------------------------------------
def test_decision_vector_is_waypoints_two_to_n_waypoint_major():
    space = ship_space()
    assert space.n_var == 10
    assert space.origin.tolist() == [2000, 0, 5000, 5000, 3000, 8000, 6000, 12000, 10000, 12000]
    assert space.decode(space.origin) == Waypoints(SHIP_PLAN)


def test_decode_keeps_the_first_waypoint_and_encode_inverts_it():
    space = auv_space()
    x = space.origin + 1.0
    w = space.decode(x)
    assert w[0].tolist() == [0, 0, 0]
    np.testing.assert_array_equal(space.encode(w), x)


def test_encode_rejects_a_moved_first_waypoint():
    space = ship_space()
    moved = np.array(SHIP_PLAN, dtype=float)
    moved[0] = [1, 0]
    with pytest.raises(ValueError, match="first waypoint is fixed"):
        space.encode(moved)


# ---- bounds -------------------------------------------------------------------------------------
def test_bounds_are_plus_minus_delta_around_the_plan():
    space = ship_space()
    np.testing.assert_array_equal(space.lower, space.origin - 400.0)
    np.testing.assert_array_equal(space.upper, space.origin + 400.0)


def test_depth_bounds_are_clipped_to_zero_and_max_depth():
    space = auv_space()
    lower = space.lower.reshape(6, 3)
    upper = space.upper.reshape(6, 3)
    assert lower[:, 2].tolist() == [0, 0, 0, 0, 0, 0]          # z - 150 < 0 everywhere
    assert upper[:, 2].tolist() == [100, 100, 100, 100, 100, 100]  # z + 150 > 100 everywhere
    assert lower[0, :2].tolist() == [-170, 50]


def test_max_distance_is_the_farthest_corner_of_the_box():
    space = ship_space()
    assert space.max_distance == pytest.approx(np.sqrt(10 * 400.0 ** 2))


# ---- feasibility ----------------------------------------------------------------------------------
def test_the_plan_is_feasible():
    assert ship_space().feasible(ship_space().origin).all()


def test_waypoints_closer_than_min_wp_distance_are_infeasible():
    space = SearchSpace(plan=[[0, 0], [500, 0], [1000, 0]], delta=400.0, min_wp_distance=401.0)
    x = np.array([500.0, 0.0, 900.0, 0.0])   # in the box, but waypoints 2 and 3 are 400 m apart
    assert space.in_bounds(x)[0] and not space.feasible(x)[0]
    x = np.array([500.0, 0.0, 901.0, 0.0])   # exactly 401 m is allowed
    assert space.feasible(x)[0]


def test_out_of_bounds_is_infeasible():
    space = ship_space()
    x = space.origin.copy()
    x[3] += 400.5
    assert not space.feasible(x)[0]


# ---- bad input --------------------------------------------------------------------------------------
@pytest.mark.parametrize("delta", [0.0, -1.0, float("nan"), float("inf")])
def test_non_positive_or_non_finite_delta_is_refused(delta):
    with pytest.raises(ValueError, match="delta"):
        SearchSpace(plan=SHIP_PLAN, delta=delta, min_wp_distance=401.0)


def test_an_infeasible_plan_is_refused_naming_the_waypoints():
    with pytest.raises(ValueError, match="waypoints 0 and 1 are 300.000 m apart"):
        SearchSpace(plan=[[0, 0], [300, 0], [2000, 0]], delta=400.0, min_wp_distance=401.0)


def test_a_plan_deeper_than_max_depth_is_refused():
    with pytest.raises(ValueError, match="max_depth"):
        SearchSpace(plan=[[0, 0, 0], [100, 0, 120]], delta=150.0, min_wp_distance=6.0, max_depth=100.0)


def test_for_vessel_uses_the_vessels_delta_spacing_and_plan():
    from pytest_wpgen import vessels

    ship = vessels.get("mariner")
    space = SearchSpace.for_vessel(ship)
    assert space.delta == 400.0 and space.min_wp_distance == 401.0
    assert space.plan == ship.default_waypoints


def test_a_nearly_impossible_constraint_reports_instead_of_looping():
    # six collinear waypoints exactly min_wp_distance apart: a random draw is feasible only if
    # the five offsets happen to increase, about 1 in 700
    plan = [[100.0 * i, 0.0] for i in range(6)]
    space = SearchSpace(plan=plan, delta=0.25, min_wp_distance=100.0)
    assert space.feasible(space.origin).all()
    with pytest.raises(InfeasibleDraw, match="no feasible individual in 3 draws"):
        space.sample_uniform(generator(0), 5, max_draws=3)


# ---- properties: every generated individual is within bounds and feasible ------------------------
@given(spaces(), seeds, st.integers(1, 12))
def test_uniform_samples_are_feasible(space, seed, n):
    X = space.sample_uniform(generator(seed), n)
    assert X.shape == (n, space.n_var)
    assert space.feasible(X).all()


@given(spaces(), seeds, st.integers(1, 8))
def test_closeness_seeds_are_feasible(space, seed, n):
    X = closeness_seeds(space, generator(seed), n)
    assert space.feasible(X).all()


@given(spaces(), seeds)
def test_algorithm_1_changes_at_least_one_waypoint_and_only_whole_waypoints(space, seed):
    x = closeness_seed_raw(space, generator(seed))
    changed = np.any(x.reshape(-1, space.dim) != space.origin.reshape(-1, space.dim), axis=1)
    assert changed.sum() >= 1
    assert space.in_bounds(x).all()


def test_algorithm_1_usually_changes_one_waypoint():
    # P(k changes) = 0.5^(k(k-1)/2) * (1 - 0.5^k): one change with probability 1/2
    space = ship_space()
    rng = generator(7)
    n_changed = [np.any(closeness_seed_raw(space, rng).reshape(-1, 2) != space.origin.reshape(-1, 2), axis=1).sum()
                 for _ in range(2000)]
    assert 0.45 < np.mean(np.array(n_changed) == 1) < 0.60
    assert max(n_changed) <= 5


# ---- the authors' seeding: plan mutants (seedPopulation.m) ----------------------------------------
@given(spaces(), seeds, st.integers(1, 8))
def test_plan_mutants_are_feasible_and_within_four_changes_of_five_metres(space, seed, n):
    X = plan_mutants(space, generator(seed), n)
    assert space.feasible(X).all()
    offsets = np.abs(X - space.origin)
    assert (offsets <= 4 * MUTANT_CHANGE + 1e-9).all()


def test_a_plan_mutant_has_one_to_four_changes_with_their_code_s_probabilities():
    # while rand < 0.5^k: P(M >= m) = 0.5^(m(m-1)/2): 0.5, 0.375, 0.109, 0.015 for M = 1..4
    space = auv_space()
    rng = generator(5)
    changed = np.array([np.count_nonzero(plan_mutant_raw(space, rng) != space.origin) for _ in range(4000)])
    shares = [np.mean(changed == m) for m in (1, 2, 3)]
    # a coordinate drawn twice counts once, so 2 and 3 changes show slightly less often
    assert 0.47 < shares[0] < 0.55 and 0.33 < shares[1] < 0.40 and 0.08 < shares[2] < 0.13
    assert changed.min() >= 1 and changed.max() <= 5
    x = plan_mutant_raw(space, generator(1))
    assert np.abs(x - space.origin).max() <= 4 * MUTANT_CHANGE


def test_the_authors_seeding_keeps_the_counts_of_each_approach():
    space = ship_space()
    for strategy, n_mutants in (("seed", 9), ("comb", 4), ("rnd", 0)):
        X = initial_population(space, strategy, 10, generator(2), form="plan-mutants")
        near = np.all(np.abs(X - space.origin) <= 4 * MUTANT_CHANGE, axis=1)
        np.testing.assert_array_equal(X[0], space.origin)
        assert near[1:].sum() == n_mutants, strategy          # the random rows move every waypoint


def test_an_unknown_seeding_form_is_refused():
    assert SEEDING_FORMS == ("algorithm-1", "plan-mutants")
    with pytest.raises(ValueError, match="unknown seeding form 'mutants'"):
        initial_population(ship_space(), "seed", 10, generator(0), form="mutants")


@given(spaces(), seeds, st.sampled_from(SEEDINGS), st.integers(2, 12))
def test_every_initial_population_contains_the_plan_and_is_feasible(space, seed, strategy, pop_size):
    X = initial_population(space, strategy, pop_size, generator(seed))
    assert X.shape == (pop_size, space.n_var)
    np.testing.assert_array_equal(X[0], space.origin)
    assert space.feasible(X).all()


def test_seed_strategy_stays_close_and_rnd_spreads_out():
    space = ship_space()
    seeded = initial_population(space, "seed", 200, generator(1))
    random = initial_population(space, "rnd", 200, generator(1))
    moved_seed = np.any(seeded.reshape(200, -1, 2) != space.origin.reshape(-1, 2), axis=2).sum(axis=1)
    moved_rnd = np.any(random.reshape(200, -1, 2) != space.origin.reshape(-1, 2), axis=2).sum(axis=1)
    assert moved_seed[1:].mean() < 2.5          # Algorithm 1 moves few waypoints
    assert (moved_rnd[1:] == 5).all()           # uniform sampling moves every waypoint


def test_comb_is_half_seeded_half_random():
    space = ship_space()
    X = initial_population(space, "comb", 10, generator(3))
    moved = np.any(X.reshape(10, -1, 2) != space.origin.reshape(-1, 2), axis=2).sum(axis=1)
    assert moved[0] == 0                        # the plan
    assert (moved[-5:] == 5).all()              # the random half


def test_same_generator_seed_same_population():
    space = auv_space()
    a = initial_population(space, "comb", 10, generator(11))
    b = initial_population(space, "comb", 10, generator(11))
    np.testing.assert_array_equal(a, b)


def test_unknown_seeding_is_refused():
    with pytest.raises(ValueError, match="unknown seeding strategy 'best'"):
        initial_population(ship_space(), "best", 10, generator(0))
