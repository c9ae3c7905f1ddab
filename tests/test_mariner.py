"""The Mariner reproduces the real MSS (SIMmariner, LOS mode) - golden runs and behaviour.

Tolerances (``tests/mss_reference.py``, never widened): horizontal position within 1 m
of MSS over the whole run, and every waypoint switch within 1 s of MSS's.
"""

from __future__ import annotations

import numpy as np
import pytest

from pytest_wpgen import Waypoints, vessels

from .mss_reference import (assert_legs_match, assert_reproduces, assert_signals_match,
                             load_reference, reference_names)

MARINER_RUNS = reference_names("mariner") or ["mariner_default"]


@pytest.fixture(scope="module")
def mariner():
    return vessels.get("mariner")


@pytest.mark.parametrize("run", MARINER_RUNS)
def test_reproduces_mss_reference_run(mariner, run):
    ref = load_reference(run)
    traj = mariner.simulate(ref.waypoints, t_final=ref.t_final, stop_at_last_waypoint=False)

    assert_reproduces(traj, ref)


def test_matches_mss_signals_closely_on_the_default_plan(mariner):
    """Beyond the tolerances: the port agrees with MSS to rounding on every logged signal."""
    ref = load_reference("mariner_default")
    traj = mariner.simulate(ref.waypoints, stop_at_last_waypoint=False)
    pairs = {
        "psi": traj.attitude[:, 2],
        "r": traj.velocity[:, 5],
        "y_e": traj.cross_track,
        "delta_cmd": traj.signals["rudder_command"],
        "delta_actual": traj.signals["rudder"],
        "chi_d": traj.signals["chi_d"],
        "U_hat": traj.signals["U_hat"],
        "chi_hat": traj.signals["chi_hat"],
    }
    assert_signals_match(traj, ref, pairs)
    assert_legs_match(traj, ref)


def test_early_stop_keeps_every_leg_sample(mariner):
    full = mariner.simulate(stop_at_last_waypoint=False)
    early = mariner.simulate()
    np.testing.assert_array_equal(early.leg_counts(), full.leg_counts())
    assert early.t[-1] == pytest.approx(full.switch_times[-1])
    assert early.leg[-1] == mariner.default_waypoints.n - 2
    assert (full.leg[len(early.t):] == -1).all()


def test_default_plan_facts(mariner):
    assert mariner.default_waypoints.n == 6
    assert mariner.delta == 400.0
    assert mariner.r_switch == 400.0
    assert mariner.min_wp_distance == 401.0
    assert mariner.navigation.kp == pytest.approx(1.45, abs=5e-3)
    assert mariner.navigation.td == pytest.approx(36.2721, abs=1e-3)
    assert mariner.navigation.ti == pytest.approx(200.0)


def test_trajectory_shapes_and_units(mariner):
    traj = mariner.simulate(t_final=100.0)
    k = traj.t.shape[0]
    assert k == 2001
    assert traj.position.shape == (k, 3) and np.all(traj.position[:, 2] == 0.0)
    assert traj.attitude.shape == (k, 3) and np.all(traj.attitude[:, :2] == 0.0)
    assert traj.velocity.shape == (k, 6)
    assert traj.velocity[0, 0] == pytest.approx(7.7175)     # full surge speed, m/s
    assert np.all(np.diff(traj.t) == pytest.approx(0.05))
    assert not traj.position.flags.writeable


def test_noise_is_reproducible_and_small(mariner):
    quiet = mariner.simulate()
    a = mariner.simulate(noise_seed=3)
    b = mariner.simulate(noise_seed=3)
    np.testing.assert_array_equal(a.position, b.position)
    assert not np.array_equal(a.signals["chi_hat"][:100], quiet.signals["chi_hat"][:100])
    # FACTS.md: with MSS noise on, switch times move by at most 0.05 s, positions by ~1 m
    np.testing.assert_allclose(a.switch_times, quiet.switch_times, atol=0.5)


@pytest.mark.parametrize(
    "plan, message",
    [
        ([[0, 0, 0], [2000, 0, 0]], "2-D"),
        ([[0, 0], [100, 0], [3000, 0]], "R_switch"),
        ([[0, 0], [np.nan, 1]], "non-finite"),
        ([[0, 0]], "at least 2"),
    ],
)
def test_bad_plans_are_refused_with_a_clear_message(mariner, plan, message):
    with pytest.raises(ValueError, match=message):
        mariner.simulate(plan)


@pytest.mark.parametrize("t_final", [0.0, -5.0, float("nan")])
def test_bad_final_time_is_refused(mariner, t_final):
    with pytest.raises(ValueError, match="t_final"):
        mariner.simulate(t_final=t_final)


def test_navigation_change_changes_behaviour(mariner):
    slow_turns = mariner.with_navigation(delta_h=1500.0)
    a = mariner.simulate(t_final=400.0)
    b = slow_turns.simulate(t_final=400.0)
    assert abs(b.cross_track).max() != pytest.approx(abs(a.cross_track).max())


def test_a_hard_turn_is_still_reached(mariner):
    plan = Waypoints([[0, 0], [2000, 0], [2600, 1300], [1400, 1700]])
    traj = mariner.simulate(plan)
    assert traj.reached_all and not traj.diverged
