"""The Remus 100 reproduces the real MSS (SIMremus100, 3-D ALOS, quaternions) - golden runs,
behaviour, and the shared hydrodynamics helpers it is built from.

Tolerances (stated once, never widened): horizontal position within 1 m and depth within
0.5 m of MSS over the whole run, the same number of waypoint switches, each within 1 s of MSS's.
"""

from __future__ import annotations

import dataclasses
import math
import pickle
import re

import numba
import numpy as np
import pytest
from scipy.linalg import expm

from pytest_wpgen import Waypoints, vessels
from pytest_wpgen.vessels.kernel import vecmath
from pytest_wpgen.vessels.remus100 import hull as hydro
from pytest_wpgen.vessels.base import to_record
from pytest_wpgen.vessels.remus100 import (
    Remus100,
    Remus100Navigation,
    Remus100Parameters,
    Remus100PitchGains,
)
from pytest_wpgen.vessels.remus100.model import Body, cylinder_cd, nu_dot_lane
from pytest_wpgen.vessels.remus100.parameters import ModelRecord
from pytest_wpgen.vessels.remus100.step import _make_step

from .reference_models import hydro as hydro_reference
from .reference_models.kinematics import rzyx
from .reference_models.remus100 import quaternion_step, remus100_nu_dot

from .mss_reference import (assert_legs_match, assert_reproduces, assert_signals_match,
                             load_reference, reference_names, sample_at)


REMUS_RUNS = reference_names("remus100") or ["remus100_default"]


@pytest.fixture(scope="module")
def remus():
    return vessels.get("remus100")


# ---------------------------------------------------------------------------
# golden runs against MSS
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("run", REMUS_RUNS)
def test_reproduces_mss_reference_run(remus, run):
    ref = load_reference(run)
    # remus100_p2 dives to 120 m, beyond the 100 m rating; MSS checks no rating
    remus = dataclasses.replace(remus, max_depth=None)
    traj = remus.simulate(ref.waypoints, t_final=ref.t_final, stop_at_last_waypoint=False)

    assert_reproduces(traj, ref)


def test_matches_mss_signals_closely_on_the_default_plan(remus):
    """Beyond the tolerances: the port agrees with MSS to rounding on every logged signal."""
    ref = load_reference("remus100_default")
    traj = remus.simulate(ref.waypoints, stop_at_last_waypoint=False)
    t_ref = ref.columns["t"]
    pairs = {
        "phi": traj.attitude[:, 0],
        "theta": traj.attitude[:, 1],
        "u": traj.velocity[:, 0],
        "w": traj.velocity[:, 2],
        "q": traj.velocity[:, 4],
        "r": traj.velocity[:, 5],
        "y_e": traj.cross_track,
        "z_e": traj.vertical_track,
    }
    signals = ("delta_r", "delta_s", "theta_d", "r_d", "theta_ref", "alpha_c_hat",
               "beta_c_hat", "Vc", "betaVc", "q_eta", "U")
    mss_names = {"delta_r": "delta_r_cmd", "delta_s": "delta_s_cmd"}
    pairs.update({mss_names.get(name, name): traj.signals[name] for name in signals})
    assert_signals_match(traj, ref, pairs)
    np.testing.assert_allclose(sample_at(traj.signals["n"], traj.t, t_ref), ref.columns["n_cmd_rpm"],
                               atol=1e-6)
    wrapped = np.angle(np.exp(1j * (sample_at(traj.attitude[:, 2], traj.t, t_ref) - ref.columns["psi"])))
    assert np.abs(wrapped).max() < 1e-6
    assert_legs_match(traj, ref)
    # the switch events are logged at full rate: same steps, same positions
    events = ref.meta["waypoint_switch_events"]
    steps = np.rint(np.array(traj.switch_times) / traj.h).astype(int)
    np.testing.assert_array_equal(steps, [e["step"] for e in events])          # step = t / h
    np.testing.assert_allclose(traj.position[steps], [[e["x"], e["y"], e["z"]] for e in events], atol=1e-6)


