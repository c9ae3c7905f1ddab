"""Self-adaptation under test: the adaptation hook of ``Vessel.simulate``, its record, its errors,
the adaptation oracles and the reference MAPE-K navigation of ``example_tests``."""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from pytest_wpgen import Waypoints, vessels
from pytest_wpgen.engine.evaluate import EvaluationTask, evaluate_case
from pytest_wpgen.oracles import adaptation_fired_within, adaptation_legitimate, no_adaptation
from pytest_wpgen.evidence.recording import write_recording
from pytest_wpgen.vessels import Adaptation, AdaptationError, Observation
from pytest_wpgen.vessels.adaptation import NO_HOOK
from pytest_wpgen.vessels.kernel.lockstep import RUNNING
from pytest_wpgen.vessels.mariner import Mariner, MarinerNavigation
from pytest_wpgen.vessels.npsauv import NPSAUVNavigation
from pytest_wpgen.vessels.remus100 import Remus100Navigation

#: Long enough for every vessel to switch waypoints a few times, short enough to be quick.
T_SHORT = {"mariner": 1200.0, "remus100": 400.0, "npsauv": 400.0}
FIELDS = ("t", "position", "attitude", "velocity", "leg", "cross_track", "vertical_track")


@pytest.fixture(scope="module", params=tuple(T_SHORT))       # the vessels with an adaptation hook (MSS ports)
def vessel(request):
    return vessels.get(request.param)


def assert_identical(a, b, rows=slice(None)):
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(a, name)[rows], getattr(b, name)[rows], err_msg=name)
    for name in a.signals:
        np.testing.assert_array_equal(a.signals[name][rows], b.signals[name][rows], err_msg=name)
    if rows == slice(None):
        assert (a.switch_times, a.reached_all, a.diverged) == (b.switch_times, b.reached_all, b.diverged)


def switch_delta_h_at(t_switch, factor=2.0):
    def planner(obs):
        if obs.t == t_switch:
            return dataclasses.replace(obs.navigation, delta_h=obs.navigation.delta_h * factor)
        return None
    return planner


# ---------------------------------------------------------------------------
# the hook changes nothing unless asked to, and resumes exactly
# ---------------------------------------------------------------------------
def test_a_callback_that_changes_nothing_gives_the_unadapted_run(vessel):
    base = vessel.simulate(noise_seed=3)
    calls = []

    def keep(obs):
        calls.append(obs.t)
        return None

    def same_values(obs):
        return dataclasses.replace(obs.navigation)     # an equal copy: not an adaptation

    for callback in (keep, same_values, lambda obs: obs.navigation):
        traj = vessel.simulate(noise_seed=3, adaptation=callback)
        assert_identical(traj, base)
        assert traj.adaptations == ()
    # called once per period, at t = 1, 2, ... s, never after the last row
    assert calls == [float(k) for k in range(1, len(calls) + 1)]
    assert len(calls) == (len(base.t) - 1) // int(round(1.0 / vessel.h))


def test_the_compiled_loop_resumes_bit_for_bit_from_its_carried_state(vessel):
    """Stop the loop every 7 steps and resume it: the same log as one uninterrupted call."""
    plan = np.ascontiguousarray(vessel.default_waypoints.array)
    n = int(round(T_SHORT[vessel.name] / vessel.h)) + 1

    def run_lockstep(chunk):
        wpt, n_wpt = plan[None].copy(), np.array([len(plan)])
        noise = np.zeros((1, vessel._noise(np.random.default_rng(0), 1).shape[1], 1))
        log = np.empty((n, vessel._layout.n_rows, 1))
        legs = np.empty((n, 1), dtype=np.int16)
        carry = np.empty((vessel._layout.n_carry, 1))
        status = np.full(1, RUNNING)
        rows, k_end = np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64)
        vessel._initial_lanes(wpt, n_wpt, vessel.navigation, carry)
        loop, args = vessel._lockstep(False, wpt, n_wpt, noise, vessel.navigation)
        start = 0
        while True:
            loop(start, min(n, start + chunk), 0, NO_HOOK, 1, carry, log, legs, n_wpt, True, False, status, rows,
                 k_end, args)
            if status[0] != RUNNING or rows[0] == n:
                return log[:rows[0], :, 0], legs[:rows[0], 0], k_end.copy(), carry.copy()
            start = int(rows[0])

    whole = run_lockstep(n)
    pieces = run_lockstep(7)
    for a, b in zip(whole, pieces):
        np.testing.assert_array_equal(a, b)


