"""One step of the NPS AUV's closed loop (MSS ``SIMnpsauv.m``, ControlFlag 2) for one block of lanes.

In MSS's order, for each lane::

    ALOS3D -> LOS observers (theta_d, psi_d) -> PID with the just-updated references
    -> propeller command -> allocation and saturation -> ocean-current random walk
    -> log row i -> RK4 of the 17-state model -> forward-Euler integrators

(:func:`..gnc.guidance.alos_3d_track`, :func:`..gnc.observers.los_observer_lanes`,
:func:`..gnc.autopilots.pid_moment`, :mod:`.navigation`, :mod:`.current`, :mod:`.model`; the track
state is read and written by :mod:`..gnc.track`).  MSS quirks kept: the PID integrates
``ssa(theta - theta_d)`` and ``ssa(psi - psi_d)`` without anti-windup; yaw is an integrated state
and is not wrapped; after a missed 5 m sphere the vehicle keeps following the extended leg.

The step runs in the lockstep skeleton (:func:`..kernel.lockstep.make_closed_loop`), one plan per
lane, on the carried state of :mod:`.layout`, compiled per lane capacity (rows a constant distance
apart) and inlined into the loop, so that LLVM vectorises its lane loop and calls libmvec for sin,
cos and atan: the same bits in every lane of any batch.  The current's random walk is computed in
every lane and kept only with the noise on (a branch around the noise reads would keep the lane
loop scalar).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from ..base import record_type
from ..gnc.angles import ssa_lanes
from ..gnc.autopilots import pid_moment
from ..gnc.guidance import alos_3d_track
from ..gnc.observers import los_observer_lanes
from ..gnc.track import cache_leg, load_track, start_track, store_track, switched
from ..kernel import vecmath as vm
from ..kernel.intrinsics import fixed_shape, lane_function
from ..kernel.jit import compiled
from ..kernel.lockstep import make_closed_loop
from ..kernel.logs import log_trajectory
from .current import current_random_walk
from .layout import (C_BETA_C, C_K, C_PSI_INT, C_THETA_INT, C_TRACK, C_V_C, C_W_C, LEAN, N_CARRY, N_NOISE, N_ROWS,
                     ROW_ACTUAL, ROW_COMMAND, ROW_CURRENT, ROW_REFERENCES)
from .model import N_STATE, rk4_step
from .navigation import allocate, propeller_command


@dataclass(frozen=True)
class LoopSettings:
    """Navigation, gains and current as the compiled loop reads them."""

    delta_h: float
    delta_v: float
    gamma_h: float
    gamma_v: float
    m_theta: float
    r_switch: float
    k_f: float
    kp_theta: float
    kd_theta: float
    ki_theta: float
    kp_psi: float
    kd_psi: float
    ki_psi: float
    fin_max: float
    n_max: float
    n_target: float
    n_increment: float
    u_0: float
    n_0: float
    V_c: float
    beta_c: float
    w_c: float
    sigma_beta: float
    sigma_v: float
    sigma_w: float
    beta_max: float
    v_max: float
    w_max: float


LoopRecord = record_type(LoopSettings, "LoopRecord")

# ---------------------------------------------------------------------------
# the lane step (the carried state and the log rows are in .layout)
# ---------------------------------------------------------------------------
@compiled
def _lane(i, noise_row, b, carry, log, noise, has_noise, c, model, b_pseudo, phi, h, lean):
    """Step ``i`` of lane ``b`` (SIMnpsauv, ControlFlag 2) in MSS's order (the module docstring)."""
    lane_function()
    x = (carry[0, b], carry[1, b], carry[2, b], carry[3, b], carry[4, b], carry[5, b], carry[6, b], carry[7, b],
         carry[8, b], carry[9, b], carry[10, b], carry[11, b], carry[12, b], carry[13, b], carry[14, b],
         carry[15, b], carry[16, b])
    k, alpha_hat, beta_hat, theta_d, q_d, psi_d, r_d, leg, can_switch = load_track(carry, C_TRACK, b)
    theta_int = carry[C_THETA_INT, b]
    psi_int = carry[C_PSI_INT, b]
    v_c = carry[C_V_C, b]
    beta_c = carry[C_BETA_C, b]
    w_c = carry[C_W_C, b]

    # ALOS3D -> LOS observers -> PID with the just-updated references
    psi_ref, theta_ref, y_e, z_e, switch, alpha_next, beta_next = alos_3d_track(
        x[6], x[7], x[8], leg, can_switch, alpha_hat, beta_hat,
        c.delta_h, c.delta_v, c.gamma_h, c.gamma_v, c.m_theta, h, c.r_switch)
    theta_d, q_d = los_observer_lanes(theta_d, q_d, theta_ref, h, c.k_f, phi)
    psi_d, r_d = los_observer_lanes(psi_d, r_d, psi_ref, h, c.k_f, phi)
    e_theta = ssa_lanes(x[10] - theta_d)
    e_psi = ssa_lanes(x[11] - psi_d)
    tau_pitch = pid_moment(e_theta, x[4], theta_int, c.kp_theta, c.kd_theta, c.ki_theta)
    tau_yaw = pid_moment(e_psi, x[5], psi_int, c.kp_psi, c.kd_psi, c.ki_psi)

    # propeller command, allocation and saturation, the current's random walk
    fins = allocate(x[0], tau_pitch, tau_yaw, b_pseudo, c.fin_max)
    n_cmd = propeller_command(x[16], c.n_target, c.n_increment, c.n_max)
    # the walk with the noise on, else the current as it is: computed for every lane and selected
    # (a branch around the noise reads would keep the lane loop scalar)
    walked = current_random_walk(v_c, beta_c, w_c, c, h, noise[noise_row, 0, b], noise[noise_row, 1, b],
                                 noise[noise_row, 2, b])
    if has_noise:
        v_c, beta_c, w_c = walked

    # log row i: the state before the step, the step's commands and references
    log_trajectory(log, i, b, lean, (x[6], x[7], x[8]), (x[9], x[10], x[11]), (x[0], x[1], x[2], x[3], x[4], x[5]),
                   y_e, z_e)
    if not lean:
        log[i, ROW_ACTUAL, b] = x[12]
        log[i, ROW_ACTUAL + 1, b] = x[13]
        log[i, ROW_ACTUAL + 2, b] = x[14]
        log[i, ROW_ACTUAL + 3, b] = x[15]
        log[i, ROW_ACTUAL + 4, b] = x[16]
        log[i, ROW_COMMAND, b] = fins[0]
        log[i, ROW_COMMAND + 1, b] = fins[1]
        log[i, ROW_COMMAND + 2, b] = fins[2]
        log[i, ROW_COMMAND + 3, b] = fins[3]
        log[i, ROW_COMMAND + 4, b] = n_cmd
        log[i, ROW_REFERENCES, b] = theta_d
        log[i, ROW_REFERENCES + 1, b] = q_d
        log[i, ROW_REFERENCES + 2, b] = psi_d
        log[i, ROW_REFERENCES + 3, b] = r_d
        log[i, ROW_REFERENCES + 4, b] = psi_ref
        log[i, ROW_REFERENCES + 5, b] = theta_ref
        log[i, ROW_REFERENCES + 6, b] = alpha_hat      # the estimates used (pre-update)
        log[i, ROW_REFERENCES + 7, b] = beta_hat
        log[i, ROW_REFERENCES + 8, b] = tau_pitch
        log[i, ROW_REFERENCES + 9, b] = tau_yaw
        log[i, ROW_CURRENT, b] = v_c
        log[i, ROW_CURRENT + 1, b] = beta_c
        log[i, ROW_CURRENT + 2, b] = w_c

    # RK4 of the 17-state model, then the forward-Euler PID integrators
    x = rk4_step(x, ((fins[0], fins[1], fins[2], fins[3], n_cmd), (v_c, vm.cos(beta_c), vm.sin(beta_c), w_c)),
                 model, h)
    carry[0, b] = x[0]
    carry[1, b] = x[1]
    carry[2, b] = x[2]
    carry[3, b] = x[3]
    carry[4, b] = x[4]
    carry[5, b] = x[5]
    carry[6, b] = x[6]
    carry[7, b] = x[7]
    carry[8, b] = x[8]
    carry[9, b] = x[9]
    carry[10, b] = x[10]
    carry[11, b] = x[11]
    carry[12, b] = x[12]
    carry[13, b] = x[13]
    carry[14, b] = x[14]
    carry[15, b] = x[15]
    carry[16, b] = x[16]
    store_track(carry, C_TRACK, b, k, switch, alpha_next, beta_next, theta_d, q_d, psi_d, r_d)
    carry[C_THETA_INT, b] = theta_int + h * e_theta
    carry[C_PSI_INT, b] = psi_int + h * e_psi
    carry[C_V_C, b] = v_c
    carry[C_BETA_C, b] = beta_c
    carry[C_W_C, b] = w_c


