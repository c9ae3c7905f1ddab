"""One step of the Remus 100's closed loop (MSS ``SIMremus100.m``, ControlFlag 4, KinematicsFlag 2)
for every lane of a batch.

In MSS's order, for each lane (one plan per lane; a batch of one is ``Remus100.simulate``):

1. rudder: :func:`.navigation.heading_autopilot` (integral SMC, sat 20 deg);
2. stern planes: :func:`.navigation.pitch_autopilot` (PID on pitch, sat 20 deg);
3. ALOS3D on the cached leg (:func:`..gnc.guidance.alos_3d_track`) gives ``psi_ref``, ``theta_ref``
   (and ``y_e``, ``z_e``, the switch; the lanes that switched cache their new leg after the step);
4. the LOS observers move ``theta_d, q_d`` and ``psi_d, r_d`` (``|r_d| <= r_max``), so the
   autopilots of the *next* step use them (an MSS quirk kept as is);
5. the ocean current follows its schedule (:mod:`.current`);
6. the propeller speed moves 0.1 RPM towards ``n_d``;
7. the row is logged (state before the step, commands of the step);
8. forward Euler on ``nu`` (:func:`.model.nu_dot_lane`), then ``p += h R(q) nu+``, then
   ``q = expm(h Tquat(omega+)) q`` normalised (:func:`..gnc.kinematics.quaternion_update`);
9. ``theta_int += h ssa(theta - theta_d)`` with the already-updated ``theta_d``.

State (13): ``nu = [u, v, w, p, q, r]`` BODY velocities (m/s, rad/s) about CO;
``p = [x_n, y_e, z_d]`` NED position (m, z down); ``quat = [eta, eps1, eps2, eps3]`` BODY to NED.
The carried state is laid out in :mod:`.layout`, its track state (waypoint, estimates, observers,
leg) read and written by :mod:`..gnc.track`.  The step is a :mod:`..kernel.lockstep` step
compiled per lane capacity (rows a constant distance apart, so that LLVM vectorises the lane
loop); transcendentals come from :mod:`..kernel.vecmath` (libmvec), the same bits in every lane.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from ..gnc.angles import ssa_lanes
from ..gnc.guidance import alos_3d_track
from ..gnc.kinematics import euler2q, euler_of_quaternion, quaternion_update
from ..gnc.observers import los_observer_lanes
from ..gnc.saturation import sat
from ..gnc.track import cache_leg, load_track, start_track, store_track, switched
from ..kernel import vecmath as vm
from ..kernel.intrinsics import fixed_shape, lane_function
from ..kernel.jit import compiled
from ..kernel.lockstep import make_closed_loop
from ..kernel.logs import ROW_SIGNALS, log_trajectory
from .current import ocean_current
from .layout import (C_BETA_C, C_K, C_NU, C_N_P, C_POS, C_PSI_INT, C_QUAT, C_THETA_INT, C_TRACK, C_V_C, LEAN,
                     N_CARRY, N_ROWS, N_STATE)
from .model import nu_dot_lane
from .navigation import heading_autopilot, pitch_autopilot, propeller_command

_VECTOR = vm.vector_width()    # doubles per vector of this process's vector path (1: scalar)


class StepConstants(NamedTuple):
    """Lane-uniform numbers of a run, computed once in Python (libm, as the one-plan loop had them)."""

    decay_speed: float          # exp(-h w_speed), exp(-h w_direction) of the current schedule
    decay_direction: float
    observer_phi: float         # exp(-h / T_f) of the LOS observer


@compiled
def _lane(i, noise_row, b, carry, log, noise, p, body, nav, cur, h, t, constants, lean):
    """Step ``i`` (time ``t`` s) of lane ``b``: SIMremus100 mode 4 in MSS's order (the module docstring)."""
    lane_function()
    u = carry[C_NU + 0, b]
    v = carry[C_NU + 1, b]
    w = carry[C_NU + 2, b]
    p_ = carry[C_NU + 3, b]
    q = carry[C_NU + 4, b]
    r = carry[C_NU + 5, b]
    x = carry[C_POS + 0, b]
    y = carry[C_POS + 1, b]
    z = carry[C_POS + 2, b]
    eta = carry[C_QUAT + 0, b]
    e1 = carry[C_QUAT + 1, b]
    e2 = carry[C_QUAT + 2, b]
    e3 = carry[C_QUAT + 3, b]
    k, alpha_hat, beta_hat, theta_d, q_d, psi_d, r_d, leg, can_switch = load_track(carry, C_TRACK, b)
    psi_int = carry[C_PSI_INT, b]
    theta_int = carry[C_THETA_INT, b]
    phi, theta, psi = euler_of_quaternion(eta, e1, e2, e3)

    # 1-2. autopilots, with the references of the previous step
    delta_r, psi_int_next = heading_autopilot(psi, r, psi_d, r_d, psi_int, nav, h)
    delta_s = pitch_autopilot(theta, q, theta_d, theta_int, nav)

    # 3. ALOS3D on the cached leg
    psi_ref, theta_ref, y_e, z_e, switch, alpha_next, beta_next = alos_3d_track(
        x, y, z, leg, can_switch, alpha_hat, beta_hat, nav.delta_h, nav.delta_v,
        nav.gamma_h, nav.gamma_v, nav.m_theta, h, nav.r_switch)

    # 4. LOS observers: the references of the next step
    theta_d, q_d = los_observer_lanes(theta_d, q_d, theta_ref, h, nav.k_f, constants.observer_phi)
    psi_d, r_d = los_observer_lanes(psi_d, r_d, psi_ref, h, nav.k_f, constants.observer_phi)
    r_d = sat(r_d, nav.r_max)

    # 5-6. ocean current (plus this step's noise) and propeller
    v_c, beta_c = ocean_current(t, carry[C_V_C, b], carry[C_BETA_C, b], cur, constants.decay_speed,
                                 constants.decay_direction)
    beta_c += noise[noise_row, 0, b]
    v_c += noise[noise_row, 1, b]
    n_p = propeller_command(carry[C_N_P, b], nav)

    # 7. the log row: the state before the step, the commands of the step
    log_trajectory(log, i, b, lean, (x, y, z), (phi, theta, psi), (u, v, w, p_, q, r), y_e, z_e)
    if not lean:
        log[i, ROW_SIGNALS, b] = delta_r
        log[i, ROW_SIGNALS + 1, b] = -delta_s
        log[i, ROW_SIGNALS + 2, b] = n_p
        log[i, ROW_SIGNALS + 3, b] = theta_d
        log[i, ROW_SIGNALS + 4, b] = q_d
        log[i, ROW_SIGNALS + 5, b] = psi_d
        log[i, ROW_SIGNALS + 6, b] = r_d
        log[i, ROW_SIGNALS + 7, b] = psi_ref
        log[i, ROW_SIGNALS + 8, b] = theta_ref
        log[i, ROW_SIGNALS + 9, b] = alpha_hat
        log[i, ROW_SIGNALS + 10, b] = beta_hat
        log[i, ROW_SIGNALS + 11, b] = v_c
        log[i, ROW_SIGNALS + 12, b] = beta_c
        log[i, ROW_SIGNALS + 13, b] = vm.sqrt(u * u + v * v + w * w)
        log[i, ROW_SIGNALS + 14, b] = eta
        log[i, ROW_SIGNALS + 15, b] = e1
        log[i, ROW_SIGNALS + 16, b] = e2
        log[i, ROW_SIGNALS + 17, b] = e3

    # 8. plant with ui = [delta_r, -delta_s, n_p]; forward Euler on nu, p += h R(q) nu+,
    #    the exact quaternion step with the new angular velocity
    r11 = 1.0 - 2.0 * (e2 * e2 + e3 * e3)
    r12 = 2.0 * (e1 * e2 - e3 * eta)
    r13 = 2.0 * (e1 * e3 + e2 * eta)
    r21 = 2.0 * (e1 * e2 + e3 * eta)
    r22 = 1.0 - 2.0 * (e1 * e1 + e3 * e3)
    r23 = 2.0 * (e2 * e3 - e1 * eta)
    r31 = 2.0 * (e1 * e3 - e2 * eta)
    r32 = 2.0 * (e2 * e3 + e1 * eta)
    r33 = 1.0 - 2.0 * (e1 * e1 + e2 * e2)
    yaw = vm.atan2(2.0 * (eta * e3 + e1 * e2), 1.0 - 2.0 * (e2 * e2 + e3 * e3))   # remus100.m: not normalised
    nu_dot = nu_dot_lane((u, v, w, p_, q, r), r31, r32, r33, yaw, delta_r, -delta_s, n_p, v_c, beta_c,
                          cur.w_c, p, body)
    u += h * nu_dot[0]
    v += h * nu_dot[1]
    w += h * nu_dot[2]
    p_ += h * nu_dot[3]
    q += h * nu_dot[4]
    r += h * nu_dot[5]
    quat = quaternion_update(eta, e1, e2, e3, p_, q, r, h)

    carry[C_NU + 0, b] = u
    carry[C_NU + 1, b] = v
    carry[C_NU + 2, b] = w
    carry[C_NU + 3, b] = p_
    carry[C_NU + 4, b] = q
    carry[C_NU + 5, b] = r
    carry[C_POS + 0, b] = x + h * (r11 * u + r12 * v + r13 * w)
    carry[C_POS + 1, b] = y + h * (r21 * u + r22 * v + r23 * w)
    carry[C_POS + 2, b] = z + h * (r31 * u + r32 * v + r33 * w)
    carry[C_QUAT + 0, b] = quat[0]
    carry[C_QUAT + 1, b] = quat[1]
    carry[C_QUAT + 2, b] = quat[2]
    carry[C_QUAT + 3, b] = quat[3]
    # 9. guidance, observer and integrator states (theta_int with the updated theta_d)
    store_track(carry, C_TRACK, b, k, switch, alpha_next, beta_next, theta_d, q_d, psi_d, r_d)
    carry[C_PSI_INT, b] = psi_int_next
    carry[C_THETA_INT, b] = theta_int + h * ssa_lanes(theta - theta_d)
    carry[C_N_P, b] = n_p
    carry[C_V_C, b] = v_c
    carry[C_BETA_C, b] = beta_c