def test_an_adaptation_changes_the_run_from_its_time_on_deterministically(vessel):
    t_switch = 100.0
    planner = switch_delta_h_at(t_switch)
    base = vessel.simulate(t_final=T_SHORT[vessel.name])
    first = vessel.simulate(t_final=T_SHORT[vessel.name], adaptation=planner)
    again = vessel.simulate(t_final=T_SHORT[vessel.name], adaptation=planner)
    assert_identical(first, again)
    assert first.adaptations == again.adaptations
    (adaptation,) = first.adaptations
    assert isinstance(adaptation, Adaptation)
    assert adaptation.time == t_switch
    assert adaptation.before == vessel.navigation
    assert adaptation.after.delta_h == 2 * vessel.navigation.delta_h
    assert adaptation.changes() == {"delta_h": (vessel.navigation.delta_h, 2 * vessel.navigation.delta_h)}
    assert adaptation.describe().startswith("t = 100.0 s: delta_h ")
    # identical up to the adaptation (row k: the state at t_switch, commands of the new navigation)
    k = int(round(t_switch / vessel.h))
    assert_identical(first, base, slice(0, k))
    np.testing.assert_array_equal(first.position[k], base.position[k])
    assert not np.array_equal(first.cross_track[k:k + 4000], base.cross_track[k:k + 4000])


def test_adaptations_show_in_the_recording(tmp_path):
    ship = vessels.get("mariner")
    traj = ship.simulate(t_final=600.0, adaptation=switch_delta_h_at(300.0))
    schema = str(RrdReader(str(write_recording(tmp_path / "adapted.rrd", traj))).store().schema())
    assert "/adaptation:TextLog:text" in schema and "/adaptation/count" in schema
    reader = RrdReader(str(write_recording(tmp_path / "plain.rrd", ship.simulate(t_final=600.0))))
    assert "/adaptation" not in str(reader.store().schema())


# ---------------------------------------------------------------------------
# what the callback observes
# ---------------------------------------------------------------------------
def test_the_observation_shows_time_state_leg_errors_and_history(vessel):
    seen = {}
    t_look = 150.0

    def look(obs):
        if obs.t == t_look:
            seen["obs"] = obs
            seen["values"] = dict(t=obs.t, step=obs.step, leg=obs.leg, leg_start=obs.leg_start,
                                  cross_track=obs.cross_track, vertical_track=obs.vertical_track,
                                  state=obs.state, position=obs.position, attitude=obs.attitude,
                                  velocity=obs.velocity, navigation=obs.navigation, waypoints=obs.waypoints)
            window = obs.recent(10.0)
            seen["window"] = (window, window.t, window.attitude, window.cross_track, window.leg)
            seen["leg_window"] = obs.recent(current_leg=True)
            with pytest.raises(AttributeError):
                obs.step = 0
        return None

    traj = vessel.simulate(t_final=T_SHORT[vessel.name], adaptation=look)
    v = seen["values"]
    k = int(round(t_look / vessel.h))
    assert v["t"] == t_look and v["step"] == k
    assert v["navigation"] is vessel.navigation and v["waypoints"] == traj.waypoints
    assert v["leg"] == traj.leg[k]
    first_row_of_leg = int(np.flatnonzero(traj.leg == v["leg"])[0])
    assert v["leg_start"] == pytest.approx(traj.t[first_row_of_leg])
    assert v["cross_track"] == traj.cross_track[k - 1] and v["vertical_track"] == traj.vertical_track[k - 1]
    # the state at t is the one the next row logs
    np.testing.assert_array_equal(v["position"], traj.position[k])
    np.testing.assert_array_equal(v["attitude"], traj.attitude[k])
    np.testing.assert_array_equal(v["velocity"], traj.velocity[k])
    assert v["state"].shape == (vessel._layout.n_state,) and not v["state"].flags.writeable
    # the history: read-only views of the run's own log
    window, t, attitude, cross_track, leg = seen["window"]
    assert len(window) == 200
    np.testing.assert_array_equal(t, traj.t[k - 200:k])
    np.testing.assert_array_equal(attitude, traj.attitude[k - 200:k])
    np.testing.assert_array_equal(cross_track, traj.cross_track[k - 200:k])
    np.testing.assert_array_equal(leg, traj.leg[k - 200:k])
    assert np.shares_memory(attitude, traj.attitude) and not attitude.flags.writeable
    assert seen["leg_window"].start == first_row_of_leg
    # after the call: the live state is gone, position & co. remain readable
    obs = seen["obs"]
    assert isinstance(obs, Observation) and "t=150.0 s" in repr(obs)
    with pytest.raises(RuntimeError, match="only while the callback runs"):
        obs.state
    np.testing.assert_array_equal(obs.attitude, traj.attitude[k])


