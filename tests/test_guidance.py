"""Shared guidance: MSS's LOS switching, ALOS, the LOS observer, ssa/sat (the references), and the
lane forms the simulators run against them."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pytest_wpgen import vessels
from pytest_wpgen.vessels.gnc.angles import ssa_lanes
from pytest_wpgen.vessels.gnc.guidance import alos_3d_leg, alos_3d_track, los_leg_geometry, los_track
from pytest_wpgen.vessels.gnc.observers import los_observer_lanes, observer_decay
from pytest_wpgen.vessels.gnc.saturation import sat

from .reference_models.guidance import alos_3d, los_chi, los_observer, ssa

angles = st.floats(-1e3, 1e3, allow_nan=False)


@given(angles)
def test_ssa_maps_to_minus_pi_pi_and_keeps_the_direction(a):
    w = ssa(a)
    assert -math.pi <= w < math.pi
    assert math.cos(w) == pytest.approx(math.cos(a), abs=1e-9)
    assert math.sin(w) == pytest.approx(math.sin(a), abs=1e-9)


@given(st.floats(-1e6, 1e6), st.floats(1e-6, 1e6))
def test_sat_clips(x, m):
    assert sat(x, m) == min(max(x, -m), m)


def _straight_plan(n, spacing):
    return np.column_stack((np.arange(n) * spacing, np.zeros(n)))


@given(st.lists(st.tuples(st.floats(-500, 5000), st.floats(-500, 500)), min_size=1, max_size=60))
def test_active_leg_never_decreases(positions):
    wpt = np.array([[0.0, 0.0], [1000.0, 0.0], [1500.0, 900.0], [3000.0, 900.0]])
    k = 0
    for x, y in positions:
        _, _, k_next = los_chi(x, y, wpt, k, 500.0, 400.0)
        assert k <= k_next <= min(k + 1, len(wpt) - 1)
        k = k_next


@given(st.floats(0, 2000), st.floats(-300, 300))
def test_switching_is_the_along_track_rule(x, y):
    wpt = _straight_plan(3, 1000.0)
    _, y_e, k_next = los_chi(x, y, wpt, 0, 500.0, 400.0)
    assert y_e == pytest.approx(y)
    assert (k_next == 1) == (1000.0 - x < 400.0)       # not a circle: only the along-track distance counts


def test_after_the_last_waypoint_the_last_bearing_is_held():
    wpt = np.array([[0.0, 0.0], [1000.0, 1000.0]])
    chi_ref, y_e, k = los_chi(5000.0, 5000.0, wpt, 1, 500.0, 400.0)
    assert k == 1
    assert chi_ref == pytest.approx(math.pi / 4)
    assert y_e == pytest.approx(0.0, abs=1e-6)


@settings(max_examples=50)
# no subnormal offsets: the estimate's update h*gamma*y_e/... underflows to a signed zero for them
@given(st.floats(-20, 20, allow_subnormal=False), st.floats(-20, 20, allow_subnormal=False), st.floats(0, 100))
def test_alos_errors_are_the_path_frame_offsets(dy, dz, along):
    wpt = np.array([[0.0, 0.0, 10.0], [100.0, 0.0, 10.0], [200.0, 0.0, 10.0]])
    out = alos_3d(along, dy, 10.0 + dz, wpt, 0, 0.0, 0.0, 20.0, 20.0, 0.001, 0.001, math.radians(20), 0.05, 5.0)
    psi_ref, theta_ref, y_e, z_e, alpha_c, beta_c, k_next, alpha_next, beta_next = out
    assert y_e == pytest.approx(dy, abs=1e-9)
    assert z_e == pytest.approx(dz, abs=1e-9)
    assert psi_ref == pytest.approx(-math.atan(dy / 20.0))
    inside = math.dist((along, dy, 10.0 + dz), (100.0, 0.0, 10.0)) < 5.0
    assert k_next == (1 if inside else 0)
    assert (alpha_c, beta_c) == (0.0, 0.0)
    assert math.copysign(1, beta_next) == math.copysign(1, dy) or dy == 0


def test_alos_projection_stops_the_estimate_beyond_its_bound():
    wpt = np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 0.0]])
    bound = math.radians(20)
    *_, beta_next = alos_3d(10.0, 5.0, 0.0, wpt, 0, 0.0, bound + 0.01, 20.0, 20.0, 0.001, 0.001, bound, 0.05, 5.0)
    assert beta_next == bound + 0.01


def test_los_observer_converges_to_a_constant_command():
    angle, rate = 0.0, 0.0
    for _ in range(4000):
        angle, rate = los_observer(angle, rate, 0.5, 0.05, 0.2)
    assert angle == pytest.approx(0.5, abs=1e-6)
    assert rate == pytest.approx(0.0, abs=1e-6)


def test_two_simulations_never_share_guidance_state():
    ship = vessels.get("mariner")
    first = ship.simulate(t_final=300.0)
    ship.simulate([[0, 0], [0, 3000], [3000, 3000]], t_final=300.0)
    again = ship.simulate(t_final=300.0)
    np.testing.assert_array_equal(first.position, again.position)


def test_the_compiled_cache_is_cleared_when_a_kernel_source_changes(tmp_path, monkeypatch):
    from pytest_wpgen.vessels.kernel.jit import refresh_stale_cache

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)     # the in-tree cache (a cache of yours is left alone)

    (tmp_path / "guidance.py").write_text("x = 1\n")
    cache = tmp_path / "__pycache__"
    assert refresh_stale_cache(tmp_path)              # first look: no stamp yet
    (cache / "mariner._closed_loop-1.py311.nbi").write_text("index")
    assert not refresh_stale_cache(tmp_path)          # sources unchanged: cache kept
    assert (cache / "mariner._closed_loop-1.py311.nbi").exists()
    (tmp_path / "guidance.py").write_text("x = 2\n")  # a callee changed
    assert refresh_stale_cache(tmp_path)
    assert not list(cache.glob("*.nbi"))


# ---------------------------------------------------------------------------
# the lane forms the simulators run are MSS's laws (the references above)
# ---------------------------------------------------------------------------
@given(angles)
def test_the_lane_ssa_is_mss_ssa(a):
    assert math.cos(ssa_lanes(a)) == pytest.approx(math.cos(ssa(a)), abs=1e-12)
    assert abs(ssa_lanes(a) - ssa(a)) < 1e-12 or abs(abs(ssa_lanes(a) - ssa(a)) - 2 * math.pi) < 1e-12


_PLAN_2D = np.array([[0.0, 0.0], [1000.0, 200.0], [1500.0, 900.0], [3000.0, 900.0]])
_PLAN_3D = np.array([[0.0, 0.0, 0.0], [100.0, 20.0, 10.0], [150.0, 90.0, 40.0], [300.0, 90.0, 40.0]])


@settings(max_examples=100)
@given(st.floats(-500, 3500), st.floats(-800, 1500), st.integers(0, 3))
def test_los_track_on_the_cached_leg_is_loschi(x, y, k):
    chi_ref, y_e, k_next = los_chi(x, y, _PLAN_2D, k, 500.0, 400.0)
    leg = los_leg_geometry(_PLAN_2D, 4, k)
    lane_chi, lane_y_e, switch = los_track(x, y, leg, k < 3, 500.0, 400.0)
    assert lane_chi == pytest.approx(chi_ref, rel=1e-14, abs=1e-14)     # libmvec atan: < 4 ulp
    assert lane_y_e == pytest.approx(y_e, rel=1e-12, abs=1e-9)
    assert k + int(switch) == k_next


@settings(max_examples=100)
@given(st.floats(-50, 350), st.floats(-60, 150), st.floats(-20, 60), st.integers(0, 3),
       st.floats(-0.4, 0.4), st.floats(-0.4, 0.4))
def test_alos_track_on_the_cached_leg_is_alos3d(x, y, z, k, alpha_hat, beta_hat):
    gains = (20.0, 20.0, 0.001, 0.001, math.radians(20), 0.05, 5.0)
    psi_ref, theta_ref, y_e, z_e, _, _, k_next, alpha_next, beta_next = alos_3d(
        x, y, z, _PLAN_3D, k, alpha_hat, beta_hat, *gains)
    lane = alos_3d_track(x, y, z, alos_3d_leg(_PLAN_3D, 4, k), k < 3, alpha_hat, beta_hat, *gains)
    lane_psi, lane_theta, lane_y_e, lane_z_e, switch, lane_alpha, lane_beta = lane
    for ours, theirs in ((lane_psi, psi_ref), (lane_theta, theta_ref), (lane_y_e, y_e), (lane_z_e, z_e),
                         (lane_alpha, alpha_next), (lane_beta, beta_next)):
        assert ours == pytest.approx(theirs, rel=1e-12, abs=1e-12)
    assert k + int(switch) == k_next


@given(st.floats(-3, 3), st.floats(-0.5, 0.5), st.floats(-3, 3), st.floats(0.05, 2.0))
def test_the_lane_observer_with_its_pole_is_losobserver(angle, rate, command, k_f):
    expected = los_observer(angle, rate, command, 0.05, k_f)
    ours = los_observer_lanes(angle, rate, command, 0.05, k_f, observer_decay(0.05, k_f))
    assert ours == pytest.approx(expected, rel=1e-12, abs=1e-12)
