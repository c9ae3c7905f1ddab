"""Oracles for the NPS AUV's 3-D ALOS navigation (MSS SIMnpsauv, mode 2).

MSS's NPS AUV autopilot has no anti-windup: after a turn of 50 degrees or more it can
fall into a rudder-saturated limit cycle and miss the 5 m switching sphere. Expect
WPgen to find such waypoint changes: this test is meant to fail on them.
"""

import pytest_wpgen as wpgen
from pytest_wpgen.oracles import no_sustained_oscillation, reached_all_waypoints


@wpgen.search(vessel="npsauv", strategy="comb", budget=200, seed=1)
def test_every_waypoint_is_reached(case):
    reached_all_waypoints(case).check()


@wpgen.search(vessel="npsauv", budget=200, seed=1, cases="all", max_cases=20)
def test_attitude_does_not_keep_oscillating(case):
    no_sustained_oscillation(case).check()