def test_observations_carry_the_navigation_in_effect_and_past_adaptations():
    ship = vessels.get("mariner")
    seen = []

    def planner(obs):
        seen.append((obs.t, obs.navigation.delta_h, len(obs.adaptations)))
        if obs.t in (50.0, 100.0):
            return dataclasses.replace(obs.navigation, delta_h=obs.navigation.delta_h + 100.0)
        return None

    traj = ship.simulate(t_final=150.0, adaptation=planner, adaptation_period=10.0)
    assert [a.time for a in traj.adaptations] == [50.0, 100.0]
    assert seen[4] == (50.0, 500.0, 0) and seen[5] == (60.0, 600.0, 1) and seen[-1] == (150.0, 700.0, 2)


def test_adaptation_periods_of_one_step_and_longer_than_the_run_work():
    ship = vessels.get("mariner")
    calls = []
    ship.simulate(t_final=2.0, adaptation=lambda obs: calls.append(obs.step), adaptation_period=ship.h)
    assert calls == list(range(1, 41))     # the last one before the row at t_final
    calls.clear()
    ship.simulate(t_final=2.0, adaptation=lambda obs: calls.append(obs.step), adaptation_period=5.0)
    assert calls == []


# ---------------------------------------------------------------------------
# bad callbacks and bad periods
# ---------------------------------------------------------------------------
def my_planner(obs):
    if obs.t >= 120.0:
        raise RuntimeError("the planner lost its map")
    return None


def test_a_raising_callback_stops_the_run_with_a_clear_error_and_keeps_the_run():
    ship = vessels.get("mariner")
    with pytest.raises(AdaptationError, match=r"adaptation callback 'my_planner' raised at t = 120\.0 s: "
                                              r"RuntimeError: the planner lost its map") as info:
        ship.simulate(adaptation=my_planner)
    error = info.value
    assert isinstance(error, ValueError)
    assert error.callback == "my_planner" and error.time == 120.0
    assert isinstance(error.__cause__, RuntimeError)
    assert error.trajectory.duration == pytest.approx(120.0 - ship.h)
    np.testing.assert_array_equal(error.trajectory.position, ship.simulate(t_final=120.0).position[:-1])


class NamedPlanner:
    def __init__(self, result):
        self.result = result

    def __call__(self, obs):
        return self.result(obs) if obs.t >= 30.0 else None


@pytest.mark.parametrize("result, message", [
    (lambda obs: {"delta_h": 800.0}, r"'NamedPlanner' returned a dict at t = 30\.0 s; expected a MarinerNavigation or None"),
    (lambda obs: Remus100Navigation(), r"returned a Remus100Navigation at t = 30\.0 s"),
    (lambda obs: _bypassed(obs.navigation, "delta_h", -5.0),
     r"returned an invalid MarinerNavigation at t = 30\.0 s: MarinerNavigation\.delta_h must be a positive number"),
    (lambda obs: dataclasses.replace(obs.navigation, r_switch=3000.0),
     r"returned an invalid MarinerNavigation at t = 30\.0 s: waypoints 0 and 1 .* R_switch = 3000\.0"),
    (lambda obs: dataclasses.replace(obs.navigation, delta_h=-1.0),
     r"raised at t = 30\.0 s: ValueError: MarinerNavigation\.delta_h must be a positive number"),
])
def test_a_callback_returning_something_unusable_is_a_clear_error(result, message):
    with pytest.raises(AdaptationError, match=message):
        vessels.get("mariner").simulate(t_final=100.0, adaptation=NamedPlanner(result))


def _bypassed(navigation, name, value):
    """A navigation whose validation was bypassed (frozen dataclasses can be forced)."""
    forced = dataclasses.replace(navigation)
    object.__setattr__(forced, name, value)
    return forced


def test_an_interrupt_in_the_callback_is_not_wrapped():
    class Stop(BaseException):
        pass

    def interrupt(obs):
        raise Stop()

    with pytest.raises(Stop):
        vessels.get("mariner").simulate(t_final=10.0, adaptation=interrupt)


@pytest.mark.parametrize("period, message", [
    (0.0, "adaptation_period must be a positive number"),
    (-1.0, "adaptation_period must be a positive number"),
    (math.nan, "adaptation_period must be a positive number"),
    (0.07, r"adaptation_period = 0\.07 s is not a multiple of the sample time h = 0\.05 s"),
    ("soon", "adaptation_period must be a number of seconds"),
])
def test_bad_adaptation_periods_are_refused(period, message):
    with pytest.raises(ValueError, match=message):
        vessels.get("mariner").simulate(t_final=10.0, adaptation=lambda obs: None, adaptation_period=period)