def test_early_stop_keeps_every_leg_sample(remus):
    full = remus.simulate(stop_at_last_waypoint=False)
    early = remus.simulate()
    np.testing.assert_array_equal(early.leg_counts(), full.leg_counts())
    assert early.t[-1] == pytest.approx(full.switch_times[-1])
    assert early.reached_all
    np.testing.assert_array_equal(early.position, full.position[:len(early.t)])
    assert (full.leg[len(early.t):] == -1).all()


# ---------------------------------------------------------------------------
# the vessel and its navigation
# ---------------------------------------------------------------------------
def test_default_plan_and_vessel_facts(remus):
    assert isinstance(remus, Remus100)
    assert remus.default_waypoints.n == 7
    np.testing.assert_array_equal(remus.default_waypoints.array[:, 2], [0, 10, 100, 100, 50, 50, 50])
    assert (remus.dim, remus.h, remus.t_final, remus.delta) == (3, 0.05, 1400.0, 150.0)
    assert remus.r_switch == 5.0
    assert remus.min_wp_distance == 6.0
    assert remus.max_depth == remus.depth_rating == 100.0


def test_mass_and_pitch_gains_are_those_of_mss(remus):
    parameters = remus.parameters
    assert parameters.mass == pytest.approx(31.9, abs=1e-3)
    assert parameters.mass_matrix[4, 4] == pytest.approx(7.82735, abs=1e-5)
    gains = remus.navigation.pitch_gains(parameters.mass_matrix[4, 4])
    assert isinstance(gains, Remus100PitchGains)
    assert (gains.kp, gains.kd, gains.ki) == pytest.approx((5.0095, 10.019, 0.40076), abs=1e-4)


def test_trajectory_shapes_and_first_row(remus):
    traj = remus.simulate(t_final=10.0)
    k = traj.t.shape[0]
    assert k == 201
    assert traj.position.shape == (k, 3) and traj.attitude.shape == (k, 3)
    assert traj.velocity.shape == (k, 6)
    assert traj.cross_track.shape == traj.vertical_track.shape == (k,)
    np.testing.assert_array_equal(traj.position[0], [0.0, 0.0, 0.0])
    assert traj.velocity[0, 0] == remus.u_0 == remus.initial_surge == 1.0    # starts at 1 m/s
    assert traj.attitude[0, 2] == pytest.approx(math.atan2(200.0, -20.0))
    assert traj.signals["n"][0] == pytest.approx(1000.1)     # propeller moves before it is used
    assert traj.signals["betaVc"][0] == pytest.approx(math.radians(150.0))
    assert not traj.position.flags.writeable


def test_propeller_reaches_its_setpoint_at_the_rate_limit(remus):
    n = remus.simulate(t_final=200.0).signals["n"]
    assert np.all(np.abs(np.diff(n)) <= 0.1 + 1e-9)
    assert abs(n[-1] - 1300.0) <= 0.1
    assert np.argmax(n >= 1300.0 - 1e-6) * remus.h == pytest.approx(150.0, abs=0.1)


def test_ocean_current_follows_the_mode_4_schedule(remus):
    traj = remus.simulate(stop_at_last_waypoint=False)
    v_c, beta_c, t = traj.signals["Vc"], traj.signals["betaVc"], traj.t
    assert np.all(v_c[t <= 800.0] == 0.5) and v_c[-1] == pytest.approx(0.65, abs=0.01)
    assert np.all(beta_c[t <= 500.0] == pytest.approx(math.radians(150.0)))
    assert beta_c[-1] == pytest.approx(math.radians(160.0), abs=1e-6)


