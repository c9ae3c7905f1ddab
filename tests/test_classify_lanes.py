"""The batched classifier (``classify_lanes``) and the authors' leg split, as specifications.

The batched path must give the reference's classes (``leg_classes`` with scipy's
``find_peaks`` per signal) on every leg: synthetic signals near and far from the
threshold, simulated runs of every vessel, any batch composition.
"""

from __future__ import annotations

import numpy as np
import pytest

from pytest_wpgen import vessels
from pytest_wpgen.profiles import AUTHORS_CODE
from pytest_wpgen.engine.classify import (
    ClassifierSettings,
    LaneRecord,
    classify_lanes,
    classify_trajectory,
    leg_classes,
    leg_segments,
    signal_is_unstable,
    trajectory_signals,
)

SETTINGS = [
    ClassifierSettings(),
    ClassifierSettings(remove_mean=False),
    ClassifierSettings(threshold=0.01, remove_mean=False, peak_rule="authors-code"),
    ClassifierSettings(threshold=0.01),
    ClassifierSettings(min_peak_distance=0.0),
]


def random_signal(rng: np.random.Generator) -> np.ndarray:
    """A leg signal: level + ramp + (damped) oscillation + noise, of random length and mix."""
    k = int(rng.integers(3, 6000))
    t = np.arange(k) * 0.05
    period = rng.uniform(0.5, 200.0)
    damping = rng.choice([np.inf, rng.uniform(2.0, 300.0)])
    x = rng.normal() + rng.normal() * t / max(t[-1], 1e-9) \
        + rng.uniform(0, 0.3) * np.exp(-t / damping) * np.sin(2 * np.pi * t / period + rng.uniform(0, 6.3))
    x = x + rng.choice([0.0, 1e-4, 1e-2]) * rng.normal(size=k)
    return x if rng.random() > 0.05 else np.full(k, 0.3)


def lane_of(pieces: list[np.ndarray], n_completed: int, n_legs: int) -> LaneRecord:
    leg = np.concatenate([np.full(p.size, i) for i, p in enumerate(pieces)])
    return LaneRecord(leg=leg, signals={"surge": np.concatenate(pieces)}, n_legs=n_legs, n_completed=n_completed)


@pytest.mark.parametrize("settings", SETTINGS, ids=lambda s: f"thr{s.threshold}-mean{s.remove_mean}-{s.peak_rule}")
def test_batched_classes_equal_the_reference_on_random_legs(settings):
    rng = np.random.default_rng(13)
    settings = settings.replace(signals=("surge",))   # not an angle: no unwrapping
    lanes, expected = [], []
    for _ in range(80):
        n_legs = int(rng.integers(1, 7))
        pieces = [random_signal(rng) for _ in range(n_legs)]
        n_completed = int(rng.integers(0, n_legs + 1))
        lane = lane_of(pieces, n_completed, n_legs)
        lanes.append(lane)
        expected.append(leg_classes(lane.signals["surge"][:, None], lane.leg, n_legs, n_completed, settings))
    assert classify_lanes(lanes, settings) == expected
    # and per lane: a lane's classes never depend on its neighbours in the batch
    assert [classify_lanes([lane], settings)[0] for lane in lanes] == expected
    assert sum(c == "unstable" for e in expected for c in e) > 5           # the sample exercises both classes
    assert sum(c == "stable" for e in expected for c in e) > 5


def test_the_two_peak_rules_agree_on_every_signal():
    # the two-sided acf is symmetric: side peaks come in pairs, so "more than one peak" and
    # "peaks minus the lag-0 one, at least one left" never differ
    rng = np.random.default_rng(7)
    for _ in range(300):
        x = random_signal(rng)
        for threshold in (0.1, 0.01):
            a = ClassifierSettings(threshold=threshold, peak_rule="paper")
            assert signal_is_unstable(x, a) == signal_is_unstable(x, a.replace(peak_rule="authors-code"))