def test_a_non_callable_adaptation_is_refused():
    with pytest.raises(TypeError, match="adaptation must be a callable"):
        vessels.get("mariner").simulate(t_final=10.0, adaptation=MarinerNavigation())


@dataclasses.dataclass(frozen=True)
class _FailingAdaptiveMariner(Mariner):
    def simulate(self, waypoints=None, **kwargs):
        return super().simulate(waypoints, adaptation=my_planner, **kwargs)


def test_the_search_reports_a_failing_adaptation_as_a_diverged_case():
    vessel = _FailingAdaptiveMariner()
    task = EvaluationTask(vessel=vessel, plan=vessel.default_waypoints, worst_dist=1e4)
    case = evaluate_case(task, vessel.default_waypoints)
    assert case.diverged
    assert "AdaptationError: adaptation callback 'my_planner' raised at t = 120.0 s" in case.error


# ---------------------------------------------------------------------------
# navigation values are validated where they are made
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("cls, change, name", [
    (MarinerNavigation, {"ekf_alpha_speed": -1.0}, "ekf_alpha_speed"),
    (MarinerNavigation, {"delta_h": True}, "delta_h"),
    (MarinerNavigation, {"gnss_decimation": math.nan}, "gnss_decimation"),
    (MarinerNavigation, {"gnss_decimation": "2"}, "gnss_decimation"),
    (Remus100Navigation, {"delta_v": math.inf}, "delta_v"),
    (Remus100Navigation, {"k_f": "fast"}, "k_f"),
    (NPSAUVNavigation, {"n_increment": -1.0}, "n_increment"),
    (NPSAUVNavigation, {"n_target": "full"}, "n_target"),
    (NPSAUVNavigation, {"allocation_weights": (1, 1, 1, "x")}, "allocation_weights"),
])
def test_navigation_values_are_validated(cls, change, name):
    with pytest.raises(ValueError, match=name):
        cls(**change)


def test_numpy_numbers_are_accepted_as_navigation_values():
    assert MarinerNavigation(delta_h=np.int64(800), gnss_decimation=np.int64(2)).delta_h == 800


# ---------------------------------------------------------------------------
# the adaptation oracles
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def adapted_run():
    def planner(obs):
        if obs.t == 300.0:
            return dataclasses.replace(obs.navigation, delta_h=900.0)
        if obs.t == 500.0:
            return dataclasses.replace(obs.navigation, wn=0.2)
        return None
    return vessels.get("mariner").simulate(t_final=700.0, adaptation=planner)


def test_adaptation_fired_within(adapted_run):
    verdict = adaptation_fired_within(adapted_run, start_time=250.0, within=60.0)
    assert verdict and "adapted at t = 300.0 s, 50.0 s after t = 250.0 s (limit 60 s): delta_h 500 -> 900" \
        in verdict.evidence
    verdict = adaptation_fired_within(adapted_run, start_time=350.0, within=100.0)
    assert not verdict
    assert "no adaptation within 100 s of t = 350.0 s (window 350.0 .. 450.0 s); adaptations at t = 300.0, 500.0 s" \
        in verdict.evidence
    plain = vessels.get("mariner").simulate(t_final=100.0)
    verdict = adaptation_fired_within(plain, 50.0, 100.0)
    assert not verdict and "no adaptation at all; the run ended at t = 100.0 s" in verdict.evidence
    with pytest.raises(ValueError, match="within"):
        adaptation_fired_within(plain, 0.0, -1.0)


def test_adaptation_legitimate(adapted_run):
    assert adaptation_legitimate(adapted_run, {"delta_h": (300.0, 1000.0)})
    verdict = adaptation_legitimate(adapted_run, {"delta_h": (300.0, 1000.0), "wn": (0.02, 0.1)})
    assert not verdict and verdict.evidence == "adaptation at t = 500.0 s set wn = 0.2, outside [0.02, 0.1]"
    assert adaptation_legitimate(adapted_run, {"kp": (None, 100.0)})          # a derived gain, one-sided
    with pytest.raises(ValueError, match="'delta_x'.*its parameters: delta_h, r_switch"):
        adaptation_legitimate(adapted_run, {"delta_x": (0, 1)})
    with pytest.raises(ValueError, match="not an interval"):
        adaptation_legitimate(adapted_run, {"delta_h": (2.0, 1.0)})
    assert adaptation_legitimate(vessels.get("mariner").simulate(t_final=50.0), {"delta_h": (0, 1)}).evidence \
        == "no adaptation made"


