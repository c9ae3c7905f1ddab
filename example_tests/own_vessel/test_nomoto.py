"""Oracles for the survey boat of ``nomoto.py``, run by pytest-wpgen exactly as for the MSS vessels."""

import math

import numpy as np

import pytest_wpgen as wpgen
from pytest_wpgen import vessels
from pytest_wpgen.oracles import bounded_cross_track, no_sustained_oscillation, reached_all_waypoints


def test_the_plan_itself_is_flown_cleanly():
    boat = vessels.get("nomoto")
    run = boat.simulate()
    assert run.reached_all and not run.diverged
    no_sustained_oscillation(run).check()


@wpgen.search(vessel="nomoto", budget=200, seed=1)
def test_every_waypoint_is_reached(case):
    reached_all_waypoints(case).check()


@wpgen.search(vessel="nomoto", budget=200, seed=1)
def test_boat_settles_on_every_leg(case):
    # a minute into a leg the boat is back within 5 m of the track
    bounded_cross_track(case, limit=5.0, settle_time=60.0).check()


@wpgen.search(vessel="nomoto", budget=200, seed=1, cases="all", max_cases=20)
def test_heading_does_not_keep_oscillating(case):
    no_sustained_oscillation(case).check()


@wpgen.search(vessel="nomoto", budget=200, seed=1, cases="unstable", max_cases=10)
def test_rudder_is_not_left_hard_over(case):
    """On a leg classified unstable, the rudder must not sit at its stop for more than 20 s in a row."""
    run = case.trajectory
    limit = case.vessel.model.rudder_limit
    at_stop = np.abs(run.signals["rudder"]) >= limit - math.radians(0.5)
    longest, current = 0, 0
    for hard_over in at_stop:
        current = current + 1 if hard_over else 0
        longest = max(longest, current)
    assert longest * run.h <= 20.0, f"rudder hard over for {longest * run.h:.1f} s\n{case.describe()}"
