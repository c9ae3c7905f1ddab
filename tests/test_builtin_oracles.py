"""Built-in oracles: verdicts with evidence, on real Mariner runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pytest_wpgen import vessels
from pytest_wpgen.oracles import (OracleFailure, Verdict, Violation, all_of, attitude_within, bounded_cross_track,
                                  closest_approach, fail_at, no_sustained_oscillation, reached_all_waypoints)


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


# ---- where an oracle failed (issue 23 item 1) ---------------------------------------------------
def test_a_failed_cross_track_verdict_says_where_and_which_limit(plan_run):
    verdict = bounded_cross_track(plan_run, limit=100.0)
    where = verdict.where
    k = int(np.searchsorted(plan_run.t, where.time))
    assert where.signal == "cross_track" and where.limit == 100.0
    assert abs(plan_run.cross_track[k]) == pytest.approx(abs(where.value)) and abs(where.value) > 100.0
    assert int(plan_run.leg[k]) + 1 == where.leg == 4          # the leg the evidence names
    assert f"at t = {where.time:.1f} s" in verdict.evidence
    assert bounded_cross_track(plan_run, limit=1e6).where is None


def test_check_raises_an_oracle_failure_that_carries_where(plan_run):
    verdict = bounded_cross_track(plan_run, limit=100.0)
    with pytest.raises(OracleFailure) as raised:
        verdict.check()
    assert raised.value.where == verdict.where
    assert all_of(Verdict("ok", True, ""), verdict).where == verdict.where


def test_a_missed_waypoint_names_the_closest_approach(stuck_run):
    verdict = reached_all_waypoints(stuck_run)
    approach = closest_approach(stuck_run, 6)
    target = stuck_run.waypoints.array[5]
    gaps = np.hypot(*(stuck_run.position[stuck_run.leg == 4, :2] - target).T)
    assert approach.distance == pytest.approx(gaps.min()) and approach.distance > 0.0
    assert f"closest approach to WP6: {approach.distance:.1f} m at t = {approach.time:.1f} s" in verdict.evidence
    assert verdict.where == Violation(time=approach.time, leg=5)


def test_the_closest_approach_refuses_a_waypoint_the_plan_does_not_have(stuck_run):
    for bad in (1, 7, True):
        with pytest.raises(ValueError, match="waypoint must be one of WP2..WP6"):
            closest_approach(stuck_run, bad)


@pytest.mark.parametrize("fields, message", [
    ({"leg": 0}, "leg must be a leg number >= 1"),
    ({"leg": 2.5}, "leg must be a leg number >= 1"),
    ({"time": float("nan")}, "time must be a finite number >= 0"),
    ({"time": -1.0}, "time must be a finite number >= 0"),
    ({"limit": "wide"}, "limit must be a number"),
    ({"signal": "speed"}, "signal must be one of cross_track, vertical_track, depth, roll, pitch, yaw"),
])
def test_a_bad_violation_is_a_clear_error(fields, message):
    with pytest.raises(ValueError, match=message):
        Violation(**fields)


def test_fail_at_raises_an_assertion_error_with_where():
    with pytest.raises(AssertionError, match="too far") as raised:
        fail_at("too far", time=12.5, leg=2, signal="cross_track", value=-160.0, limit=150.0)
    assert raised.value.where == Violation(12.5, 2, "cross_track", -160.0, 150.0)
    assert raised.value.where.describe() == "leg 2 at t = 12.5 s: cross_track = -160 m, limit ±150 m"