def test_noise_is_reproducible_and_perturbs_only_the_current(remus):
    quiet = remus.simulate(t_final=300.0)
    a = remus.simulate(t_final=300.0, noise_seed=7)
    b = remus.simulate(t_final=300.0, noise_seed=7)
    np.testing.assert_array_equal(a.position, b.position)
    assert not np.array_equal(a.signals["Vc"], quiet.signals["Vc"])
    assert np.abs(a.signals["Vc"] - 0.5).max() < 0.02        # 0.002 randn per step, reset before t = 800
    assert np.abs(a.position - quiet.position).max() < 1.0
    noise = remus._noise(np.random.default_rng(0), 5)
    assert noise.shape == (5, 2)


def test_a_non_finite_state_stops_the_run_as_diverged():
    broken = Remus100(u_0=float("nan"))
    traj = broken.simulate(t_final=10.0)
    assert traj.diverged
    assert traj.t.shape == (1,)


def test_navigation_change_changes_behaviour(remus):
    sluggish = remus.with_navigation(delta_h=60.0)
    a = remus.simulate(t_final=300.0)
    b = sluggish.simulate(t_final=300.0)
    assert isinstance(sluggish.navigation, Remus100Navigation)
    assert abs(b.cross_track).max() != pytest.approx(abs(a.cross_track).max())


def test_vessel_pickles_for_process_pools(remus):
    clone = pickle.loads(pickle.dumps(remus))
    assert clone == remus
    np.testing.assert_array_equal(clone.parameters.mass_matrix, remus.parameters.mass_matrix)
    np.testing.assert_array_equal(clone.simulate(t_final=20.0).position,
                                  remus.simulate(t_final=20.0).position)


def test_changed_parameters_recompute_the_derived_matrices():
    heavier = dataclasses.replace(Remus100Parameters(), spheroid_scale=1.05)
    assert heavier.mass > Remus100Parameters().mass
    assert not heavier.mass_matrix.flags.writeable


@pytest.mark.parametrize(
    "plan, message",
    [
        ([[0, 0], [200, 0], [400, 100]], r"3-D.*shape \(3, 2\)"),
        ([[0, 0, 0], [100, 0, -10], [200, 0, 20]], "negative depth"),
        ([[0, 0, 0], [3, 0, 1], [200, 0, 20]], "R_switch"),
        ([[0, 0, 0], [np.inf, 1, 1]], "non-finite"),
    ],
)
def test_bad_plans_are_refused_with_a_clear_message(remus, plan, message):
    with pytest.raises(ValueError, match=message):
        remus.simulate(plan)


def test_plans_beyond_the_depth_rating_are_refused(remus):
    plan = Waypoints([[0, 0, 0], [-20, 200, 40], [-100, 600, 130]])
    with pytest.raises(ValueError, match="waypoint 2 has depth z = 130.0 m, beyond the remus100 rating of 100.0 m"):
        remus.simulate(plan)


def test_deep_plans_are_simulated_as_mss_does_without_the_rating(remus):
    """MSS mode 4 has no depth limit; the reference runs reach 120 m (rating: 100 m)."""
    plan = Waypoints([[0, 0, 0], [-20, 200, 40], [-100, 600, 130]])
    traj = dataclasses.replace(remus, max_depth=None).simulate(plan)
    assert traj.reached_all and not traj.diverged


@pytest.mark.parametrize("bad", [{"r_switch": -1.0}, {"delta_h": 0.0}, {"k_f": float("nan")},
                                 {"n_rate": -0.1}])
def test_bad_navigation_parameters_are_refused(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        Remus100Navigation(**bad)


# ---------------------------------------------------------------------------
# quaternion kinematics
# ---------------------------------------------------------------------------
def _tquat_omega(w):
    w = np.asarray(w, dtype=float)
    skew = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    top = np.concatenate(([0.0], -w))
    return 0.5 * np.vstack((top, np.column_stack((w, -skew))))


@pytest.mark.parametrize("omega", [[0.0, 0.0, 0.0], [0.01, -0.02, 0.05], [1.0, 2.0, -3.0],
                                   [1e-12, 0.0, 0.0]])
def test_quaternion_step_is_the_matrix_exponential(omega):
    h = 0.05
    q = np.array([0.6, 0.2, -0.3, 0.5])
    q /= np.linalg.norm(q)
    expected = expm(_tquat_omega(omega) * h) @ q
    expected /= np.linalg.norm(expected)
    ours = q.copy()
    quaternion_step(ours, np.array(omega), h)
    np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-14)


