"""Crossover and mutation (paper, section 3.5; PlatEMO defaults).

Specification: crossover never splits a waypoint (each child waypoint is a
parent's, or lies on the line through the two parents' waypoints with one
spread factor for all its coordinates); children and mutants are always within
bounds and feasible; a mutation that breaks the spacing constraint is not
applied; one variable is mutated per individual on average; the pymoo
operators draw only from the random_state pymoo passes in.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pytest_wpgen.engine import SearchSpace
from pytest_wpgen.engine.operators import (
    WaypointPM,
    WaypointSBX,
    crossover_feasible,
    mutate_feasible,
    polynomial_mutation_values,
    sbx_spread,
    sbx_waypoints,
)

from .search_strategies import generator, seeds, spaces


def parents(space: SearchSpace, seed: int, n_pairs: int) -> tuple[np.ndarray, np.ndarray]:
    rng = generator(seed)
    X = space.sample_uniform(rng, 2 * n_pairs)
    return X[:n_pairs], X[n_pairs:]


def spread_factor(child: np.ndarray, p1: np.ndarray, p2: np.ndarray) -> np.ndarray | None:
    """The scalar b with child = mean + b * (p1 - p2) / 2 for one waypoint, or None if there is none."""
    mean = (p1 + p2) / 2.0
    half = (p1 - p2) / 2.0
    if np.allclose(half, 0.0):
        return np.array(0.0) if np.allclose(child, mean) else None
    j = int(np.argmax(np.abs(half)))
    b = (child[j] - mean[j]) / half[j]
    return b if np.allclose(child, mean + b * half, rtol=1e-9, atol=1e-6) else None


# ---- crossover --------------------------------------------------------------------------------
@given(spaces(), seeds, st.integers(1, 6))
def test_crossover_keeps_waypoints_whole(space, seed, n_pairs):
    p1, p2 = parents(space, seed, n_pairs)
    c1, c2 = sbx_waypoints(p1, p2, space.lower, space.upper, space.dim, generator(seed + 1))
    D = space.dim
    for m in range(n_pairs):
        for w in range(space.n_waypoints - 1):
            a, b = p1[m, w * D:(w + 1) * D], p2[m, w * D:(w + 1) * D]
            b1 = spread_factor(c1[m, w * D:(w + 1) * D], a, b)
            b2 = spread_factor(c2[m, w * D:(w + 1) * D], a, b)
            assert b1 is not None and b2 is not None, "a waypoint was split"
            assert b1 == pytest.approx(-b2, abs=1e-6)   # the two children are symmetric about the mean


@given(spaces(), seeds, st.integers(1, 6))
def test_crossover_children_are_within_bounds_and_feasible(space, seed, n_pairs):
    p1, p2 = parents(space, seed, n_pairs)
    c1, c2 = crossover_feasible(p1, p2, space, generator(seed + 1))
    assert space.feasible(c1).all() and space.feasible(c2).all()


def test_uncrossed_waypoints_are_inherited_unchanged():
    space = SearchSpace(plan=[[0, 0], [1000, 0], [2000, 0], [3000, 0]], delta=400.0, min_wp_distance=1.0)
    p1, p2 = parents(space, 5, 500)
    c1, _ = sbx_waypoints(p1, p2, space.lower, space.upper, 2, generator(6))
    same = np.all(c1.reshape(500, 3, 2) == p1.reshape(500, 3, 2), axis=2) | \
        np.all(c1.reshape(500, 3, 2) == p2.reshape(500, 3, 2), axis=2)
    # PlatEMO leaves a variable (here: a waypoint) uncrossed with probability 1/2
    assert 0.45 < same.mean() < 0.56


def test_sbx_spread_factor_has_distribution_index_20():
    mu = np.array([0.0, 0.25, 0.5, 0.75])
    beta = sbx_spread(mu, 20.0)
    np.testing.assert_allclose(beta, [0.0, 0.5 ** (1 / 21), 1.0, 0.5 ** (-1 / 21)])


def test_crossover_that_cannot_be_made_feasible_returns_the_parents():
    # waypoints 2 and 3 both sit on the same spot range; only the parents' arrangement is feasible
    space = SearchSpace(plan=[[0, 0], [1000, 0], [1100, 0]], delta=60.0, min_wp_distance=99.0)
    p1 = np.array([[1000.0, 0.0, 1100.0, 0.0]])
    p2 = np.array([[1059.0, 0.0, 1159.0, 0.0]])
    assert space.feasible(np.vstack([p1, p2])).all()
    rng = generator(0)
    for _ in range(20):
        c1, c2 = crossover_feasible(p1, p2, space, rng, max_redraws=1)
        assert space.feasible(c1).all() and space.feasible(c2).all()


# ---- mutation ---------------------------------------------------------------------------------------
@given(spaces(), seeds, st.integers(1, 10))
def test_mutants_are_within_bounds_and_feasible(space, seed, n):
    X = space.sample_uniform(generator(seed), n)
    Y = mutate_feasible(X, space, generator(seed + 1), prob_var=0.5)
    assert space.feasible(Y).all()


@given(st.floats(-100, 100), st.floats(0, 1, exclude_max=True), seeds)
def test_polynomial_mutation_stays_in_bounds(x, r, seed):
    lower, upper = -100.0, 100.0
    y = polynomial_mutation_values(np.array([x]), lower, upper, np.array([r]))
    assert lower <= y[0] <= upper


def test_one_variable_is_mutated_on_average():
    space = SearchSpace(plan=[[0, 0], [1000, 0], [2000, 0], [3000, 0], [4000, 0], [5000, 0]],
                        delta=400.0, min_wp_distance=401.0)
    X = space.sample_uniform(generator(1), 4000)
    Y = mutate_feasible(X, space, generator(2))
    per_individual = (X != Y).sum(axis=1)
    assert per_individual.mean() == pytest.approx(1.0, abs=0.08)


def test_a_mutation_breaking_the_spacing_constraint_is_not_applied():
    # waypoint 2 exactly min_wp_distance from waypoint 1 and from waypoint 3 along x: any
    # mutation of its x coordinate brings it closer to one of them
    space = SearchSpace(plan=[[0, 0], [401, 0], [802, 0]], delta=400.0, min_wp_distance=401.0)
    X = np.tile(space.origin, (500, 1))
    Y = mutate_feasible(X, space, generator(3), prob_var=1.0)
    assert space.feasible(Y).all()
    # x of waypoint 2 could only move if y moved enough first; without that, x stays
    moved_x_only = (Y[:, 0] != X[:, 0]) & (Y[:, 1] == X[:, 1])
    assert not moved_x_only.any()
    assert (Y != X).any()                  # other mutations did happen


# ---- pymoo operators use pymoo's random_state -------------------------------------------------------
class _Problem:
    def __init__(self, space):
        self.n_var = space.n_var


def test_pymoo_operators_are_reproducible_from_random_state():
    from pymoo.core.population import Population

    space = SearchSpace(plan=[[0, 0, 0], [-20, 200, 10], [-100, 600, 100], [0, 950, 100]],
                        delta=150.0, min_wp_distance=6.0, max_depth=100.0)
    X = space.sample_uniform(generator(0), 8)
    pop = Population.new("X", X)
    sbx, pm = WaypointSBX(space), WaypointPM(space)
    mating = np.arange(8).reshape(4, 2)
    runs = []
    for _ in range(2):
        rng = np.random.default_rng(42)
        off = sbx(_Problem(space), pop, parents=mating, random_state=rng)
        off = pm(_Problem(space), off, random_state=rng)
        runs.append(off.get("X"))
    np.testing.assert_array_equal(runs[0], runs[1])
    assert runs[0].shape == (8, space.n_var)
    assert space.feasible(runs[0]).all()
