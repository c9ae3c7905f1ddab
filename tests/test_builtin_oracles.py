"""Built-in oracles: verdicts with evidence, on real Mariner runs."""

from __future__ import annotations

import math

import pytest

from pytest_wpgen import vessels
from pytest_wpgen.oracles import (OracleFailure, Verdict, all_of, attitude_within, bounded_cross_track,
                                  no_sustained_oscillation, reached_all_waypoints)


@pytest.fixture(scope="module")
def plan_run():
    return vessels.get("mariner").simulate()


@pytest.fixture(scope="module")
def stuck_run():
    # a rudder limited to 6 degrees cannot make the turns: the ship misses a waypoint
    return vessels.get("mariner").with_navigation(rudder_max=0.1).simulate()


def test_reached_all_waypoints(plan_run, stuck_run):
    assert reached_all_waypoints(plan_run)
    verdict = reached_all_waypoints(stuck_run)
    assert not verdict
    assert "reached 5 of 6 waypoints; still on leg 5" in verdict.evidence


def test_bounded_cross_track_ignores_the_switching_transient(plan_run):
    assert not bounded_cross_track(plan_run, limit=100.0)
    assert bounded_cross_track(plan_run, limit=100.0, settle_time=300.0)
    verdict = bounded_cross_track(plan_run, limit=100.0, settle_time=0.0)
    assert "|y_e| = 370.24 m > 100.0 m on leg 4" in verdict.evidence


def test_attitude_within_names_the_angle_and_time(plan_run):
    assert attitude_within(plan_run, roll=math.radians(1), pitch=math.radians(1))


def test_no_sustained_oscillation_uses_the_case_classes():
    class FakeCase:
        leg_classes = ("stable", "unstable", "missing")

    verdict = no_sustained_oscillation(FakeCase())
    assert not verdict and "leg(s) [2]" in verdict.evidence


def test_verdicts_compose_and_check():
    ok = Verdict("a", True, "fine")
    bad = Verdict("b", False, "broken at t = 3 s")
    assert all_of(ok, ok)
    combined = all_of(ok, [bad])
    assert not combined and "b: broken at t = 3 s" in combined.evidence
    assert ok.check() is ok
    with pytest.raises(OracleFailure, match="b: broken at t = 3 s"):
        bad.check()
    assert isinstance(OracleFailure("x"), AssertionError)