# ---------------------------------------------------------------------------
# hydrodynamics helpers (pytest_wpgen.vessels.remus100.hull and the matrix-form references)
# ---------------------------------------------------------------------------
def _skew(a):
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def test_m2c_is_fossens_coriolis_matrix():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(6, 6))
    mass = a @ a.T + 6 * np.eye(6)
    mass[0, 4] += 0.3                    # an asymmetric M is symmetrised first
    nu = rng.normal(size=6)
    sym = 0.5 * (mass + mass.T)
    p1 = sym[:3, :3] @ nu[:3] + sym[:3, 3:] @ nu[3:]
    p2 = sym[3:, :3] @ nu[:3] + sym[3:, 3:] @ nu[3:]
    expected = np.block([[np.zeros((3, 3)), -_skew(p1)], [-_skew(p1), -_skew(p2)]])
    out = np.empty((6, 6))
    hydro_reference.m2c(mass, nu, out)
    np.testing.assert_allclose(out, expected, atol=1e-12)
    assert abs(nu @ out @ nu) < 1e-10           # C is skew: it does no work


def test_spheroid_crb_is_the_cg_form_moved_to_co():
    rng = np.random.default_rng(2)
    m, inertia, r_bg = 31.9, np.array([0.1, 1.5, 1.5]), np.array([0.01, -0.02, 0.03])
    w = rng.normal(size=3)
    crb_cg = np.block([[m * _skew(w), np.zeros((3, 3))], [np.zeros((3, 3)), -_skew(inertia * w)]])
    h = hydro.hmtrx(r_bg)
    out = np.empty((6, 6))
    hydro_reference.spheroid_crb(m, inertia, r_bg, w, out)
    np.testing.assert_allclose(out, h.T @ crb_cg @ h, atol=1e-12)


def test_spheroid_and_imlay_masses_of_the_remus_hull():
    a, b = 1.0096 * 0.8, 1.0096 * 0.095
    mrb, m, inertia = hydro.spheroid(a, b, [0, 0, 0.02])
    assert m == pytest.approx(4 / 3 * math.pi * 1025 * a * b ** 2)
    assert mrb[0, 4] == pytest.approx(m * 0.02) and mrb[4, 4] == pytest.approx(inertia[1] + m * 0.02 ** 2)
    ma = hydro.imlay61(a, b, 0.3)
    assert np.count_nonzero(ma - np.diag(np.diag(ma))) == 0
    assert ma[1, 1] == ma[2, 2] and ma[4, 4] == ma[5, 5]
    assert 0 < ma[0, 0] < ma[1, 1] < 4 / 3 * math.pi * 1026 * a * b ** 2   # slender: little surge added mass
    with pytest.raises(ValueError, match="a > b"):
        hydro.imlay61(0.1, 0.2)


def test_gravity_at_trondheim():
    assert hydro.gravity(math.radians(63.446827)) == pytest.approx(9.8218, abs=1e-4)


def test_submerged_linear_damping():
    mrb = np.diag([30.0, 30, 30, 1, 8, 8])
    ma = np.diag([1.0, 20, 20, 0.1, 3, 3])
    d = hydro.dmtrx_submerged(20, 20, 1, 0.3, 0.8, mrb, ma, 300.0, [0, 0, 0.02], [0, 0, 0])
    w4 = math.sqrt(300 * 0.02 / 1.1)
    w5 = math.sqrt(300 * 0.02 / 11)
    np.testing.assert_allclose(np.diag(d), [31 / 20, 50 / 20, 50 / 20, 1.1 * 0.6 * w4, 11 * 1.6 * w5, 11])


