"""One step of the NPS AUV's closed loop (MSS ``SIMnpsauv.m``, ControlFlag 2) for one block of lanes.

In MSS's order, for each lane::

    ALOS3D -> LOS observers (theta_d, psi_d) -> PID with the just-updated references
    -> propeller command -> allocation and saturation -> ocean-current random walk
    -> log row i -> RK4 of the 17-state model -> forward-Euler integrators

(:func:`..gnc.guidance.alos_3d_track`, :func:`..gnc.observers.los_observer_lanes`,
:func:`..gnc.autopilots.pid_moment`, :mod:`.navigation`, :mod:`.current`, :mod:`.model`).  MSS quirks
kept: the PID integrates ``ssa(theta - theta_d)`` and ``ssa(psi - psi_d)`` without anti-windup; yaw
is an integrated state and is not wrapped; after a missed 5 m sphere the vehicle keeps following
the extended leg.

The step runs in the block form of the lockstep skeleton (:func:`..kernel.lockstep.make_block_loop`
says why): the lanes run in blocks of :data:`.layout.LANES` (the doubles of one vector of this CPU's
vector path), every row of a block at a compile-time offset, so that LLVM vectorises the step's
lane loop and calls libmvec for sin, cos and atan.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from ..base import record_type
from ..gnc.angles import ssa_lanes
from ..gnc.autopilots import pid_moment
from ..gnc.guidance import alos_3d_leg, alos_3d_track
from ..gnc.observers import los_observer_lanes
from ..kernel import vecmath as vm
from ..kernel.jit import compiled
from ..kernel.lockstep import make_block_loop
from ..kernel.logs import ROW_ATTITUDE, ROW_POSITION, ROW_VELOCITY, ROW_Y_E, ROW_Z_E
from .current import current_random_walk
from .layout import (B_LOG, B_NOISE, C_ALPHA_HAT, C_BETA_C, C_BETA_HAT, C_CAN_SWITCH, C_COS_H, C_COS_V, C_K, C_LEG,
                     C_LEG_K, C_PI_H, C_PI_V, C_PSI_D, C_PSI_INT, C_Q_D, C_R_D, C_SIN_H, C_SIN_V, C_THETA_D,
                     C_THETA_INT, C_V_C, C_W_C, C_X_K, C_X_NEXT, C_Y_K, C_Y_NEXT, C_Z_K, C_Z_NEXT, LANES, N_BLOCK,
                     N_CARRY, N_NOISE, ROW_ACTUAL, ROW_COMMAND, ROW_CURRENT, ROW_REFERENCES)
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
# the lane step (the layouts are in .layout; the block loop is kernel.lockstep.make_block_loop)
# ---------------------------------------------------------------------------
@compiled(inline="always")
def _state(cc, b):
    """The 17 model states of lane ``b`` of a block, as a tuple (kept in registers)."""
    return (cc[0 * LANES + b], cc[1 * LANES + b], cc[2 * LANES + b], cc[3 * LANES + b], cc[4 * LANES + b],
            cc[5 * LANES + b], cc[6 * LANES + b], cc[7 * LANES + b], cc[8 * LANES + b], cc[9 * LANES + b],
            cc[10 * LANES + b], cc[11 * LANES + b],
            cc[12 * LANES + b], cc[13 * LANES + b], cc[14 * LANES + b], cc[15 * LANES + b], cc[16 * LANES + b])


@compiled(inline="always")
def _put_state(cc, b, x):
    """Store the 17-tuple ``x`` as lane ``b``'s model state (constant indices: a tuple indexed by a
    loop counter is a ``switch`` that keeps the lane loop scalar)."""
    cc[0 * LANES + b] = x[0]
    cc[1 * LANES + b] = x[1]
    cc[2 * LANES + b] = x[2]
    cc[3 * LANES + b] = x[3]
    cc[4 * LANES + b] = x[4]
    cc[5 * LANES + b] = x[5]
    cc[6 * LANES + b] = x[6]
    cc[7 * LANES + b] = x[7]
    cc[8 * LANES + b] = x[8]
    cc[9 * LANES + b] = x[9]
    cc[10 * LANES + b] = x[10]
    cc[11 * LANES + b] = x[11]
    cc[12 * LANES + b] = x[12]
    cc[13 * LANES + b] = x[13]
    cc[14 * LANES + b] = x[14]
    cc[15 * LANES + b] = x[15]
    cc[16 * LANES + b] = x[16]




@compiled(inline="always")
def _put_leg(cc, b, wpt, n, k):
    """Cache leg ``k`` of the plan ``wpt`` (``n`` waypoints) in lane ``b``'s carried state."""
    leg = alos_3d_leg(wpt, n, k)
    cc[C_X_K * LANES + b] = leg[0]
    cc[C_Y_K * LANES + b] = leg[1]
    cc[C_Z_K * LANES + b] = leg[2]
    cc[C_X_NEXT * LANES + b] = leg[3]
    cc[C_Y_NEXT * LANES + b] = leg[4]
    cc[C_Z_NEXT * LANES + b] = leg[5]
    cc[C_PI_H * LANES + b] = leg[6]
    cc[C_PI_V * LANES + b] = leg[7]
    cc[C_COS_H * LANES + b] = leg[8]
    cc[C_SIN_H * LANES + b] = leg[9]
    cc[C_COS_V * LANES + b] = leg[10]
    cc[C_SIN_V * LANES + b] = leg[11]
    cc[C_CAN_SWITCH * LANES + b] = 1.0 if k < n - 1 else 0.0
    cc[C_LEG_K * LANES + b] = k


