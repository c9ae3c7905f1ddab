"""The two objectives against hand-computed values (paper, eqs. 1 and 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given

from pytest_wpgen import Waypoints
from pytest_wpgen.engine.fitness import MIN_SPAN, fit_dist_wps, fit_distWPs, fit_unstable, leg_spans

from .search_strategies import generator, seeds, spaces

PLAN = [[0, 0], [300, 400], [300, 1400]]          # legs of 500 m and 1000 m


# ---- fit_distWPs ------------------------------------------------------------------------------
def test_dist_is_zero_for_the_plan_itself():
    assert fit_dist_wps(PLAN, PLAN) == 0.0


def test_dist_is_the_root_of_the_summed_squared_offsets():
    moved = [[0, 0], [303, 404], [300, 1400 - 12]]   # offsets (3, 4) and (0, -12)
    assert fit_dist_wps(PLAN, moved) == pytest.approx(math.sqrt(9 + 16 + 144))   # 13 m


def test_dist_counts_depth_for_an_underwater_plan():
    plan = [[0, 0, 0], [100, 0, 10]]
    assert fit_dist_wps(plan, [[0, 0, 0], [100, 0, 14]]) == pytest.approx(4.0)


def test_the_paper_name_is_an_alias():
    assert fit_distWPs is fit_dist_wps


@given(spaces(), seeds)
def test_dist_equals_waypoints_distance_to(space, seed):
    moved = space.decode(space.sample_uniform(generator(seed), 1)[0])
    assert fit_dist_wps(space.plan, moved) == space.plan.distance_to(moved)
    assert fit_dist_wps(space.plan, moved) <= space.max_distance + 1e-9


def test_dist_refuses_sets_of_different_shapes():
    with pytest.raises(ValueError, match="shapes"):
        fit_dist_wps(PLAN, PLAN[:2])
    with pytest.raises(ValueError, match="shapes"):
        fit_dist_wps(PLAN, PLAN[:2], "sum")


def test_the_authors_distance_sums_the_per_waypoint_distances():
    moved = [[0, 0], [303, 404], [300, 1400 - 12]]   # offsets of 5 m and 12 m
    assert fit_dist_wps(PLAN, moved, "sum") == pytest.approx(5.0 + 12.0)
    with pytest.raises(ValueError, match="unknown fit_distWPs form 'manhattan'"):
        fit_dist_wps(PLAN, moved, "manhattan")


@given(spaces(), seeds)
def test_each_form_stays_within_the_spaces_largest_distance_in_that_form(space, seed):
    moved = space.decode(space.sample_uniform(generator(seed), 1)[0])
    euclidean, summed = fit_dist_wps(space.plan, moved), fit_dist_wps(space.plan, moved, "sum")
    assert euclidean <= summed + 1e-9                    # the triangle inequality over the waypoints
    assert summed <= space.largest_distance("sum") + 1e-9
    assert space.largest_distance("euclidean") == space.max_distance


# ---- fit_unstable, paper denominator --------------------------------------------------------
def test_unstable_divides_each_leg_count_by_the_original_leg_length():
    # 1000 samples on the 500 m leg, 1500 on the 1000 m leg: 2.0 + 1.5
    assert fit_unstable([1000, 1500], PLAN) == pytest.approx(3.5)


def test_unstable_ignores_legs_without_samples():
    assert fit_unstable([1000, 0], PLAN) == pytest.approx(2.0)


def test_unstable_uses_3d_leg_lengths_for_an_underwater_plan():
    plan = [[0, 0, 0], [30, 0, 40]]                 # a 50 m leg in 3-D
    assert fit_unstable([100], plan) == pytest.approx(2.0)


def test_unstable_refuses_a_count_per_leg_mismatch():
    with pytest.raises(ValueError, match="one entry per leg"):
        fit_unstable([1, 2, 3], PLAN)


# ---- fit_unstable, the authors' code denominator ---------------------------------------------
def test_switch_denominator_uses_where_the_vessel_reached_the_waypoints():
    # the vessel started at (0, 0), switched at (240, 320) (400 m away) and at (240, 1320) (1000 m on)
    ends = np.array([[0, 0], [240, 320], [240, 1320]])
    assert fit_unstable([1000, 1500], PLAN, "switch", ends) == pytest.approx(1000 / 400 + 1500 / 1000)


def test_switch_denominator_counts_only_legs_with_samples():
    ends = np.array([[0, 0], [0, 800]])              # one leg travelled, 800 m
    assert fit_unstable([400, 0], PLAN, "switch", ends) == pytest.approx(0.5)


def test_switch_denominator_is_floored_at_one_metre():
    np.testing.assert_array_equal(leg_spans(np.array([[0.0, 0.0], [0.0, 0.0]])), [MIN_SPAN])


def test_the_span_floor_is_a_parameter():
    back_where_it_began = np.array([[0.0, 0.0], [0.2, 0.0], [0.2, 10.0]])
    assert fit_unstable([4, 10], PLAN, "switch", back_where_it_began) == pytest.approx(4 / 1.0 + 10 / 10.0)
    assert fit_unstable([4, 10], PLAN, "switch", back_where_it_began, min_span=0.1) == pytest.approx(4 / 0.2 + 1.0)
    assert fit_unstable([4, 10], PLAN, "switch", back_where_it_began, min_span=5.0) == pytest.approx(4 / 5 + 1.0)


def test_switch_denominator_needs_the_positions():
    with pytest.raises(ValueError, match="leg_ends"):
        fit_unstable([1, 2], PLAN, "switch")


def test_unknown_denominator_is_refused():
    with pytest.raises(ValueError, match="unknown fit_unstable denominator 'path'"):
        fit_unstable([1, 2], PLAN, "path")


def test_waypoints_value_type_is_accepted():
    assert fit_unstable(np.array([500, 1000]), Waypoints(PLAN)) == pytest.approx(2.0)
