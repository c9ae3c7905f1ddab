"""Oracles for the Mariner cargo ship's LOS navigation (MSS SIMmariner)."""

import math

import pytest_wpgen as wpgen
from pytest_wpgen.oracles import bounded_cross_track, no_sustained_oscillation, reached_all_waypoints


@wpgen.search(vessel="mariner", strategy="comb", budget=200, seed=1)
def test_every_waypoint_is_reached(case):
    reached_all_waypoints(case).check()


@wpgen.search(vessel="mariner", budget=200, seed=1)
def test_ship_settles_on_every_leg(case):
    # five minutes into a leg the ship is back within 150 m of the track
    bounded_cross_track(case, limit=150.0, settle_time=300.0).check()


@wpgen.search(vessel="mariner", budget=200, seed=1, cases="all", max_cases=20)
def test_heading_does_not_keep_oscillating(case):
    no_sustained_oscillation(case).check()


@wpgen.search(vessel="mariner", budget=200, seed=1, cases="unstable")
def test_monitor_flags_unstable_legs(case, yaw_monitor):
    """Every case the search classifies unstable must raise the monitor's alarm."""
    assert yaw_monitor.alarm(case.trajectory), case.describe()


def test_rudder_stays_within_its_limit(mariner):
    traj = mariner.simulate()
    assert abs(traj.signals["rudder"]).max() <= math.radians(40.0) + 1e-12