def _make_step(lean: bool, width: int):
    """The step of one block of ``width`` lanes, writing the full log or (``lean``) the lean one."""

    @compiled
    def step(block, has_noise, args):
        """One step of the block's lanes; returns how many switched waypoint."""
        c, model, b_pseudo, phi, h = args
        switched = 0
        for b in range(width):          # a compile-time trip count: the loop LLVM vectorises
            # lane b, in MSS's order: ALOS3D -> LOS observers -> PID with the just-updated references
            # -> propeller command -> allocation and saturation -> current random walk -> log row
            # (full or lean) -> RK4 of the 17-state model -> forward-Euler PID integrators

            x = _state(block, b)
            k = block[C_K * LANES + b]
            alpha_hat = block[C_ALPHA_HAT * LANES + b]
            beta_hat = block[C_BETA_HAT * LANES + b]
            theta_d = block[C_THETA_D * LANES + b]
            q_d = block[C_Q_D * LANES + b]
            psi_d = block[C_PSI_D * LANES + b]
            r_d = block[C_R_D * LANES + b]
            theta_int = block[C_THETA_INT * LANES + b]
            psi_int = block[C_PSI_INT * LANES + b]
            v_c = block[C_V_C * LANES + b]
            beta_c = block[C_BETA_C * LANES + b]
            w_c = block[C_W_C * LANES + b]
            leg = (block[C_X_K * LANES + b], block[C_Y_K * LANES + b], block[C_Z_K * LANES + b],
                   block[C_X_NEXT * LANES + b], block[C_Y_NEXT * LANES + b], block[C_Z_NEXT * LANES + b],
                   block[C_PI_H * LANES + b], block[C_PI_V * LANES + b], block[C_COS_H * LANES + b],
                   block[C_SIN_H * LANES + b],
                   block[C_COS_V * LANES + b], block[C_SIN_V * LANES + b])

            psi_ref, theta_ref, y_e, z_e, switch, alpha_next, beta_next = alos_3d_track(
                x[6], x[7], x[8], leg, block[C_CAN_SWITCH * LANES + b] != 0.0, alpha_hat, beta_hat,
                c.delta_h, c.delta_v, c.gamma_h, c.gamma_v, c.m_theta, h, c.r_switch)
            theta_d, q_d = los_observer_lanes(theta_d, q_d, theta_ref, h, c.k_f, phi)
            psi_d, r_d = los_observer_lanes(psi_d, r_d, psi_ref, h, c.k_f, phi)

            e_theta = ssa_lanes(x[10] - theta_d)
            e_psi = ssa_lanes(x[11] - psi_d)
            tau_pitch = pid_moment(e_theta, x[4], theta_int, c.kp_theta, c.kd_theta, c.ki_theta)
            tau_yaw = pid_moment(e_psi, x[5], psi_int, c.kp_psi, c.kd_psi, c.ki_psi)
            fins = allocate(x[0], tau_pitch, tau_yaw, b_pseudo, c.fin_max)
            n_cmd = propeller_command(x[16], c.n_target, c.n_increment, c.n_max)
            if has_noise:
                v_c, beta_c, w_c = current_random_walk(
                    v_c, beta_c, w_c, c, h, block[B_NOISE * LANES + b], block[(B_NOISE + 1) * LANES + b],
                    block[(B_NOISE + 2) * LANES + b])

            # log row i: the state before the step, the step's commands and references
            if not lean:
                block[(B_LOG + ROW_POSITION) * LANES + b] = x[6]
                block[(B_LOG + ROW_POSITION + 1) * LANES + b] = x[7]
                block[(B_LOG + ROW_POSITION + 2) * LANES + b] = x[8]
                block[(B_LOG + ROW_ATTITUDE) * LANES + b] = x[9]
                block[(B_LOG + ROW_ATTITUDE + 1) * LANES + b] = x[10]
                block[(B_LOG + ROW_ATTITUDE + 2) * LANES + b] = x[11]
                block[(B_LOG + ROW_VELOCITY) * LANES + b] = x[0]
                block[(B_LOG + ROW_VELOCITY + 1) * LANES + b] = x[1]
                block[(B_LOG + ROW_VELOCITY + 2) * LANES + b] = x[2]
                block[(B_LOG + ROW_VELOCITY + 3) * LANES + b] = x[3]
                block[(B_LOG + ROW_VELOCITY + 4) * LANES + b] = x[4]
                block[(B_LOG + ROW_VELOCITY + 5) * LANES + b] = x[5]
                block[(B_LOG + ROW_Y_E) * LANES + b] = y_e
                block[(B_LOG + ROW_Z_E) * LANES + b] = z_e
                block[(B_LOG + ROW_ACTUAL) * LANES + b] = x[12]
                block[(B_LOG + ROW_ACTUAL + 1) * LANES + b] = x[13]
                block[(B_LOG + ROW_ACTUAL + 2) * LANES + b] = x[14]
                block[(B_LOG + ROW_ACTUAL + 3) * LANES + b] = x[15]
                block[(B_LOG + ROW_ACTUAL + 4) * LANES + b] = x[16]
                block[(B_LOG + ROW_COMMAND) * LANES + b] = fins[0]
                block[(B_LOG + ROW_COMMAND + 1) * LANES + b] = fins[1]
                block[(B_LOG + ROW_COMMAND + 2) * LANES + b] = fins[2]
                block[(B_LOG + ROW_COMMAND + 3) * LANES + b] = fins[3]
                block[(B_LOG + ROW_COMMAND + 4) * LANES + b] = n_cmd
                block[(B_LOG + ROW_REFERENCES) * LANES + b] = theta_d
                block[(B_LOG + ROW_REFERENCES + 1) * LANES + b] = q_d
                block[(B_LOG + ROW_REFERENCES + 2) * LANES + b] = psi_d
                block[(B_LOG + ROW_REFERENCES + 3) * LANES + b] = r_d
                block[(B_LOG + ROW_REFERENCES + 4) * LANES + b] = psi_ref
                block[(B_LOG + ROW_REFERENCES + 5) * LANES + b] = theta_ref
                block[(B_LOG + ROW_REFERENCES + 6) * LANES + b] = alpha_hat      # the estimates used (pre-update)
                block[(B_LOG + ROW_REFERENCES + 7) * LANES + b] = beta_hat
                block[(B_LOG + ROW_REFERENCES + 8) * LANES + b] = tau_pitch
                block[(B_LOG + ROW_REFERENCES + 9) * LANES + b] = tau_yaw
                block[(B_LOG + ROW_CURRENT) * LANES + b] = v_c
                block[(B_LOG + ROW_CURRENT + 1) * LANES + b] = beta_c
                block[(B_LOG + ROW_CURRENT + 2) * LANES + b] = w_c
            else:                                       # LEAN
                block[(B_LOG + 0) * LANES + b] = x[6]
                block[(B_LOG + 1) * LANES + b] = x[7]
                block[(B_LOG + 2) * LANES + b] = x[8]
                block[(B_LOG + 3) * LANES + b] = x[9]
                block[(B_LOG + 4) * LANES + b] = x[10]
                block[(B_LOG + 5) * LANES + b] = x[11]
                block[(B_LOG + 6) * LANES + b] = x[0]
                block[(B_LOG + 7) * LANES + b] = x[1]

            x_next = rk4_step(x, ((fins[0], fins[1], fins[2], fins[3], n_cmd),
                                  (v_c, vm.cos(beta_c), vm.sin(beta_c), w_c)), model, h)
            _put_state(block, b, x_next)
            block[C_K * LANES + b] = k + 1.0 if switch else k
            block[C_ALPHA_HAT * LANES + b] = alpha_next
            block[C_BETA_HAT * LANES + b] = beta_next
            block[C_THETA_D * LANES + b] = theta_d
            block[C_Q_D * LANES + b] = q_d
            block[C_PSI_D * LANES + b] = psi_d
            block[C_R_D * LANES + b] = r_d
            block[C_THETA_INT * LANES + b] = theta_int + h * e_theta
            block[C_PSI_INT * LANES + b] = psi_int + h * e_psi
            block[C_V_C * LANES + b] = v_c
            block[C_BETA_C * LANES + b] = beta_c
            block[C_W_C * LANES + b] = w_c
            switched += 1 if switch else 0
        return switched

    return step


