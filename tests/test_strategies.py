"""Hypothesis strategies for users' own property tests."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings

from pytest_wpgen import vessels
from pytest_wpgen.strategies import waypoint_sets

MARINER = vessels.get("mariner")
REMUS = vessels.get("remus100")


@settings(max_examples=60)
@given(waypoint_sets(MARINER))
def test_mariner_sets_are_feasible_points_of_the_search_space(w):
    plan = MARINER.default_waypoints.array
    assert w.array.shape == plan.shape and np.array_equal(w.array[0], plan[0])
    assert np.all(np.abs(w.array - plan) <= MARINER.delta)
    assert w.min_spacing >= MARINER.min_wp_distance


@settings(max_examples=60)
@given(waypoint_sets("remus100"))
def test_auv_sets_keep_depth_in_range(w):
    assert np.all(w.array[:, 2] >= 0.0)
    if REMUS.max_depth is not None:
        assert np.all(w.array[:, 2] <= REMUS.max_depth)
    assert w.min_spacing >= REMUS.min_wp_distance
