"""One step of the Mariner's closed loop (MSS ``SIMmariner.m``, ControlFlag 2) for every lane of a batch.

In MSS's order: measure the position (with the MSS noise when on), LOS guidance on the cached
leg (:func:`..gnc.guidance.los_track`; the switch takes effect at the next step), the LOS observer
and the course-rate limit, the PID course autopilot (:func:`.navigation.course_autopilot`), the
log row (the state before the step, the commands of the step), RK4 of :mod:`.model` with the
saturated rudder command, the course-error integral and the rudder low-pass; then the EKF of
:mod:`.ekf` (corrector every ``gnss_decimation``-th step, predictor every step).  The ship has no
speed control: it runs at U0 + u.

The step runs in the lockstep skeleton (:func:`..kernel.lockstep.make_closed_loop`), one plan per
lane, on the carried state of :mod:`.layout`.  The lane loops are vectorised (``vecmath`` for
sin, cos, atan; ``ssa_lanes``): the results agree with the scalar formulas to rounding, and every
lane gets the same bits in any batch.
"""

from __future__ import annotations

import functools
import math

from ..gnc.angles import ssa_lanes
from ..gnc.guidance import los_leg_geometry, los_track
from ..gnc.observers import los_observer_lanes
from ..gnc.saturation import clamp
from ..kernel import vecmath as vm
from ..kernel.intrinsics import fixed_shape, lane_function
from ..kernel.jit import compiled
from ..kernel.lockstep import make_closed_loop
from ..kernel.logs import ROW_ATTITUDE, ROW_POSITION, ROW_SIGNALS, ROW_VELOCITY, ROW_Y_E, ROW_Z_E
from .ekf import ekf_gain, ekf_joseph_row, ekf_predict
from .layout import (C_CHI_D, C_COUNT, C_DELTA_C, C_E_INT, C_K, C_LEG_ANGLE, C_LEG_COS, C_LEG_K, C_LEG_LENGTH,
                     C_LEG_SIN, C_LEG_X, C_LEG_Y, C_MEAS_X, C_MEAS_Y, C_OMEGA_CHI_D, C_P_HAT, C_P_PRD, C_X, C_X_HAT,
                     C_X_PRD, LEAN, N_CARRY, N_ROWS, N_STATE)
from .model import rk4_step
from .navigation import course_autopilot


@compiled
def initial_lanes(wpt, n_wpt, u0, carry):
    """The carried state of step 0 of every lane: at its first waypoint, heading for the second, at ``u0``."""
    for b in range(carry.shape[1]):
        psi0 = math.atan2(wpt[b, 1, 1] - wpt[b, 0, 1], wpt[b, 1, 0] - wpt[b, 0, 0])
        for j in range(carry.shape[0]):
            carry[j, b] = 0.0
        carry[C_X + 5, b] = psi0
        # EKF: x = [x, y, U, chi, omega_chi], P = I
        carry[C_X_PRD + 2, b] = u0
        carry[C_X_PRD + 3, b] = psi0
        for j in range(5):
            carry[C_P_PRD + 6 * j, b] = 1.0
            carry[C_X_HAT + j, b] = carry[C_X_PRD + j, b]
        carry[C_COUNT, b] = 1.0
        carry[C_CHI_D, b] = psi0
        _refresh_leg(wpt, n_wpt, carry, b)


@compiled(inline="always")
def _refresh_leg(wpt, n_wpt, carry, b):
    """Cache lane ``b``'s active-leg geometry (``_C_LEG*``) for its waypoint index ``k``."""
    k = int(carry[C_K, b])
    xk, yk, cos_h, sin_h, length, pi_h = los_leg_geometry(wpt[b], n_wpt[b], k)
    carry[C_LEG_K, b] = k
    carry[C_LEG_X, b] = xk
    carry[C_LEG_Y, b] = yk
    carry[C_LEG_COS, b] = cos_h
    carry[C_LEG_SIN, b] = sin_h
    carry[C_LEG_LENGTH, b] = length
    carry[C_LEG_ANGLE, b] = pi_h


