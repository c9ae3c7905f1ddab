"""Shrinking a failing case toward the plan."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pytest_wpgen import Waypoints
from pytest_wpgen.testing.shrinking import shrink

PLAN = Waypoints([[0, 0], [1000, 0], [2000, 500], [3000, 0]])


def test_moves_back_what_does_not_matter_and_bisects_what_does():
    failing = PLAN.array.copy()
    failing[1] += (300, 200)     # irrelevant offset
    failing[2] += (0, 400)       # the oracle fails while waypoint 3 is >= 100 m east of plan

    def still_fails(w):
        return w.array[2, 1] - PLAN.array[2, 1] >= 100.0

    result = shrink(failing, PLAN, still_fails, budget=100, bisection_steps=8)
    assert np.array_equal(result.waypoints.array[1], PLAN.array[1])
    assert 100.0 <= result.waypoints.array[2, 1] - PLAN.array[2, 1] <= 100.0 + 400.0 / 2 ** 7
    assert still_fails(result.waypoints)
    assert result.dist < result.start_dist and result.improved


def test_respects_the_budget_and_feasibility():
    calls = []

    def still_fails(w):
        calls.append(w)
        return True

    failing = PLAN.array + np.array([[0, 0], [50, 50], [50, 50], [50, 50]])
    result = shrink(failing, PLAN, still_fails, budget=2)
    assert result.evaluations == len(calls) == 2
    blocked = shrink(failing, PLAN, still_fails, budget=10, feasible=lambda w: False)
    assert blocked.evaluations == 0 and blocked.waypoints == Waypoints(failing)


@settings(max_examples=50)
@given(st.lists(st.floats(-400, 400), min_size=6, max_size=6), st.floats(0, 600), st.integers(0, 40))
def test_never_returns_a_case_farther_from_the_plan(offsets, threshold, budget):
    failing = PLAN.array.copy()
    failing[1:] += np.reshape(offsets, (3, 2))

    def still_fails(w):
        return w.distance_to(PLAN) >= threshold

    result = shrink(failing, PLAN, still_fails, budget=budget)
    assert result.dist <= result.start_dist + 1e-9
    if still_fails(Waypoints(failing)):
        assert still_fails(result.waypoints)


def test_shapes_must_match():
    with pytest.raises(ValueError, match="shape"):
        shrink([[0, 0, 0], [1, 1, 1]], PLAN, lambda w: True)
