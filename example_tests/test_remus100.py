"""Oracles for the Remus 100 AUV's 3-D ALOS navigation (MSS SIMremus100, mode 4)."""

import math

import pytest_wpgen as wpgen
from pytest_wpgen.oracles import attitude_within, bounded_cross_track, reached_all_waypoints


@wpgen.search(vessel="remus100", strategy="comb", budget=200, seed=1)
def test_every_waypoint_is_reached(case):
    reached_all_waypoints(case).check()


@wpgen.search(vessel="remus100", budget=200, seed=1)
def test_auv_tracks_the_path_in_3d(case):
    bounded_cross_track(case, limit=10.0, vertical_limit=5.0, settle_time=60.0).check()


@wpgen.search(vessel="remus100", budget=200, seed=1, cases="all", max_cases=20)
def test_pitch_stays_moderate(case):
    attitude_within(case, pitch=math.radians(30.0)).check()