def test_restoring_forces_agree_in_both_attitude_forms():
    phi, theta, psi = 0.3, -0.4, 1.2
    r_bg, r_bb = np.array([0.01, 0.02, 0.05]), np.array([0.0, 0.0, 0.01])
    rot = np.empty((3, 3))
    rzyx(phi, theta, psi, rot)
    g_r, g_e = np.empty(6), np.empty(6)
    hydro_reference.grvect(300.0, 310.0, rot[2], r_bg, r_bb, g_r)
    hydro_reference.gvect(300.0, 310.0, theta, phi, r_bg, r_bb, g_e)
    np.testing.assert_allclose(g_r, g_e, atol=1e-12)
    # neutral buoyancy, CG below CB: a pure righting moment, -(r_bg W) x (R' e_z W)
    hydro_reference.gvect(300.0, 300.0, theta, phi, r_bg, np.zeros(3), g_e)
    np.testing.assert_allclose(g_e[:3], 0.0)
    np.testing.assert_allclose(g_e[3:], -np.cross(r_bg * 300.0, rot.T @ [0, 0, 1.0]), atol=1e-12)


def test_lift_and_drag_of_the_hull():
    b, s, cd_0, alpha, u_r = 0.19, 0.2128, 0.05, 0.1, 1.5
    aspect = b ** 2 / s
    cl = math.pi * aspect / (1 + math.sqrt(1 + (aspect / 2) ** 2)) * alpha
    cd = cd_0 + cl ** 2 / (math.pi * 0.3 * aspect)
    assert hydro_reference.coeff_lift_drag(b, s, cd_0, alpha, 0.0) == pytest.approx((cl, cd))
    out = np.empty(6)
    hydro_reference.force_lift_drag(b, s, cd_0, alpha, u_r, 1026.0, out)
    q = 0.5 * 1026 * u_r ** 2 * s
    np.testing.assert_allclose(out, [-math.cos(alpha) * q * cd + math.sin(alpha) * q * cl, 0,
                                     -math.sin(alpha) * q * cd - math.cos(alpha) * q * cl, 0, 0, 0])


def test_cylinder_drag_follows_the_dnv_table():
    table = hydro.CYLINDER_CD
    kappa_sub = np.interp(1.6 / 0.19, *hydro._KAPPA_SUBCRITICAL.T)
    kappa_super = np.interp(1.6 / 0.19, *hydro._KAPPA_SUPERCRITICAL.T)
    for speed in (1e-4, 0.05, 0.1, 0.5, 2.0, 10.0):
        re = speed * 1.6e6
        expected = np.interp(re, table[:, 0], table[:, 1]) * (kappa_sub if re < 2e5 else kappa_super)
        assert hydro_reference.cylinder_drag(1.6, 0.19, speed * 0.6, speed * 0.8) == pytest.approx(expected)


def test_cross_flow_drag_is_the_strip_sum():
    nu_r = np.array([1.0, 0.2, -0.1, 0.01, 0.05, -0.08])
    length, draft, cd = 1.6, 0.19, 0.9
    x = np.linspace(-0.8, 0.8, 21)
    dx = 0.08
    vh = nu_r[1] + x * nu_r[5]
    vv = nu_r[2] + x * nu_r[4]
    k = -0.5 * 1025 * draft * cd * dx
    expected = [0, k * np.sum(np.abs(vh) * vh), k * np.sum(np.abs(vv) * vv), 0,
                k * np.sum(x * np.abs(vv) * vv), k * np.sum(x * np.abs(vh) * vh)]
    out = np.empty(6)
    hydro_reference.cross_flow_drag(length, draft, cd, nu_r, 1025.0, out, 20)
    np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-15)