@compiled
def _refresh_legs(block, lane_of, args):
    """After a step with a switch: the lanes whose ``k`` moved get their new leg (the next step follows it)."""
    wpt, n_wpt = args
    for b in range(LANES):
        if block[C_K * LANES + b] != block[C_LEG_K * LANES + b]:
            lane = lane_of[b]
            _put_leg(block, b, wpt[lane], n_wpt[lane], int(block[C_K * LANES + b]))


def closed_loop(lean: bool, lanes: int):
    """The compiled lockstep loop for a batch of ``lanes`` lanes (any capacity: one loop over blocks)."""
    return _block_kernel(bool(lean), LANES)


@functools.cache
def _block_kernel(lean: bool, width: int):
    """The compiled lockstep loop over blocks of ``width`` lanes (built on first use, cached on disk)."""
    return make_block_loop(_make_step(lean, width), _refresh_legs, width, N_STATE, C_K, N_CARRY, B_LOG, B_NOISE,
                           N_NOISE, N_BLOCK)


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
        carry[C_PSI_D, b] = psi_0
        carry[C_V_C, b] = c.V_c
        carry[C_BETA_C, b] = c.beta_c
        carry[C_W_C, b] = c.w_c
        leg = alos_3d_leg(wpt[b], n_wpt[b], 0)
        for j in range(12):
            carry[C_LEG + j, b] = leg[j]
        carry[C_CAN_SWITCH, b] = 1.0 if n_wpt[b] > 1 else 0.0
        carry[C_LEG_K, b] = 0.0


