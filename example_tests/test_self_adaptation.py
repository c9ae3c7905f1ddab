"""Oracles on a self-adaptive navigation: the MAPE-K loop of ``adaptive_navigation.py`` under test.

WPgen's cases are waypoint sets that *should trigger adaptations*: those with a leg that
is unstable under the vessel's static MSS navigation, read as the navigation's Monitor reads
oscillation (``MONITOR_CLASSIFIER``: the raw autocorrelation it is tuned on).  A tester
simulates each case again with the self-adaptive navigation in the loop and checks that

1. it adapts within T seconds of such a leg starting (Monitor and Analyse see it in time);
2. after adapting, the rest of that leg is stable and every waypoint is still reached
   (Plan and Execute help);
3. every change stays inside the legitimate bounds (the MAPLE-K "Legitimate" step);
4. it leaves plans the static navigation follows well alone (no false alarms).

A failure here is a finding about the navigation under test, not about the tool: oracle 4
caught a first version of the reference Monitor adapting on MSS's own NPS AUV plan (it
mistook the slow pitch settling after a dive for an oscillation).
"""

import pytest

import pytest_wpgen as wpgen
from pytest_wpgen import vessels
from pytest_wpgen.oracles import (Verdict, adaptation_fired_within, adaptation_legitimate, all_of, no_adaptation,
                                  reached_all_waypoints)
from pytest_wpgen.oracles import classify_leg, classify_trajectory, trajectory_signals

from adaptive_navigation import BOUNDS, MONITOR_CLASSIFIER, AdaptiveNavigation

#: How fast the navigation must react to an unstable leg (s): the ship turns in minutes.
REACTION_TIME = {"mariner": 600.0, "remus100": 100.0, "npsauv": 100.0}


def simulate_adaptive(case):
    """The case's waypoints flown with the self-adaptive navigation in the loop."""
    return case.vessel.simulate(case.waypoints, adaptation=AdaptiveNavigation.for_vessel(case.vessel.name))


def static_classes(case):
    """The case's legs under the static navigation, read as the Monitor reads oscillation."""
    return classify_trajectory(case.trajectory, MONITOR_CLASSIFIER)


def unstable_legs(case):
    """(leg, start time) of the legs unstable under the static navigation (the Monitor's reading)."""
    static = case.trajectory
    return [(leg, float(static.t[static.leg == leg][0])) for leg, cls in enumerate(static_classes(case))
            if cls == "unstable"]


def stable_after(trajectory, leg, t, settings=MONITOR_CLASSIFIER):
    """Our own oracle: the samples of ``leg`` from ``t`` on pass WPgen's sub-path test."""
    rows = (trajectory.leg == leg) & (trajectory.t >= t)
    if rows.sum() < 3:
        return Verdict("stable_after", True, f"leg {leg + 1} ended right after t = {t:.1f} s")
    cls = classify_leg(trajectory_signals(trajectory, settings.signals)[rows], settings)
    return Verdict("stable_after", cls == "stable",
                   f"leg {leg + 1} is {cls} from t = {t:.1f} s to its end ({rows.sum() * trajectory.h:.0f} s)")


def check_reaction(case):
    traj = simulate_adaptive(case)
    within = REACTION_TIME[case.vessel.name]
    all_of(adaptation_fired_within(traj, start, within) for _, start in unstable_legs(case)).check()


def check_effect(case):
    traj = simulate_adaptive(case)
    verdicts = [reached_all_waypoints(traj)]
    for leg, start in unstable_legs(case):
        fired = [a.time for a in traj.adaptations if start <= a.time <= start + REACTION_TIME[case.vessel.name]]
        if fired:
            verdicts.append(stable_after(traj, leg, fired[0]))
    all_of(verdicts).check()


def check_legitimacy(case):
    adaptation_legitimate(simulate_adaptive(case), BOUNDS[case.vessel.name]).check()


def check_no_false_alarm(case):
    if set(static_classes(case)) != {"stable"}:
        return                      # a case that should trigger an adaptation
    no_adaptation(simulate_adaptive(case)).check()


# --- the Mariner ----------------------------------------------------------------------------
@wpgen.search(vessel="mariner", budget=60, seed=1, cases="unstable", max_cases=8)
def test_mariner_adapts_in_time_on_unstable_legs(case):
    check_reaction(case)


@wpgen.search(vessel="mariner", budget=60, seed=1, cases="unstable", max_cases=8)
def test_mariner_leg_is_stable_after_adapting(case):
    check_effect(case)


@wpgen.search(vessel="mariner", budget=60, seed=1, cases="unstable", max_cases=8)
def test_mariner_adaptations_are_legitimate(case):
    check_legitimacy(case)


@wpgen.search(vessel="mariner", budget=60, seed=1, cases="all", max_cases=15)
def test_mariner_no_false_alarms(case):
    check_no_false_alarm(case)


# --- the AUVs ------------------------------------------------------------------------------
@wpgen.search(vessel="remus100", budget=40, seed=1, cases="unstable", max_cases=6)
def test_remus100_adapts_in_time_on_unstable_legs(case):
    check_reaction(case)


@wpgen.search(vessel="remus100", budget=40, seed=1, cases="all", max_cases=10)
def test_remus100_no_false_alarms(case):
    check_no_false_alarm(case)


@wpgen.search(vessel="npsauv", budget=40, seed=1, cases="all", max_cases=10)
def test_npsauv_no_false_alarms(case):
    check_no_false_alarm(case)


# --- the MSS plans, no search needed -------------------------------------------------------------
@pytest.mark.parametrize("name", ["mariner", "remus100", "npsauv"])
def test_no_adaptation_on_the_mss_plan(name):
    vessel = vessels.get(name)
    traj = vessel.simulate(adaptation=AdaptiveNavigation.for_vessel(name))
    all_of(no_adaptation(traj), reached_all_waypoints(traj)).check()
