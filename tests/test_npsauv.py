"""The NPS AUV reproduces the real MSS (SIMnpsauv, 3-D ALOS, ControlFlag 2) - golden runs,
the model against ``npsauv.m``, the allocation and gains, and the vessel's behaviour.

Tolerances (stated once, never widened): horizontal position within 1 m and depth within
0.5 m of MSS over the whole run, the same number of waypoint switches, each within 1 s
of MSS's.

On chaos: in the perturbed plans (p1, p2) the yaw loop of MSS falls into a
rudder-saturated limit cycle and misses the 5 m switching spheres (FACTS.md sec. 11).
That regime amplifies rounding differences, but by a bounded factor: a 1e-12 m/s change
of the initial surge speed moves p2 by at most 2e-6 m over the 1500 s (p1: 3e-8 m,
default: 5e-11 m), and real MSS itself, run in Octave on reference BLAS instead of
OpenBLAS, differs from its own OpenBLAS run by at most 3e-9 m.  So the whole-run
tolerances are meaningful for all three runs, and the port in fact agrees with MSS to
the CSV's 12 printed digits (position error <= 5e-9 m, every logged signal within 4e-9).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numba import njit

from pytest_wpgen import Waypoints, vessels
from pytest_wpgen.vessels.npsauv import step as npsauv_step
from pytest_wpgen.vessels.npsauv import NPSAUV, NPSAUVNavigation, allocation_matrix
from pytest_wpgen.vessels.npsauv.model import N_STATE, model_records
from pytest_wpgen.vessels.npsauv.parameters import NPSAUVParameters, strip_positions

from .reference_models.npsauv import npsauv_derivatives
from .mss_reference import (assert_legs_match, assert_reproduces, assert_signals_match,
                             load_reference, reference_names)


NPSAUV_RUNS = reference_names("npsauv") or ["npsauv_default"]
KNOWN_RUNS = ["npsauv_default", "npsauv_p1", "npsauv_p2"]


@pytest.fixture(scope="module")
def auv():
    return vessels.get("npsauv")


@pytest.fixture(scope="module")
def reference_trajectories(auv):
    """Each known reference run and the port's full-length trajectory over its plan."""
    runs = {}
    for name in KNOWN_RUNS:
        ref = load_reference(name)
        runs[name] = (ref, auv.simulate(ref.waypoints, t_final=ref.t_final, stop_at_last_waypoint=False))
    return runs


# ---------------------------------------------------------------------------
# golden runs against MSS
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("run", NPSAUV_RUNS)
def test_reproduces_mss_reference_run(auv, run):
    ref = load_reference(run)
    traj = auv.simulate(ref.waypoints, t_final=ref.t_final, stop_at_last_waypoint=False)

    assert_reproduces(traj, ref)


def _mss_signal_pairs(traj):
    s = traj.signals
    return {        "phi": traj.attitude[:, 0], "theta": traj.attitude[:, 1], "psi": traj.attitude[:, 2],
        "u": traj.velocity[:, 0], "v": traj.velocity[:, 1], "w": traj.velocity[:, 2],
        "p": traj.velocity[:, 3], "q": traj.velocity[:, 4], "r": traj.velocity[:, 5],
        "delta_r": s["delta_r"], "delta_s": s["delta_s"], "delta_bp": s["delta_bp"],
        "delta_bs": s["delta_bs"], "n_rpm": s["n"],
        "delta_r_cmd": s["delta_r_cmd"], "delta_s_cmd": s["delta_s_cmd"],
        "delta_bp_cmd": s["delta_bp_cmd"], "delta_bs_cmd": s["delta_bs_cmd"], "n_cmd_rpm": s["n_cmd"],
        "theta_d": s["theta_d"], "psi_d": s["psi_d"], "r_d": s["r_d"],
        "psi_ref": s["psi_ref"], "theta_ref": s["theta_ref"],
        "y_e": traj.cross_track, "z_e": traj.vertical_track,
        "alpha_c_hat": s["alpha_c_hat"], "beta_c_hat": s["beta_c_hat"],
        "Vc": s["V_c"], "betaVc": s["beta_c"], "wc": s["w_c"],
    }


