"""The same oracles, against the team's re-tuned navigation (see conftest.py)."""

import pytest_wpgen as wpgen
from pytest_wpgen.oracles import bounded_cross_track, reached_all_waypoints


def test_the_fixture_carries_the_navigation(mariner):
    assert mariner.navigation.delta_h == 800.0


@wpgen.search(vessel="mariner", budget=200, seed=1)
def test_every_waypoint_is_reached(case):
    reached_all_waypoints(case).check()


@wpgen.search(vessel="mariner", budget=200, seed=1)
def test_ship_settles_on_every_leg(case):
    bounded_cross_track(case, limit=150.0, settle_time=300.0).check()