def _make_step(lean: bool, lanes: int):
    """The lockstep step of the Remus 100 for a lane capacity ``lanes`` (:mod:`..kernel.lockstep`), writing
    the full log or (``lean``) the lean one."""
    n_log = len(LEAN) if lean else N_ROWS

    @compiled
    def step(i, noise_row, n_lanes, carry, log, args):
        lane_function()
        wpt, n_wpt, noise, p, body, nav, cur, h, constants = args
        vm.wide_vectors()
        # constant shapes: LLVM sees the rows a constant distance apart (lockstep module)
        carry = fixed_shape(carry, (N_CARRY, lanes))
        log = fixed_shape(log, (n_log, lanes))
        noise = fixed_shape(noise, (2, lanes))
        t = i * h
        # Spare lanes (a valid plan, never reported) fill the last vector: computing them costs
        # less than the scalar remainder loop would (each scalar vecmath call is a vector call).
        n_run = min(lanes, -(-n_lanes // _VECTOR) * _VECTOR)
        for b in range(n_run):
            _lane(i, noise_row, b, carry, log, noise, p, body, nav, cur, h, t, constants, lean)
        for b in range(n_run):
            if switched(carry, C_TRACK, b):     # the next step follows the new leg
                cache_leg(wpt, n_wpt, carry, C_TRACK, b)

    return step


@functools.cache
def closed_loop(lean: bool, lanes: int):
    """The compiled lockstep loop for a lane capacity (built on first use; numba caches each on disk)."""
    return make_closed_loop(_make_step(lean, lanes), N_STATE, C_K)


@compiled
def initial_lanes(wpt, n_wpt, nav, cur, u_0, carry):
    """The carried state of step 0 of every lane: at the NED origin heading for waypoint 2 at surge ``u_0``."""
    quat = np.empty(4)
    carry[:, :] = 0.0
    for b in range(carry.shape[1]):
        carry[C_NU, b] = u_0
        psi0 = math.atan2(wpt[b, 1, 1] - wpt[b, 0, 1], wpt[b, 1, 0] - wpt[b, 0, 0])
        euler2q(0.0, 0.0, psi0, quat)
        for j in range(4):
            carry[C_QUAT + j, b] = quat[j]
        start_track(wpt, n_wpt, psi0, carry, C_TRACK, b)
        carry[C_N_P, b] = nav.n_start
        carry[C_V_C, b] = cur.v_c0
        carry[C_BETA_C, b] = cur.beta_c0