def test_ocean_current_helpers():
    u_c, v_c = hydro_reference.current_in_body(0.5, math.radians(150), math.radians(90))
    assert (u_c, v_c) == pytest.approx((0.5 * math.cos(math.radians(60)), 0.5 * math.sin(math.radians(60))))
    x = 0.5
    decay = math.exp(-0.05 * 0.05)
    for _ in range(20000):
        x = hydro_reference.first_order_approach(x, 0.65, decay)
    assert x == pytest.approx(0.65, abs=1e-9)


# ---------------------------------------------------------------------------
# the batched kernel (lanes in lockstep; a batch of one is simulate)
# ---------------------------------------------------------------------------
def _moved_plans(remus, seed, n, spread=40.0):
    """``n`` valid plans: the MSS plan with its later waypoints moved (depth kept in 0 .. 100 m)."""
    rng = np.random.default_rng(seed)
    plans = []
    while len(plans) < n:
        moved = remus.default_waypoints.array.copy()
        moved[1:] += rng.uniform(-spread, spread, moved[1:].shape)
        moved[:, 2] = np.clip(moved[:, 2], 0.0, 100.0)
        try:
            plans.append(remus.validate_plan(moved))
        except ValueError:
            continue
    return plans


def test_every_lane_of_a_batch_matches_mss_signals_closely():
    """The MSS runs among moved plans (lanes 1, 6, 9 of 10): every golden signal of each holds."""
    remus = dataclasses.replace(vessels.get("remus100"), max_depth=None)
    refs = [load_reference(name) for name in REMUS_RUNS]
    plans = _moved_plans(remus, 3, 10)
    where = (1, 6, 9)[:len(refs)]
    for lane, ref in zip(where, refs):
        plans[lane] = ref.waypoints
    lanes = remus.simulate_batch(plans, t_final=refs[0].t_final, stop_at_last_waypoint=False)
    for lane, ref in zip(where, refs):
        traj = lanes[lane]
        assert_reproduces(traj, ref)
        assert_legs_match(traj, ref)
        pairs = {"theta": traj.attitude[:, 1], "u": traj.velocity[:, 0], "z_e": traj.vertical_track,
                 "y_e": traj.cross_track, "delta_r_cmd": traj.signals["delta_r"],
                 "delta_s_cmd": traj.signals["delta_s"], "theta_d": traj.signals["theta_d"],
                 "alpha_c_hat": traj.signals["alpha_c_hat"], "beta_c_hat": traj.signals["beta_c_hat"]}
        if ref.name == "remus100_default":
            assert_signals_match(traj, ref, pairs)


@pytest.mark.parametrize("size, lane", [(1, 0), (7, 6), (8, 7), (9, 8), (16, 3),
                                        pytest.param(17, 16, marks=pytest.mark.slow)])   # 32 lanes: a kernel of its own