@pytest.mark.parametrize("name", ["mariner", "remus100", "npsauv"])
def test_batched_classes_equal_the_reference_on_simulated_runs(name):
    vessel = vessels.get(name)
    plan = vessel.default_waypoints.array.copy()
    plan[2, :2] += 0.5 * vessel.delta                          # a detour: turns, overshoot
    runs = [vessel.simulate(), vessel.simulate(plan)]
    for settings in (ClassifierSettings(), AUTHORS_CODE.classifier_for(name).replace(leg_split="guidance"),
                     ClassifierSettings(remove_mean=False)):
        got = classify_lanes([LaneRecord.from_trajectory(t, settings.signals) for t in runs], settings)
        want = [leg_classes(trajectory_signals(t, settings.signals), t.leg, t.n_legs,
                            min(len(t.switch_times), t.n_legs), settings) for t in runs]
        assert got == want
        assert [classify_trajectory(t, settings) for t in runs] == want


# ---- the authors' leg split ------------------------------------------------------------------------
def straight_run(waypoints: np.ndarray, step: float = 1.0) -> np.ndarray:
    """Positions (K, 2) along the polyline through ``waypoints`` every ``step`` m."""
    points = [waypoints[0]]
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        n = int(np.ceil(np.linalg.norm(b - a) / step))
        points.extend(a + (b - a) * (i / n) for i in range(1, n + 1))
    return np.asarray(points)


def r_switch_lane(position: np.ndarray, waypoints: np.ndarray) -> LaneRecord:
    k = position.shape[0]
    return LaneRecord(leg=np.zeros(k, dtype=int), signals={"yaw": np.zeros(k)}, n_legs=waypoints.shape[0] - 1,
                      n_completed=0, position=position, waypoints=waypoints)


R_SWITCH = ClassifierSettings(leg_split="r-switch", signals=("yaw",))


def test_the_first_sample_within_r_switch_ends_a_leg():
    wps = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]])
    pos = straight_run(wps)
    segments, n_legs = leg_segments(r_switch_lane(pos, wps), R_SWITCH, r_switch=10.0)
    # leg 0 ends at x = 90.x (the first sample < 10 m from waypoint 1); leg 1 takes everything after it
    first = int(np.flatnonzero(np.linalg.norm(pos - wps[1], axis=1) < 10.0)[0])
    assert n_legs == 2 and segments == [(0, first + 1), (first + 1, pos.shape[0])]


def test_a_waypoint_passed_wide_merges_its_leg_into_the_next_and_two_end_the_split():
    wps = np.array([[0.0, 0.0], [100.0, 0.0], [200.0, 0.0], [300.0, 0.0], [400.0, 0.0]])
    path = wps.copy()
    path[1, 1] = 50.0                                    # waypoint 1 passed 50 m wide
    pos = straight_run(path)
    segments, _ = leg_segments(r_switch_lane(pos, wps), R_SWITCH, r_switch=10.0)
    assert len(segments) == 3                            # legs 0-1 as one, then legs 2 and 3
    path[2, 1] = path[3, 1] = 50.0                       # waypoints 2 and 3 passed wide too
    pos = straight_run(path)
    segments, _ = leg_segments(r_switch_lane(pos, wps), R_SWITCH, r_switch=10.0)
    assert segments == [(0, pos.shape[0])]               # nothing found in time: one segment, the rest missing


def test_the_r_switch_split_needs_r_switch_and_positions():
    lane = LaneRecord(leg=np.zeros(5, dtype=int), signals={"yaw": np.zeros(5)}, n_legs=1, n_completed=1)
    with pytest.raises(ValueError, match="R_switch"):
        classify_lanes([lane], R_SWITCH)
    with pytest.raises(ValueError, match="positions"):
        classify_lanes([lane], R_SWITCH, r_switch=5.0)


def test_under_the_r_switch_split_legs_not_found_are_missing():
    wps = np.array([[0.0, 0.0], [100.0, 0.0], [200.0, 0.0]])
    pos = straight_run(np.array([[0.0, 0.0], [100.0, 0.0], [150.0, 0.0]]))   # stops short of waypoint 2
    lane = r_switch_lane(pos, wps)
    assert classify_lanes([lane], R_SWITCH, r_switch=10.0) == [("stable", "missing")]


def test_a_lane_without_a_named_signal_is_refused():
    lane = LaneRecord(leg=np.zeros(5, dtype=int), signals={"surge": np.zeros(5)}, n_legs=1, n_completed=1)
    with pytest.raises(ValueError, match="no 'roll' signal"):
        classify_lanes([lane], ClassifierSettings())