@pytest.mark.parametrize("run", KNOWN_RUNS)
def test_matches_every_mss_signal_to_rounding(reference_trajectories, run):
    """Beyond the tolerances: every logged signal agrees with MSS to 1e-6, limit cycles included."""
    ref, traj = reference_trajectories[run]
    assert_signals_match(traj, ref, _mss_signal_pairs(traj))
    assert_legs_match(traj, ref)


def test_switch_events_match_mss_at_full_rate(reference_trajectories):
    """Each switch happens at MSS's very step (0.05 s), with the vehicle where MSS had it."""
    for ref, traj in reference_trajectories.values():
        events = ref.meta["waypoint_switch_events"]
        steps = np.rint(np.array(traj.switch_times) / traj.h).astype(int)
        assert steps.tolist() == [e["step"] for e in events]          # the row index, t = step h
        for step, event in zip(steps, events):
            np.testing.assert_allclose(traj.position[step], [event["x"], event["y"], event["z"]], atol=1e-6)


def test_the_limit_cycle_amplifies_rounding_only_boundedly(auv, reference_trajectories):
    """Why whole-run tolerances are meaningful in p2: 1e-12 m/s on u_0 moves the end < 1e-4 m."""
    ref, traj = reference_trajectories["npsauv_p2"]
    nudged = dataclasses.replace(auv, u_0=auv.u_0 + 1e-12)
    other = nudged.simulate(ref.waypoints, t_final=ref.t_final, stop_at_last_waypoint=False)
    assert np.abs(other.position - traj.position).max() < 1e-4
    assert other.switch_times == traj.switch_times


# ---------------------------------------------------------------------------
# the lockstep batch: every lane is an MSS run of its own
# ---------------------------------------------------------------------------
def _nudged(plan, seed):
    """``plan`` with every waypoint but the first moved by up to 20 m (depths kept >= 0)."""
    rng = np.random.default_rng(seed)
    out = np.array(plan, dtype=float)
    out[1:] += rng.uniform(-20.0, 20.0, out[1:].shape)
    out[1:, 2] = np.abs(out[1:, 2])
    return out


