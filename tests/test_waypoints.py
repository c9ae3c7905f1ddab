"""Waypoints: an immutable, validated NED waypoint set."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pytest_wpgen import Waypoints

coordinates = st.floats(-1e5, 1e5, allow_nan=False, allow_infinity=False)


def plans(dim=None):
    dims = st.sampled_from([2, 3]) if dim is None else st.just(dim)
    return dims.flatmap(
        lambda d: st.integers(2, 12).flatmap(lambda n: arrays(np.float64, (n, d), elements=coordinates))
    )


@given(plans())
def test_valid_arrays_round_trip_through_json(points):
    plan = Waypoints(points)
    again = Waypoints.from_json(plan.to_json())
    assert again == plan
    assert again.array.shape == points.shape
    assert hash(again) == hash(plan)


@given(plans())
def test_is_immutable_and_a_copy(points):
    plan = Waypoints(points)
    points[0, 0] = points[0, 0] + 1.0
    with pytest.raises(ValueError):
        plan.array[0, 0] = 0.0
    assert plan.array[0, 0] != points[0, 0] or math.isinf(points[0, 0])


@given(plans())
def test_geometry_helpers(points):
    plan = Waypoints(points)
    legs = plan.leg_lengths
    assert legs.shape == (plan.n - 1,)
    np.testing.assert_allclose(legs, [np.linalg.norm(b - a) for a, b in zip(points[:-1], points[1:])])
    assert plan.min_spacing == pytest.approx(legs.min())
    assert plan.distance_to(plan) == 0.0


@given(plans(), st.floats(-1e4, 1e4), st.integers(0, 100))
def test_distance_is_the_papers_fit_distwps(points, offset, which):
    plan = Waypoints(points)
    moved = points.copy()
    i = which % plan.n
    moved[i, 0] += offset
    assert plan.distance_to(moved) == pytest.approx(abs(offset), rel=1e-6, abs=1e-6)
    shifted = points + 3.0
    assert plan.distance_to(shifted) == pytest.approx(3.0 * math.sqrt(points.size))


@given(st.integers(0, 5), st.integers(0, 3), st.sampled_from([math.nan, math.inf, -math.inf]))
def test_non_finite_values_are_named(n_extra, dim_pick, bad):
    points = np.zeros((2 + n_extra, 2 + dim_pick % 2))
    points[-1, -1] = bad
    with pytest.raises(ValueError, match=f"waypoint {points.shape[0] - 1} has a non-finite coordinate"):
        Waypoints(points)


@pytest.mark.parametrize(
    "points, message",
    [
        ([1.0, 2.0], r"shape \(2,\)"),
        ([[1.0, 2.0, 3.0, 4.0]] * 3, r"shape \(3, 4\)"),
        ([[0.0, 0.0]], "at least 2 waypoints"),
        ([["a", "b"], ["c", "d"]], "numbers"),
    ],
)
def test_bad_shapes_are_named(points, message):
    with pytest.raises(ValueError, match=message):
        Waypoints(points)


def test_turn_angles_of_a_right_angle():
    plan = Waypoints([[0, 0], [100, 0], [100, 100]])
    np.testing.assert_allclose(plan.turn_angles(), [math.pi / 2])


def test_from_json_rejects_an_object_without_points():
    with pytest.raises(ValueError, match="points"):
        Waypoints.from_json('{"frame": "NED"}')