def _make_step(lean: bool, lanes: int):
    """The lockstep step of the NPS AUV for a lane capacity ``lanes`` (:mod:`..kernel.lockstep`), writing
    the full log or (``lean``) the lean one."""
    n_log = len(LEAN) if lean else N_ROWS

    @compiled
    def step(i, noise_row, n_lanes, carry, log, args):
        lane_function()
        wpt, n_wpt, noise, has_noise, c, model, b_pseudo, phi, h = args
        vm.wide_vectors()
        # constant shapes: LLVM sees the rows a constant distance apart (lockstep module)
        carry = fixed_shape(carry, (N_CARRY, lanes))
        log = fixed_shape(log, (n_log, lanes))
        noise = fixed_shape(noise, (N_NOISE, lanes))
        for b in range(n_lanes):
            _lane(i, noise_row, b, carry, log, noise, has_noise, c, model, b_pseudo, phi, h, lean)
        for b in range(n_lanes):
            if switched(carry, C_TRACK, b):     # the next step follows the new leg
                cache_leg(wpt, n_wpt, carry, C_TRACK, b)

    return step


@functools.cache
def closed_loop(lean: bool, lanes: int):
    """The compiled lockstep loop for a lane capacity (built on first use; numba caches each on disk)."""
    return make_closed_loop(_make_step(lean, lanes), N_STATE, C_K)


@compiled
def initial_lanes(wpt, n_wpt, c, carry):
    """The carried state of step 0 of every lane: at its first waypoint heading for the second,
    at ``u_0`` with the propeller at ``n_0``, the current at its initial value."""
    carry[:, :] = 0.0
    for b in range(carry.shape[1]):
        psi_0 = math.atan2(wpt[b, 1, 1] - wpt[b, 0, 1], wpt[b, 1, 0] - wpt[b, 0, 0])
        carry[0, b] = c.u_0
        carry[11, b] = psi_0
        carry[16, b] = c.n_0
        start_track(wpt, n_wpt, psi_0, carry, C_TRACK, b)
        carry[C_V_C, b] = c.V_c
        carry[C_BETA_C, b] = c.beta_c
        carry[C_W_C, b] = c.w_c