@pytest.fixture(scope="module")
def reference_batch(auv):
    """The three MSS plans (each one two or three times), interleaved with nudged plans: a batch of 11
    lanes (a kernel of 16 lanes, 5 of them spare), each MSS plan in several positions."""
    refs = [load_reference(name) for name in KNOWN_RUNS]
    t_final = refs[0].t_final
    assert all(ref.t_final == t_final for ref in refs)
    plans, which = [], []
    for j in range(11):
        if j % 2 == 0:
            ref = refs[(j // 2) % 3]
            plans.append(ref.waypoints)
            which.append(ref)
        else:
            plans.append(_nudged(refs[j % 3].waypoints, j))
            which.append(None)
    lanes = auv.simulate_batch(plans, t_final=t_final, stop_at_last_waypoint=False)
    return plans, which, lanes


def test_every_lane_of_a_batch_reproduces_its_mss_run(reference_batch):
    """The golden comparisons (tolerances as above, every signal, every switch) hold for each batch lane."""
    _, which, lanes = reference_batch
    checked = 0
    for ref, traj in zip(which, lanes):
        if ref is None:
            continue
        assert_reproduces(traj, ref)
        assert_signals_match(traj, ref, _mss_signal_pairs(traj))
        assert_legs_match(traj, ref)
        checked += 1
    assert checked == 6


def test_a_batch_lane_equals_the_single_plan_run(auv, reference_batch, reference_trajectories):
    """``simulate(plan)`` is the batch of one: a lane gives the same trajectory (<= 1e-6 m; in fact exactly)."""
    plans, which, lanes = reference_batch
    for plan, ref, lane in zip(plans, which, lanes):
        single = (reference_trajectories[ref.name][1] if ref is not None
                  else auv.simulate(plan, t_final=lane.t[-1] + auv.h / 2, stop_at_last_waypoint=False))
        assert lane.t.shape == single.t.shape
        assert np.abs(lane.position - single.position).max() <= 1e-6
        np.testing.assert_array_equal(lane.position, single.position)
        np.testing.assert_array_equal(lane.attitude, single.attitude)
        np.testing.assert_array_equal(lane.leg, single.leg)
        assert lane.switch_times == single.switch_times
        for name in single.signals:
            np.testing.assert_array_equal(lane.signals[name], single.signals[name])


def test_a_lane_does_not_depend_on_its_neighbours_or_the_batch_size(auv):
    """One plan in batches of 1, 2, 5, 8 and 10 lanes, at different positions, among plans that stop
    at other times (early stop on): bit-identical every time."""
    plan = _nudged(auv.default_waypoints.array, 1)
    others = [_nudged(auv.default_waypoints.array, 100 + j) for j in range(9)]
    alone = auv.simulate(plan)
    batches = [[plan], [others[0], plan], others[:4] + [plan], others[:7] + [plan], others[:3] + [plan] + others[3:]]
    for batch in batches:
        lanes = auv.simulate_batch(batch)
        lane = lanes[next(j for j, p in enumerate(batch) if p is plan)]
        assert lane.t.shape == alone.t.shape
        np.testing.assert_array_equal(lane.position, alone.position)
        np.testing.assert_array_equal(lane.velocity, alone.velocity)
        np.testing.assert_array_equal(lane.signals["delta_r_cmd"], alone.signals["delta_r_cmd"])
        assert lane.switch_times == alone.switch_times and lane.reached_all == alone.reached_all
    assert len({len(lane.t) for lane in auv.simulate_batch(others)}) > 1       # lanes do stop at different rows


def test_the_lean_log_holds_the_full_logs_values(auv):
    plans = [auv.default_waypoints.array] + [_nudged(auv.default_waypoints.array, j) for j in range(4)]
    full = auv.simulate_batch(plans)
    lean = auv.simulate_batch(plans, log="lean")
    for f, g in zip(full, lean):
        np.testing.assert_array_equal(g.position, f.position)
        np.testing.assert_array_equal(g.attitude, f.attitude)
        np.testing.assert_array_equal(g.surge, f.velocity[:, 0])
        np.testing.assert_array_equal(g.sway, f.velocity[:, 1])
        np.testing.assert_array_equal(g.leg, f.leg)
        np.testing.assert_array_equal(g.leg_counts(), f.leg_counts())
        assert g.switch_times == f.switch_times and g.reached_all == f.reached_all


def test_noise_seeds_per_lane_match_the_single_runs(auv):
    plans = [auv.default_waypoints.array, _nudged(auv.default_waypoints.array, 3), auv.default_waypoints.array]
    seeds = [7, None, 8]
    lanes = auv.simulate_batch(plans, t_final=200.0, noise_seeds=seeds)
    for plan, seed, lane in zip(plans, seeds, lanes):
        single = auv.simulate(plan, t_final=200.0, noise_seed=seed)
        np.testing.assert_array_equal(lane.position, single.position)
        np.testing.assert_array_equal(lane.signals["V_c"], single.signals["V_c"])
    assert not np.array_equal(lanes[0].signals["V_c"], lanes[2].signals["V_c"])
    assert np.all(lanes[1].signals["V_c"] == 0.3)


@pytest.mark.slow
def test_the_lane_loop_is_vectorised_with_vector_maths():
    """The compiled step's IR holds a vectorised lane loop with libmvec's vector sin/cos/atan and
    vector square roots (NOTES sec. 7), with the noise on or off (the current's walk is selected,
    not branched around).

    Compiled afresh (the cached kernel has no IR to inspect); on a CPU or system without a
    vector path (no libmvec) there is nothing to check.
    """
    from pytest_wpgen.vessels.kernel import vecmath
    if vecmath.vector_path() == "scalar":
        pytest.skip("no libmvec on this system: the scalar path is used")
    auv = NPSAUV()
    lanes = 16
    width = vecmath.vector_width()
    plan = auv.validate_plan(auv.default_waypoints)
    wpt = np.repeat(plan.array[None], lanes, axis=0)
    n_wpt = np.full(lanes, plan.n)
    carry = np.empty((auv._layout.n_carry, lanes))
    auv._initial_lanes(wpt, n_wpt, auv.navigation, carry)
    _, args = auv._lockstep(False, wpt, n_wpt, np.zeros((1, 3, lanes)), auv.navigation)
    step = njit(error_model="numpy")(npsauv_step._make_step(False, lanes).py_func)   # fresh: cached code has no IR
    step(0, 0, lanes, carry, np.empty((1, auv._layout.n_rows, lanes)), args)
    ir = step.inspect_llvm(step.signatures[0])
    isa = {8: "e", 4: "d", 2: "b"}[width]
    assert "vector.body:" in ir
    assert f"<{width} x double>" in ir
    for name in ("sin", "cos", "atan"):
        assert f"_ZGV{isa}N{width}v_{name}" in ir, name
    assert f"llvm.sqrt.v{width}f64" in ir


# ---------------------------------------------------------------------------
# the model against MSS npsauv.m (values printed by Octave 7.3 with %.17g)
# ---------------------------------------------------------------------------
_MID_P1_STATE = [  # npsauv_p1 at t = 1100 s, in the rudder-saturated limit cycle
    1.3374492614795983, -0.2647686988603575, 0.0431489274858738, 0.004867759357988758,
    -0.0008072837535449296, 0.0034568627358511307, 33.295301536432824, 744.7569473495146,
    107.37447080996459, -0.02177163728602396, -0.648999943394236, 1.246800962549385,
    0.00025299518737128407, 0.2854624395119739, -0.1395416953239046, -0.1395416953239046,
    1300.0338541667177]
_MID_P1_COMMAND = [0.00012815517562688174, 0.2824072697067818, -0.13804824636504695,
                   -0.13804824636504695, 1300.0338541667177]

MSS_DERIVATIVES = [
    (  # the initial state of SIMnpsauv with the first command
        [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, math.atan2(200, 50), 0, 0, 0, 0, 1000],
        [0, 0.0058332742466, -0.00285146087473, -0.00285146087473, 1001],
        (0.3, math.radians(20), 0.1),
        [0.016459620243072026, -0.035517159032062803, 0.015485089501732963, 0.094805093709012023,
         -0.015923296974509199, -0.0043497502231298847, 0.24253562503633289, 0.97014250014533188,
         0, 0, 0, 0, 0, 0.058332742466000002, -0.028514608747299997, -0.028514608747299997, 10],
    ),
    (
        _MID_P1_STATE, _MID_P1_COMMAND, (0.3, math.radians(20), 0.1),
        [0.0014074610377367471, 0.0030808237623652407, -0.0025466251467058504,
         -0.00045397598701142833, 0.0030872741805459099, -0.00044970766575878673,
         0.57985233860894492, 0.89810180723670696, 0.84730114488274433, 0.0022325768919467292,
         -0.00073183681710392654, 0.0043600697856479654, -0.0012484001174440232,
         -0.030551698051921039, 0.014934489588576405, 0.014934489588576405, 0],
    ),
    (  # rolled and pitched, fins beyond their 20 deg limit, propeller beyond 1500 RPM
        [1.4, -0.2, 0.15, 0.05, -0.03, 0.08, 10, -20, 30, 0.2, -0.3, 7.5, 0.5, -0.5, 0.1, -0.2, 1600],
        [0.3, -0.3, 0.2, -0.1, 1500],
        (0.7, -1.2, -0.15),
        [0.039989417699779803, -0.028042261577330287, -0.030737775010529222, -0.49066175195467515,
         0.22657932682009341, -0.13453100523944778, 0.66443885074416331, 1.146536117153246,
         0.51621308166776769, 0.027590059206446135, -0.045295543798842146, 0.07583217759195475,
         -0.49065850398865907, 0.49065850398865907, 1, 1, 0],
    ),
]


@njit
def _derivative(x, u_com, current, model):
    xdot = np.empty(N_STATE)
    npsauv_derivatives(x, (u_com, current[0], current[1], current[2]), model, xdot)
    return xdot


@pytest.mark.parametrize("state, command, current, expected", MSS_DERIVATIVES)
def test_model_derivative_matches_mss_npsauv_m(state, command, current, expected):
    xdot = _derivative(np.array(state, dtype=float), np.array(command, dtype=float), current,
                       model_records(NPSAUVParameters()))
    np.testing.assert_allclose(xdot, expected, rtol=1e-12, atol=1e-15)


def test_mass_and_input_matrices_match_mss():
    p = NPSAUVParameters()
    assert p.mass == pytest.approx(53400 / 9.81)
    m = p.mass_matrix
    np.testing.assert_array_equal(m, m.T)
    assert m[4, 4] == pytest.approx(50022.282327625, rel=1e-15)     # M55, FACTS.md: 50022
    assert m[5, 5] == pytest.approx(20874.056465525, rel=1e-15)     # M66, FACTS.md: 20874
    np.testing.assert_allclose(m @ p.mass_matrix_inverse, np.eye(6), atol=1e-12)
    np.testing.assert_allclose(p.b_delta, [[0, -2731.5, 267.05, 267.05], [-991.89, 0, 0, 0]], rtol=5e-5)


def test_crossflow_strips_are_octaves_range():
    """-L/2 : L/10 : L/2 as an Octave for-loop yields it: 11 stations, the last clipped to L/2."""
    stations = strip_positions(5.3, 10)
    assert stations.shape == (11,)
    assert stations[0] == -2.65 and stations[-1] == 2.65
    assert stations[5] == pytest.approx(4.440892098500626e-16, abs=0)
    assert np.all(np.diff(stations) > 0)


# ---------------------------------------------------------------------------
# allocation and gains (FACTS.md sec. 4)
# ---------------------------------------------------------------------------
def test_allocation_matrix_matches_mss(auv):
    b_pseudo = auv.allocation()
    np.testing.assert_allclose(
        b_pseudo, [[0, -1.0082e-3], [-3.3416e-4, 0], [1.6335e-4, 0], [1.6335e-4, 0]], rtol=5e-5, atol=0)
    np.testing.assert_allclose(auv.parameters.b_delta @ b_pseudo, np.eye(2), atol=1e-12)


def test_allocation_weights_shift_effort_to_the_cheaper_planes(auv):
    b = auv.parameters.b_delta
    even = allocation_matrix(b, (1, 1, 1, 1))
    weighted = allocation_matrix(b, (5, 5, 1, 1))
    assert abs(weighted[1, 0]) < abs(even[1, 0])                # stern plane: 5 times as expensive
    assert abs(weighted[2, 0]) > abs(even[2, 0])                # bow planes take more of the pitch moment
    np.testing.assert_allclose(b @ even, np.eye(2), atol=1e-12)


def test_pid_gains_match_mss(auv):
    g = auv.pid_gains()
    assert (g.kp_theta, g.kp_psi) == pytest.approx((18008.0, 20874.1), abs=0.1)
    assert (g.kd_theta, g.kd_psi) == pytest.approx((48021.4, 33398.5), abs=0.1)
    assert (g.ki_theta, g.ki_psi) == pytest.approx((1080.48, 2087.41), abs=0.01)
    assert g.ki_psi == pytest.approx(g.kp_psi * auv.navigation.wn_psi / 10)


# ---------------------------------------------------------------------------
# the vessel
# ---------------------------------------------------------------------------
def test_default_plan_facts(auv):
    plan = auv.default_waypoints
    assert plan.n == 7 and plan.dim == 3
    np.testing.assert_array_equal(plan.array[:, 2], [0, 10, 100, 200, 200, 200, 150])
    assert (auv.h, auv.t_final, auv.delta) == (0.05, 1500.0, 150.0)
    assert auv.r_switch == 5.0
    assert auv.min_wp_distance == 6.0
    assert auv.max_depth == 1000.0
    nav = auv.navigation
    assert (nav.delta_h, nav.delta_v, nav.gamma_h, nav.k_f) == (20.0, 20.0, 0.001, 0.4)
    assert nav.m_theta == pytest.approx(math.radians(20))


def test_early_stop_keeps_every_leg_sample(auv):
    full = auv.simulate(stop_at_last_waypoint=False)
    early = auv.simulate()
    assert early.reached_all
    np.testing.assert_array_equal(early.leg_counts(), full.leg_counts())
    assert early.t[-1] == pytest.approx(full.switch_times[-1]) == pytest.approx(1429.4)
    assert early.leg[-1] == auv.default_waypoints.n - 2
    assert (full.leg[len(early.t):] == -1).all()
    np.testing.assert_array_equal(early.position, full.position[:len(early.t)])


def test_trajectory_shapes_units_and_first_row(auv):
    traj = auv.simulate(t_final=100.0)
    k = traj.t.shape[0]
    assert k == 2001
    assert traj.position.shape == (k, 3) and traj.attitude.shape == (k, 3)
    assert traj.velocity.shape == (k, 6)
    assert traj.velocity[0, 0] == 1.0                               # u_0, m/s
    assert traj.attitude[0, 2] == pytest.approx(math.atan2(200, 50))
    assert traj.signals["n"][0] == 1000.0                           # actual RPM
    assert traj.signals["n_cmd"][0] == 1001.0                       # actual + 1 RPM
    fins = np.stack([traj.signals[f"delta_{f}_cmd"] for f in ("r", "s", "bp", "bs")])
    assert np.abs(fins).max() <= math.radians(20) + 1e-15
    assert not traj.position.flags.writeable


def test_noise_is_reproducible_and_walks_the_current(auv):
    quiet = auv.simulate(t_final=200.0)
    a = auv.simulate(t_final=200.0, noise_seed=7)
    b = auv.simulate(t_final=200.0, noise_seed=7)
    np.testing.assert_array_equal(a.position, b.position)
    assert np.all(quiet.signals["V_c"] == 0.3)
    assert not np.all(a.signals["V_c"] == 0.3)
    assert np.abs(a.signals["beta_c"]).max() <= math.radians(100)
    assert np.abs(a.signals["w_c"]).max() <= 0.2
    assert auv._noise(np.random.default_rng(0), 11).shape == (11, 3)


def test_a_vehicle_at_rest_diverges_and_is_flagged():
    traj = NPSAUV(u_0=0.0).simulate(t_final=10.0)             # 1/u^2 in the allocation
    assert traj.diverged
    assert len(traj.t) < 201
    assert np.isfinite(traj.position).all()


@pytest.mark.parametrize(
    "plan, message",
    [
        ([[0, 0], [100, 0], [200, 50]], r"3-D .*got shape \(3, 2\)"),
        ([[0, 0, 0], [100, 0, -5], [200, 50, 10]], "waypoint 1 has negative depth"),
        ([[0, 0, 0], [100, 0, 1200]], "beyond the npsauv rating of 1000"),
        ([[0, 0, 0], [3, 0, 2], [200, 50, 10]], "R_switch"),
        ([[0, 0, 0], [np.inf, 1, 1]], "non-finite"),
    ],
)
def test_bad_plans_are_refused_with_a_clear_message(auv, plan, message):
    with pytest.raises(ValueError, match=message):
        auv.simulate(plan)


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(r_switch=0.0), "r_switch"),
        (dict(wn_psi=-1.0), "wn_psi"),
        (dict(allocation_weights=(1, 1, 1)), "allocation_weights"),
        (dict(allocation_weights=(5, 0, 1, 1)), "allocation_weights"),
        (dict(n_target=2000.0), "n_target"),
    ],
)
def test_bad_navigation_is_refused(change, message):
    with pytest.raises(ValueError, match=message):
        NPSAUVNavigation(**change)


def test_navigation_change_changes_behaviour(auv):
    plan = Waypoints([[0, 0, 0], [50, 200, 10], [100, 600, 100]])
    a = auv.simulate(plan, t_final=200.0)
    b = auv.with_navigation(delta_h=60.0).simulate(plan, t_final=200.0)
    assert np.abs(b.cross_track).max() != pytest.approx(np.abs(a.cross_track).max())
    with pytest.raises(TypeError, match="NPSAUVNavigation"):
        auv.simulate(plan, navigation=object())


def test_every_mss_vessel_names_its_model_parameters_alike():
    from pytest_wpgen import vessels

    for name in ("mariner", "remus100", "npsauv"):
        vessel = vessels.get(name)
        assert dataclasses.is_dataclass(vessel.parameters), name
        assert dataclasses.fields(vessel.parameters), name
    auv = vessels.get("npsauv")
    assert auv.model is auv.parameters                      # the former name still reads
    heavier = dataclasses.replace(auv, parameters=dataclasses.replace(auv.parameters, weight=1.1 * 53400.0))
    assert heavier.parameters.mass_matrix[0, 0] > auv.parameters.mass_matrix[0, 0]