def test_no_adaptation(adapted_run):
    assert no_adaptation(adapted_run, 0.0, 299.0)
    verdict = no_adaptation(adapted_run)
    assert not verdict and "2 adaptation(s) during the run; the first at t = 300.0 s (leg 2)" in verdict.evidence


# ---------------------------------------------------------------------------
# the reference MAPE-K navigation of example_tests/, and broken variants of it
# ---------------------------------------------------------------------------
def _load_reference():
    path = Path(__file__).resolve().parent.parent / "example_tests" / "adaptive_navigation.py"
    spec = importlib.util.spec_from_file_location("wpgen_example_adaptive_navigation", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


reference = _load_reference()

#: A Mariner case with an unstable last leg (starting at t = 2132 s) under MSS's navigation.
UNSTABLE_CASE = Waypoints([[0.0, 0.0], [1843.0, -37.0], [4707.0, 4922.0], [2763.0, 7810.0], [6200.0, 11824.0],
                           [9988.0, 12385.0]])


@pytest.mark.parametrize("name", ["mariner", "remus100"])
def test_the_reference_navigation_leaves_the_mss_plan_alone(name):
    traj = vessels.get(name).simulate(adaptation=reference.AdaptiveNavigation.for_vessel(name))
    assert no_adaptation(traj) and traj.reached_all


def test_the_reference_navigation_adapts_in_time_and_legitimately_on_an_unstable_leg():
    from pytest_wpgen.engine.classify import ClassifierSettings, classify_trajectory

    ship = vessels.get("mariner")
    static = ship.simulate(UNSTABLE_CASE)
    # unstable under the raw autocorrelation the reference navigation is tuned on (its overshoot
    # after the turn); the autocovariance reads a single overshoot as stable
    assert classify_trajectory(static, ClassifierSettings(remove_mean=False))[4] == "unstable"
    leg_start = float(static.t[static.leg == 4][0])
    navigation = reference.AdaptiveNavigation.for_vessel("mariner")
    traj = ship.simulate(UNSTABLE_CASE, adaptation=navigation)
    assert adaptation_fired_within(traj, leg_start, 600.0)
    assert adaptation_legitimate(traj, reference.BOUNDS["mariner"])
    assert traj.reached_all
    assert "yaw predicted to oscillate on leg 5" in navigation.log[0][1]
    # the same object serves a second run identically (a new run resets its knowledge)
    again = ship.simulate(UNSTABLE_CASE, adaptation=navigation)
    assert again.adaptations == traj.adaptations


def test_the_oracles_catch_broken_variants_of_the_reference():
    ship = vessels.get("mariner")
    leg_start = float(ship.simulate(UNSTABLE_CASE).t[ship.simulate(UNSTABLE_CASE).leg == 4][0])

    class NeverAdapts(reference.AdaptiveNavigation):
        def execute(self, navigation, changes):
            return None

    deaf = NeverAdapts(**_settings("mariner"))
    verdict = adaptation_fired_within(ship.simulate(UNSTABLE_CASE, adaptation=deaf), leg_start, 600.0)
    assert not verdict and "no adaptation at all" in verdict.evidence

    # a planner whose legitimacy check was switched off and that overshoots the bounds
    reckless = reference.AdaptiveNavigation(**{**_settings("mariner"), "look_ahead_factor": 5.0})
    reckless.legitimate = lambda changes: ""
    verdict = adaptation_legitimate(ship.simulate(UNSTABLE_CASE, adaptation=reckless), reference.BOUNDS["mariner"])
    assert not verdict and "set delta_h = 2500, outside [300, 1500]" in verdict.evidence


def _settings(name):
    navigation = reference.AdaptiveNavigation.for_vessel(name)
    return {f.name: getattr(navigation, f.name) for f in dataclasses.fields(navigation) if not f.name.startswith("_")
            and f.name != "log"}


def test_a_planner_may_simulate_ahead_inside_its_callback():
    """Re-entrant: a Plan step that tries its candidate on a short simulation of its own."""
    ship = vessels.get("mariner")
    tried = []

    def lookahead_planner(obs):
        if obs.t == 60.0:
            candidate = dataclasses.replace(obs.navigation, delta_h=800.0)
            preview = ship.simulate(obs.waypoints, t_final=30.0, navigation=candidate,
                                    adaptation=lambda inner: None)
            tried.append(preview.duration)
            return candidate
        return None

    traj = ship.simulate(t_final=120.0, adaptation=lookahead_planner)
    assert tried == [30.0] and [a.time for a in traj.adaptations] == [60.0]
    assert_identical(traj, ship.simulate(t_final=120.0, adaptation=switch_delta_h_at(60.0, 800.0 / 500.0)))
