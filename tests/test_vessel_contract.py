"""The contract every vessel keeps (``vessels.names()``): what the search, oracles and plugin rely on."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from hypothesis import given, settings

from pytest_wpgen import Waypoints, vessels
from pytest_wpgen.strategies import waypoint_sets

NAMES = vessels.names()
MSS_NAMES = ("mariner", "remus100", "npsauv")


@pytest.fixture(scope="module", params=NAMES)
def vessel(request):
    return vessels.get(request.param)


@pytest.fixture(scope="module")
def runs(vessel):
    """The vessel's plan with and without early stop."""
    return vessel.simulate(), vessel.simulate(stop_at_last_waypoint=False)


def test_registry_names_and_unknown_names():
    assert NAMES[:3] == MSS_NAMES
    assert "nomoto" in NAMES                  # the worked example's own vessel (tests/conftest.py)
    with pytest.raises(ValueError, match="unknown vessel 'titanic'; known vessels: mariner, remus100, npsauv, "):
        vessels.get("titanic")


def test_search_facts(vessel):
    plan = vessel.default_waypoints
    assert isinstance(plan, Waypoints) and plan.dim == vessel.dim
    assert vessel.delta > 0 and vessel.h > 0 and vessel.r_switch > 0
    assert min(plan.leg_lengths) >= vessel.min_wp_distance
    vessels.contract.check_vessel(vessel)


@pytest.mark.parametrize("name", MSS_NAMES)
def test_mss_search_facts(name):
    vessel = vessels.get(name)
    assert isinstance(vessel, vessels.Vessel)
    assert vessel.delta == (400.0 if vessel.dim == 2 else 150.0)
    assert vessel.min_wp_distance == vessel.r_switch + 1.0
    assert vessel.h == 0.05


def test_shapes_units_and_sampling(vessel, runs):
    traj, _ = runs
    k = traj.t.shape[0]
    assert traj.t[0] == 0.0 and np.allclose(np.diff(traj.t), vessel.h)
    assert traj.position.shape == (k, 3) and traj.attitude.shape == (k, 3) and traj.velocity.shape == (k, 6)
    assert traj.leg.shape == traj.cross_track.shape == traj.vertical_track.shape == (k,)
    start = np.zeros(3)
    start[:vessel.dim] = vessel.default_waypoints.array[0]
    np.testing.assert_array_equal(traj.position[0], start)          # the run starts at the first waypoint
    if vessel.dim == 2:
        assert np.all(traj.position[:, 2] == 0.0) and np.all(traj.attitude[:, :2] == 0.0)
    for array in (traj.t, traj.position, traj.attitude, traj.velocity, traj.leg):
        assert not array.flags.writeable and np.all(np.isfinite(array))


def test_leg_indices_are_monotone_and_match_the_switches(vessel, runs):
    _, full = runs
    legs = full.leg
    n_legs = vessel.default_waypoints.n - 1
    active = np.where(legs < 0, n_legs, legs)          # -1 means "after the last leg"
    assert np.all(np.diff(active) >= 0)
    assert np.all(np.diff(active) <= 1)
    assert len(full.switch_times) == int(active[-1] - active[0])
    assert full.reached_all == (active[-1] == n_legs)


def test_early_stop_is_exact(vessel, runs):
    early, full = runs
    np.testing.assert_array_equal(early.leg_counts(), full.leg_counts())
    assert early.switch_times == full.switch_times
    assert early.reached_all == full.reached_all
    k = early.t.shape[0]
    np.testing.assert_array_equal(early.position, full.position[:k])
    if early.reached_all:
        assert early.t[-1] == pytest.approx(full.switch_times[-1])
        assert np.all(full.leg[k:] == -1)


def test_simulations_are_deterministic_and_independent(vessel):
    first = vessel.simulate(t_final=200.0)
    moved = vessel.default_waypoints.array.copy()
    moved[1:, :2] += 0.5 * vessel.delta
    vessel.simulate(moved, t_final=50.0)
    again = vessel.simulate(t_final=200.0)
    np.testing.assert_array_equal(first.position, again.position)


def test_vessels_pickle_for_worker_processes(vessel):
    clone = pickle.loads(pickle.dumps(vessel))
    np.testing.assert_array_equal(clone.simulate(t_final=20.0).position, vessel.simulate(t_final=20.0).position)


@pytest.mark.parametrize("name", NAMES)
def test_wrong_dimension_is_refused(name):
    vessel = vessels.get(name)
    wrong = [[0, 0, 0], [500, 0, 10], [1000, 0, 20]] if vessel.dim == 2 else [[0, 0], [500, 0], [1000, 0]]
    with pytest.raises(ValueError, match="waypoints; got shape"):
        vessel.simulate(wrong)


@pytest.mark.parametrize("name", NAMES)
def test_random_feasible_plans_never_crash(name):
    vessel = vessels.get(name)

    @settings(max_examples=8, deadline=None)
    @given(waypoint_sets(vessel))
    def check(plan):
        traj = vessel.simulate(plan)
        assert traj.diverged or np.all(np.isfinite(traj.position))
        assert traj.leg_counts().sum() == np.count_nonzero(traj.leg >= 0)

    check()