def test_a_lane_does_not_depend_on_batch_size_position_or_neighbours(remus, size, lane):
    """The same plan anywhere in a batch of any size (around the vector width, where spare lanes
    fill the last vector) gives the run of ``simulate`` (to 1e-6 m; in fact bit for bit)."""
    plan = _moved_plans(remus, 5, 1)[0]
    others = _moved_plans(remus, 100 + size, size)
    others[lane] = plan
    alone = remus.simulate(plan, t_final=400.0)
    traj = remus.simulate_batch(others, t_final=400.0)[lane]
    np.testing.assert_allclose(traj.position, alone.position, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(traj.position, alone.position)
    np.testing.assert_array_equal(traj.leg, alone.leg)
    assert traj.switch_times == alone.switch_times


def test_depth_rating_in_a_batch_names_the_plan(remus):
    deep = Waypoints([[0, 0, 0], [-20, 200, 40], [-100, 600, 130]])
    plans = [remus.default_waypoints, deep]
    with pytest.raises(ValueError, match=r"plan 1: waypoint 2 has depth z = 130.0 m, beyond the remus100 rating"):
        remus.simulate_batch(plans)
    unrated = dataclasses.replace(remus, max_depth=None)
    lanes = unrated.simulate_batch(plans, log="lean")
    assert all(lane.reached_all and not lane.diverged for lane in lanes)
    assert lanes[1].z.max() > 100.0


def test_the_strip_count_is_mss_and_fixed():
    with pytest.raises(ValueError, match="n_strips must be 20"):
        Remus100Parameters(n_strips=10)


def test_lane_equations_of_motion_are_the_matrix_form():
    """``nu_dot_lane`` (products written out, zeroed C_A terms left out, branch-free Cd(Re)) equals
    ``remus100_nu_dot`` (MSS's matrix form) at random states, currents and commands."""
    parameters = Remus100Parameters()
    p = to_record(ModelRecord, parameters.compiled_constants())
    body = parameters.compiled_body()
    lane_body = Body.of(parameters)
    rng = np.random.default_rng(4)
    work, c_work, expected, rot = np.empty((5, 6)), np.empty((2, 6, 6)), np.empty(6), np.empty((3, 3))
    for _ in range(200):
        nu = np.concatenate((rng.uniform(-0.5, 2.0, 1), rng.normal(0, 0.3, 2), rng.normal(0, 0.2, 3)))
        phi, theta, psi = rng.uniform(-0.4, 0.4), rng.uniform(-0.6, 0.6), rng.uniform(-np.pi, np.pi)
        rzyx(phi, theta, psi, rot)
        delta_r, delta_s = rng.uniform(-0.5, 0.5, 2)                 # beyond the 20 deg saturation too
        n_rpm, v_c, beta_c, w_c = rng.uniform(-200, 1600), rng.uniform(0, 1), rng.uniform(-3, 3), 0.1
        remus100_nu_dot(nu, psi, rot, delta_r, delta_s, n_rpm, v_c, beta_c, w_c, p, body, work, c_work, expected)
        ours = nu_dot_lane(tuple(nu), rot[2, 0], rot[2, 1], rot[2, 2], psi, delta_r, delta_s, n_rpm, v_c, beta_c,
                            w_c, p, lane_body)
        np.testing.assert_allclose(ours, expected, rtol=1e-9, atol=1e-12)


def test_branch_free_cylinder_drag_is_the_dnv_table():
    table = hydro.CYLINDER_CD
    reynolds = np.concatenate((table[:, 0], table[:, 0] * (1 + 1e-9), np.geomspace(1.0, 1e8, 300), [0.0]))
    for re in reynolds:
        assert cylinder_cd(re) == pytest.approx(hydro._interp_clamped(table, re), rel=1e-14, abs=0.0)


@pytest.mark.slow
def test_the_lane_loop_is_vectorised_with_libmvec():
    """The compiled step calls libmvec's vector functions in its lane loop (one more call per
    distinct function than the scalar wrappers, which hold one each), unless this CPU has no
    vector path."""
    if vecmath.vector_path() == "scalar":
        pytest.skip("no libmvec vector path on this machine")
    remus = vessels.get("remus100")
    lanes = 16
    step = numba.njit(error_model="numpy")(_make_step(True, lanes).py_func)   # fresh: cached code has no IR
    wpt = np.repeat(remus.default_waypoints.array[None], lanes, axis=0)
    n_wpt = np.full(lanes, remus.default_waypoints.n)
    carry = np.empty((remus._layout.n_carry, lanes))
    remus._initial_lanes(wpt, n_wpt, remus.navigation, carry)
    _, args = remus._lockstep(True, wpt, n_wpt, np.zeros((1, 2, lanes)), remus.navigation)
    step(0, 0, lanes, carry, np.empty((1, len(remus._layout.lean), lanes)), args)
    ir = step.inspect_llvm(step.signatures[0])
    ir = ir[ir.index("define"):]
    vector_calls = re.findall(r"call <\d+ x double> @(_ZGV\w+)", ir)
    wrappers = set(re.findall(r"define [^@]*@(wpgen_vm_\w+)", ir))
    assert len(vector_calls) >= 2 * len(wrappers) >= 2 * 5, (len(vector_calls), wrappers)