@compiled
def _lane(i, noise_row, b, carry, log, n_wpt, noise, model, nav, h, phi, lean):
    """Step ``i`` of lane ``b`` (SIMmariner, ControlFlag 2) up to the EKF, in MSS's order: measure,
    LOS guidance, LOS observer, course autopilot, log, RK4.  The GNSS fix is kept in
    ``C_MEAS_X``/``C_MEAS_Y`` for the EKF, which runs after it (it reads nothing this writes)."""
    lane_function()
    p = model[0]
    x = (carry[0, b], carry[1, b], carry[2, b], carry[3, b], carry[4, b], carry[5, b], carry[6, b])
    xpos = x[3] + noise[noise_row, 1, b]
    ypos = x[4] + noise[noise_row, 2, b]
    u_hat = carry[C_X_HAT + 2, b]
    chi_hat = carry[C_X_HAT + 3, b]
    omega_chi_hat = carry[C_X_HAT + 4, b]

    # LOS guidance on the cached leg (the switch takes effect at the next step)
    k = carry[C_K, b]
    leg = (carry[C_LEG_X, b], carry[C_LEG_Y, b], carry[C_LEG_COS, b], carry[C_LEG_SIN, b], carry[C_LEG_LENGTH, b],
           carry[C_LEG_ANGLE, b])
    chi_ref, y_e, switch = los_track(xpos, ypos, leg, k < n_wpt[b] - 1, nav.delta_h, nav.r_switch)

    # LOS observer, course-rate limit, PID course autopilot
    chi_d, omega_chi_d = los_observer_lanes(carry[C_CHI_D, b], carry[C_OMEGA_CHI_D, b], chi_ref, h, nav.k_f, phi)
    omega_chi_d = clamp(omega_chi_d, -nav.omega_chi_max, nav.omega_chi_max)
    e = ssa_lanes(chi_hat - chi_d)
    e_int = carry[C_E_INT, b]
    delta_pid = course_autopilot(e, e_int, omega_chi_d, omega_chi_hat, nav)
    delta_c = clamp(carry[C_DELTA_C, b], -nav.rudder_max, nav.rudder_max)

    if lean:
        log[i, 0, b] = x[3]
        log[i, 1, b] = x[4]
        log[i, 2, b] = x[5]
        log[i, 3, b] = p.U0 + x[0]
        log[i, 4, b] = x[1]
    else:
        log[i, ROW_POSITION, b] = x[3]
        log[i, ROW_POSITION + 1, b] = x[4]
        log[i, ROW_POSITION + 2, b] = 0.0
        log[i, ROW_ATTITUDE, b] = 0.0
        log[i, ROW_ATTITUDE + 1, b] = 0.0
        log[i, ROW_ATTITUDE + 2, b] = x[5]
        log[i, ROW_VELOCITY, b] = p.U0 + x[0]
        log[i, ROW_VELOCITY + 1, b] = x[1]
        log[i, ROW_VELOCITY + 2, b] = 0.0
        log[i, ROW_VELOCITY + 3, b] = 0.0
        log[i, ROW_VELOCITY + 4, b] = 0.0
        log[i, ROW_VELOCITY + 5, b] = x[2]
        log[i, ROW_Y_E, b] = y_e
        log[i, ROW_Z_E, b] = 0.0
        log[i, ROW_SIGNALS, b] = x[0]
        log[i, ROW_SIGNALS + 1, b] = -x[6]
        log[i, ROW_SIGNALS + 2, b] = delta_c
        log[i, ROW_SIGNALS + 3, b] = chi_ref
        log[i, ROW_SIGNALS + 4, b] = chi_d
        log[i, ROW_SIGNALS + 5, b] = omega_chi_d
        log[i, ROW_SIGNALS + 6, b] = u_hat
        log[i, ROW_SIGNALS + 7, b] = chi_hat
        log[i, ROW_SIGNALS + 8, b] = omega_chi_hat

    x = rk4_step(x, delta_c, model, h)
    for j in range(N_STATE):
        carry[C_X + j, b] = x[j]
    carry[C_K, b] = k + 1.0 if switch else k
    carry[C_CHI_D, b] = chi_d
    carry[C_OMEGA_CHI_D, b] = omega_chi_d
    carry[C_E_INT, b] = e_int + h * e
    carry[C_DELTA_C, b] = delta_c + h * (delta_pid - delta_c) / nav.t_rudder
    carry[C_MEAS_X, b] = xpos
    carry[C_MEAS_Y, b] = ypos


def _make_step(lean: bool, lanes: int):
    """The lockstep step of the Mariner for a lane capacity ``lanes``, writing the full log or
    (``lean``) the lean one."""
    n_log = len(LEAN) if lean else N_ROWS

    @compiled
    def step(i, noise_row, n_lanes, carry, log, args):
        lane_function()
        vm.wide_vectors()
        wpt, n_wpt, noise, model, nav, h, phi = args
        # constant shapes: LLVM sees the rows a constant distance apart (lockstep module)
        carry = fixed_shape(carry, (N_CARRY, lanes))
        log = fixed_shape(log, (n_log, lanes))
        noise = fixed_shape(noise, (4, lanes))
        for b in range(n_lanes):
            _lane(i, noise_row, b, carry, log, n_wpt, noise, model, nav, h, phi, lean)
        # the EKF (MSS EKF_5states) in phases, each a loop over the lanes; the decimation counter is
        # the same in every lane: the corrector runs (or not) for all of them
        count = int(carry[C_COUNT, 0])
        if count == 1:
            for b in range(n_lanes):
                ekf_gain(carry, b, nav.ekf_r)
            for row in range(5):
                for b in range(n_lanes):
                    ekf_joseph_row(carry, b, row, nav.ekf_r)
            for b in range(n_lanes):
                ekf_predict(carry, b, C_P_HAT, h, nav.ekf_q, nav.ekf_alpha_speed, nav.ekf_alpha_course_rate)
            count = int(nav.gnss_decimation)
        else:
            for b in range(n_lanes):
                for j in range(5):
                    carry[C_X_HAT + j, b] = carry[C_X_PRD + j, b]
                ekf_predict(carry, b, C_P_PRD, h, nav.ekf_q, nav.ekf_alpha_speed, nav.ekf_alpha_course_rate)
            count -= 1
        for b in range(n_lanes):
            carry[C_COUNT, b] = count
            if carry[C_K, b] != carry[C_LEG_K, b]:       # switched: the next step follows the new leg
                _refresh_leg(wpt, n_wpt, carry, b)

    return step


@functools.cache
def closed_loop(lean: bool, lanes: int):
    """The compiled lockstep loop for a lane capacity (built on first use; numba caches each on disk)."""
    return make_closed_loop(_make_step(lean, lanes), N_STATE, C_K)


