"""The NPS AUV (L = 5.3 m, 5443 kg) with MSS's 3-D ALOS path-following navigation.

Ports MSS ``SIMnpsauv.m`` in its path-following mode (ControlFlag 2): 3-D adaptive
LOS guidance (``ALOS3D``, sphere of acceptance ``R_switch``), two LOS observers
that filter the pitch and yaw references, a MIMO PID by pole placement
(Fossen 2021, Algorithm 15.2) for the pitch and yaw moments, and an unconstrained
weighted pseudo-inverse that allocates them to the rudder, the stern plane and
the two bow planes.  The propeller is commanded 1 RPM above its actual speed
until it reaches the target.  The model (``npsauv.m``, 17 states with actuator
dynamics) is in :mod:`pytest_wpgen.vessels.npsauv_hydro`.

One step ``i`` of the compiled loop, in MSS's order::

    ALOS3D -> LOS observers (theta_d, psi_d) -> PID with the just-updated references
    -> propeller command -> allocation and saturation -> ocean-current random walk
    -> log row i -> RK4 of the 17-state model -> forward-Euler integrators

MSS quirks kept: the PID integrates ``ssa(theta - theta_d)`` and
``ssa(psi - psi_d)`` without anti-windup; yaw is an integrated state and is not
wrapped; after a missed 5 m sphere the vehicle keeps following the extended leg.

The loop is a lockstep batch (:meth:`~.base.Vessel.simulate_batch`; ``simulate`` is the
batch of one): the lanes run in blocks of :data:`LANES` (the doubles of one vector of
this CPU's :mod:`.vecmath` path), every row of a block at a compile-time offset, so
that LLVM vectorises the step's lane loop and calls libmvec for sin, cos and atan
(:func:`make_block_loop` says why the step is one flat function over one block).
Carried state, one column per lane (``_C_*``): the 17 model states, ``k``, the
crab-angle estimates, the LOS observers, the PID integrators, the current, and the
cached geometry of the active leg (refreshed when the lane switches).  The lane forms
of ALOS3D and the LOS observer are :func:`.guidance.alos_3d_leg` (once per switch, scalar
``math``), :func:`.guidance.alos_3d_track` and :func:`.guidance.los_observer_lanes` (each step).
"""

from __future__ import annotations

import functools
import math
from types import FunctionType
from dataclasses import dataclass, field
from numbers import Real

import numpy as np

from ..waypoints import Waypoints
from . import vecmath as vm
from .base import Vessel, check_parameters, record_type, to_record
from .gnc import sat, ssa_lanes
from .guidance import alos_3d_leg, alos_3d_track, los_observer_lanes, observer_decay
from .jit import compiled, source_tag
from .adaptation import DIVERGED, HOOK_STOP, LAST_WAYPOINT
from .lockstep import RUNNING
from .logs import ROW_ATTITUDE, ROW_POSITION, ROW_SIGNALS, ROW_VELOCITY, ROW_Y_E, ROW_Z_E
from .npsauv_hydro import N_STATE, NPSAUVParameters, model_records, rk4_step

__all__ = ["NPSAUV", "NPSAUVNavigation", "NPSAUVCurrent", "PIDGains", "allocation_matrix"]

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class PIDGains:
    """MIMO PID gains for the pitch (theta) and yaw (psi) moments (N m per rad, rad/s, rad s)."""

    kp_theta: float
    kd_theta: float
    ki_theta: float
    kp_psi: float
    kd_psi: float
    ki_psi: float


@dataclass(frozen=True)
class NPSAUVNavigation:
    """The navigation under test: ALOS guidance, LOS observers, PID and allocation (SIMnpsauv).

    Distances in m, angles in rad, frequencies in rad/s, propeller speeds in RPM.
    The PID gains follow from pole placement on the pitch and yaw inertias
    (:meth:`pid_gains`); the allocation weights ``W = diag(allocation_weights)``
    make the rudder and stern plane 5 times as expensive as the bow planes.
    """

    delta_h: float = 20.0               # horizontal look-ahead distance Delta_h (m)
    delta_v: float = 20.0               # vertical look-ahead distance Delta_v (m)
    gamma_h: float = 0.001              # adaptation gain, horizontal crab angle
    gamma_v: float = 0.001              # adaptation gain, vertical crab angle
    m_theta: float = 20.0 * _DEG        # bound on the crab-angle estimates M_theta (rad)
    r_switch: float = 5.0               # radius of the sphere of acceptance R_switch (m)
    k_f: float = 0.4                    # LOS observer gain
    wn_theta: float = 0.6               # closed-loop natural frequency, pitch (rad/s)
    zeta_theta: float = 0.8             # closed-loop damping ratio, pitch
    wn_psi: float = 1.0                 # closed-loop natural frequency, yaw (rad/s)
    zeta_psi: float = 0.8               # closed-loop damping ratio, yaw
    allocation_weights: tuple[float, float, float, float] = (5.0, 5.0, 1.0, 1.0)
    fin_max: float = 20.0 * _DEG        # command limit of the four fins (rad)
    n_max: float = 1500.0               # propeller command limit (RPM)
    n_target: float = 1300.0            # propeller target speed (RPM)
    n_increment: float = 1.0            # RPM added to the actual speed while below target

    def __post_init__(self):
        check_parameters(self, positive=("delta_h", "delta_v", "gamma_h", "gamma_v", "m_theta", "r_switch", "k_f",
                                         "wn_theta", "zeta_theta", "wn_psi", "zeta_psi", "fin_max", "n_max"),
                         non_negative=("n_target", "n_increment"))
        try:
            weights = tuple(self.allocation_weights)
        except TypeError:
            weights = ()
        if len(weights) != 4 or not all(isinstance(w, Real) and not isinstance(w, bool)
                                        and math.isfinite(w) and w > 0 for w in weights):
            raise ValueError(
                f"NPSAUVNavigation.allocation_weights must be 4 positive numbers "
                f"(rudder, stern plane, port and starboard bow plane); got {self.allocation_weights!r}")
        object.__setattr__(self, "allocation_weights", tuple(float(w) for w in weights))
        if not 0.0 <= self.n_target <= self.n_max:
            raise ValueError(f"NPSAUVNavigation.n_target must be in [0, n_max = {self.n_max}] RPM; "
                             f"got {self.n_target!r}")

    def pid_gains(self, m_55: float, m_66: float) -> PIDGains:
        """Pole placement (Fossen 2021, Alg. 15.2) on the inertias ``M55`` (pitch), ``M66`` (yaw).

        ``Kp = M wn^2``, ``Kd = M 2 zeta wn``, ``Ki = Kp wn / 10``.
        """
        kp_theta = m_55 * self.wn_theta ** 2
        kp_psi = m_66 * self.wn_psi ** 2
        return PIDGains(
            kp_theta=kp_theta, kd_theta=m_55 * (2 * self.zeta_theta * self.wn_theta),
            ki_theta=(1 / 10) * kp_theta * self.wn_theta,
            kp_psi=kp_psi, kd_psi=m_66 * (2 * self.zeta_psi * self.wn_psi),
            ki_psi=(1 / 10) * kp_psi * self.wn_psi,
        )


@dataclass(frozen=True)
class NPSAUVCurrent:
    """Ocean current of SIMnpsauv: speed ``V_c`` (m/s) from ``beta_c`` (rad), heave ``w_c`` (m/s).

    With noise on, each step takes MSS's random-walk steps
    ``beta_c = sat(beta_c + sigma_beta h n1, beta_max)``,
    ``V_c = sat(V_c + sigma_v h n2, v_max)``, ``w_c = sat(w_c + sigma_w h n3, w_max)``
    with standard normal ``n1, n2, n3``; without noise the current is constant.
    """

    V_c: float = 0.3
    beta_c: float = 20.0 * _DEG
    w_c: float = 0.1
    sigma_beta: float = 0.01
    sigma_v: float = 0.05
    sigma_w: float = 0.01
    beta_max: float = 100.0 * _DEG
    v_max: float = 1.0
    w_max: float = 0.2


def allocation_matrix(b_delta: np.ndarray, weights) -> np.ndarray:
    """Weighted pseudo-inverse ``B+ = W^-1 B' (B W^-1 B')^-1`` (4x2; Fossen 2021, sec. 11.2.2).

    ``[delta_r, delta_s, delta_bp, delta_bs] = B+ [tau5, tau6] / u^2``.  For the
    NPS AUV ``B W^-1 B'`` is diagonal and is inverted entry by entry, which is
    exactly what MSS's ``invQR`` yields for a diagonal matrix.
    """
    b = np.asarray(b_delta, dtype=np.float64)
    w_inv = 1.0 / np.asarray(weights, dtype=np.float64)
    b_w = b * w_inv                                 # B W^-1
    gram = np.empty((2, 2))
    for i in range(2):
        for j in range(2):
            acc = 0.0
            for k in range(4):
                acc = acc + b_w[i, k] * b[j, k]
            gram[i, j] = acc
    if gram[0, 1] == 0.0 and gram[1, 0] == 0.0:
        gram_inv = np.diag(1.0 / np.diag(gram))
    else:
        gram_inv = np.linalg.inv(gram)
    pseudo = np.empty((4, 2))
    for i in range(4):
        for j in range(2):
            pseudo[i, j] = b_w[0, i] * gram_inv[0, j] + b_w[1, i] * gram_inv[1, j]
    pseudo.setflags(write=False)
    return pseudo


@dataclass(frozen=True)
class _LoopSettings:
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


_LoopRecord = record_type(_LoopSettings, "_LoopRecord")

# ---------------------------------------------------------------------------
# layouts: carried state, block, logs
# ---------------------------------------------------------------------------
# Carried state, one column per lane (``carry`` (_N_CARRY, B)): the 17 model states,
# then the guidance, observer, PID and current states, then the cached geometry of the
# active leg (refreshed only when the lane switches waypoint).
_C_K = N_STATE                  # active waypoint index k (as a float)
_C_ALPHA_HAT = _C_K + 1         # ALOS crab-angle estimates (rad)
_C_BETA_HAT = _C_K + 2
_C_THETA_D = _C_K + 3           # LOS observers: theta_d (rad), q_d (rad/s), psi_d (rad), r_d (rad/s)
_C_Q_D = _C_K + 4
_C_PSI_D = _C_K + 5
_C_R_D = _C_K + 6
_C_THETA_INT = _C_K + 7         # PID integrators (rad s)
_C_PSI_INT = _C_K + 8
_C_V_C = _C_K + 9               # current: speed (m/s), direction (rad), heave (m/s)
_C_BETA_C = _C_K + 10
_C_W_C = _C_K + 11
_C_LEG = _C_K + 12              # the active leg, from :func:`.guidance.alos_3d_leg`:
_C_X_K, _C_Y_K, _C_Z_K, _C_X_NEXT, _C_Y_NEXT, _C_Z_NEXT = range(_C_LEG, _C_LEG + 6)       # m, NED
_C_PI_H, _C_PI_V, _C_COS_H, _C_SIN_H, _C_COS_V, _C_SIN_V = range(_C_LEG + 6, _C_LEG + 12)   # rad
_C_CAN_SWITCH = _C_LEG + 12     # 1.0 while a next waypoint exists (k < N - 1), else 0.0
_C_LEG_K = _C_LEG + 13          # the k the cached leg belongs to
_N_CARRY = _C_LEG + 14

# Log rows after the shared Trajectory rows (``logs.ROW_*``): the vessel's own signals.
_SIGNALS = (
    "delta_r", "delta_s", "delta_bp", "delta_bs", "n",                      # actual (rad, RPM)
    "delta_r_cmd", "delta_s_cmd", "delta_bp_cmd", "delta_bs_cmd", "n_cmd",  # commanded
    "theta_d", "q_d", "psi_d", "r_d", "psi_ref", "theta_ref",
    "alpha_c_hat", "beta_c_hat", "tau_pitch", "tau_yaw", "V_c", "beta_c", "w_c",
)
_ROW_ACTUAL = ROW_SIGNALS
_ROW_COMMAND = ROW_SIGNALS + 5
_ROW_REFERENCES = ROW_SIGNALS + 10
_ROW_CURRENT = ROW_SIGNALS + 20
_N_ROWS = ROW_SIGNALS + len(_SIGNALS)
#: the lean log (the search): position, attitude, surge and sway (LEAN_NAMES order)
_LEAN = ("x", "y", "z", "roll", "pitch", "yaw", "surge", "sway")

_N_NOISE = 3                    # draws per step: beta_c, V_c, w_c (MSS's order)

# A block of w lanes (the compiled step's unit): row r of lane l at ``r * w + l`` - the carried
# state, then the row buffer of the step's log values, then the step's noise draws.
_B_LOG = _N_CARRY
_B_NOISE = _B_LOG + _N_ROWS
_N_BLOCK = _B_NOISE + _N_NOISE


# ---------------------------------------------------------------------------
# the block loop: lanes in blocks of LANES, every row at a compile-time offset
# ---------------------------------------------------------------------------
#: lanes per block: the doubles of one vector of this process's vector path (1 without libmvec)
LANES = max(1, vm.vector_width())


def make_block_loop(step, refresh, width: int, n_state: int, row_k: int, n_carry: int, row_log: int, row_noise: int,
                    n_noise: int, n_block: int, key: str):
    """The lockstep loop of :func:`.lockstep.make_closed_loop` (same arguments and semantics) over blocks.

    Why not that skeleton as it is (measured on the NPS step, ENGINE_CONTRACT N5/N7): the
    step is far too big to be unrolled, and LLVM vectorises its lane loop only with a
    compile-time trip count and with every access one constant distance from another -
    one flat block per ``width`` lanes, row ``r`` of block lane ``l`` at ``r * width + l``:
    the carried state (rows ``0 .. n_carry``), the row buffer of the step's log values
    (``row_log ..``) and the step's noise draws (``row_noise ..``).  Each block of the
    batch's lanes is gathered from ``carry`` (a block short of ``width`` lanes repeats its
    first lane; those copies are computed and never written out), stepped from ``start``
    until none of its lanes runs (``step(block, has_noise, step_args)`` returns how many
    lanes switched waypoint, and then ``refresh(block, lane_of, step_args)`` updates what
    the vessel caches per leg; ``lane_of[l]`` is the batch lane of block lane ``l``; then
    the buffer rows go to ``log[i, :, lane]``), and scattered back; ``args = (noise,
    step_args)``.  Lanes never read each other's data: a lane gives the same bits in any
    block position and any batch.
    """

    name = f"closed_loop__npsauv__{key}__{source_tag()}"
    namespace = dict(_block_loop_template.__globals__, _STEP=step, _REFRESH=refresh, _WIDTH=int(width),
                     _N_STATE=int(n_state), _ROW_K=int(row_k), _N_CARRY_=int(n_carry), _ROW_LOG=int(row_log),
                     _ROW_NOISE=int(row_noise), _N_NOISE_=int(n_noise), _N_BLOCK_=int(n_block))
    function = FunctionType(_block_loop_template.__code__, namespace, name)
    function.__qualname__ = name
    return compiled(function)


# The loop itself, bound by ``make_block_loop`` as a named copy whose constants and steps are
# *globals* (as :func:`.lockstep.make_closed_loop` does: a closure over a compiled step would be
# keyed in numba's cache by the step's per-process identity and compile again in every process).
_STEP = _REFRESH = _WIDTH = _N_STATE = _ROW_K = _N_CARRY_ = _ROW_LOG = _ROW_NOISE = _N_NOISE_ = _N_BLOCK_ = None


def _block_loop_template(start, stop, period, hook, n_lanes, carry, log, legs, n_wpt, stop_at_last_waypoint,
                has_noise, status, rows, k_end, args):
    noise, leg_args, step_args = args
    n_log = log.shape[1]
    block = np.zeros(_N_BLOCK_ * _WIDTH)
    lane_of = np.zeros(_WIDTH, dtype=np.int64)
    finite = np.zeros(_WIDTH, dtype=np.bool_)
    for b0 in range(0, n_lanes, _WIDTH):
        m = min(_WIDTH, n_lanes - b0)
        running = 0
        for l in range(m):
            if status[b0 + l] == RUNNING:
                running += 1
        if running == 0:
            continue
        for l in range(_WIDTH):
            lane_of[l] = b0 + l if l < m else b0
            for r in range(_N_CARRY_):
                block[r * _WIDTH + l] = carry[r, lane_of[l]]
        next_hook = (start // period + 1) * period if period > 0 else -1
        for i in range(start, stop):
            if has_noise:
                for r in range(_N_NOISE_):
                    for l in range(_WIDTH):
                        block[(_ROW_NOISE + r) * _WIDTH + l] = noise[i, r, lane_of[l]]
            for l in range(m):
                legs[i, b0 + l] = int(block[_ROW_K * _WIDTH + l])
            if _STEP(block, has_noise, step_args) > 0:
                _REFRESH(block, lane_of, leg_args)
            for l in range(m):
                for r in range(n_log):
                    log[i, r, b0 + l] = block[(_ROW_LOG + r) * _WIDTH + l]
            for l in range(_WIDTH):
                ok = True
                for r in range(_N_STATE):
                    ok &= math.isfinite(block[r * _WIDTH + l])
                finite[l] = ok
            running = 0
            for l in range(m):
                b = b0 + l
                if status[b] == RUNNING:
                    k = int(block[_ROW_K * _WIDTH + l])
                    if not finite[l]:
                        status[b] = DIVERGED
                    elif stop_at_last_waypoint and k == n_wpt[b] - 1:
                        status[b] = LAST_WAYPOINT
                    else:
                        running += 1
                        continue
                    rows[b] = i + 1
                    k_end[b] = k
            if running == 0:
                break
            if i + 1 == next_hook:
                next_hook += period
                if i + 1 < stop:
                    for l in range(m):          # the supervisor reads the live state
                        for r in range(_N_CARRY_):
                            carry[r, b0 + l] = block[r * _WIDTH + l]
                    if hook(i + 1) != 0:
                        for l in range(m):
                            b = b0 + l
                            if status[b] == RUNNING:
                                status[b] = HOOK_STOP
                                rows[b] = i + 1
                                k_end[b] = int(block[_ROW_K * _WIDTH + l])
                        break
        for l in range(m):
            b = b0 + l
            if status[b] == RUNNING:
                rows[b] = stop
                k_end[b] = int(block[_ROW_K * _WIDTH + l])
            for r in range(_N_CARRY_):
                carry[r, b] = block[r * _WIDTH + l]


# ---------------------------------------------------------------------------
# the lane step
# ---------------------------------------------------------------------------
@compiled(inline="always")
def _pid_moment(error, rate, integral, kp, kd, ki):
    """PID moment ``-Kp e - Kd rate - Ki integral`` (N m) for the angle error ``e = ssa(angle - angle_d)``."""
    return -kp * error - kd * rate - ki * integral


@compiled(inline="always")
def _allocate(u, tau_pitch, tau_yaw, b_pseudo, fin_max):
    """Fin commands ``sat(B+ [tau5, tau6] / u^2, fin_max)`` (rad), as MSS orders it.

    ``b_pseudo`` is the (4, 2) pseudo-inverse as a row-major 8-tuple.
    """
    inv_u2 = 1 / u ** 2
    return (sat(inv_u2 * b_pseudo[0] * tau_pitch + inv_u2 * b_pseudo[1] * tau_yaw, fin_max),
            sat(inv_u2 * b_pseudo[2] * tau_pitch + inv_u2 * b_pseudo[3] * tau_yaw, fin_max),
            sat(inv_u2 * b_pseudo[4] * tau_pitch + inv_u2 * b_pseudo[5] * tau_yaw, fin_max),
            sat(inv_u2 * b_pseudo[6] * tau_pitch + inv_u2 * b_pseudo[7] * tau_yaw, fin_max))


@compiled(inline="always")
def _propeller_command(n, n_target, n_increment, n_max):
    """Propeller command (RPM): the actual speed, plus ``n_increment`` while below target, saturated."""
    return sat(n + n_increment if n < n_target else n, n_max)


@compiled(inline="always")
def _current_random_walk(v_c, beta_c, w_c, c, h, n_beta, n_v, n_w):
    """One MSS random-walk step of the current ``(V_c, beta_c, w_c)`` from 3 standard normal draws."""
    beta_c = sat(beta_c + c.sigma_beta * h * n_beta, c.beta_max)
    v_c = sat(v_c + c.sigma_v * h * n_v, c.v_max)
    w_c = sat(w_c + c.sigma_w * h * n_w, c.w_max)
    return v_c, beta_c, w_c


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
    cc[_C_X_K * LANES + b] = leg[0]
    cc[_C_Y_K * LANES + b] = leg[1]
    cc[_C_Z_K * LANES + b] = leg[2]
    cc[_C_X_NEXT * LANES + b] = leg[3]
    cc[_C_Y_NEXT * LANES + b] = leg[4]
    cc[_C_Z_NEXT * LANES + b] = leg[5]
    cc[_C_PI_H * LANES + b] = leg[6]
    cc[_C_PI_V * LANES + b] = leg[7]
    cc[_C_COS_H * LANES + b] = leg[8]
    cc[_C_SIN_H * LANES + b] = leg[9]
    cc[_C_COS_V * LANES + b] = leg[10]
    cc[_C_SIN_V * LANES + b] = leg[11]
    cc[_C_CAN_SWITCH * LANES + b] = 1.0 if k < n - 1 else 0.0
    cc[_C_LEG_K * LANES + b] = k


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
            k = block[_C_K * LANES + b]
            alpha_hat = block[_C_ALPHA_HAT * LANES + b]
            beta_hat = block[_C_BETA_HAT * LANES + b]
            theta_d = block[_C_THETA_D * LANES + b]
            q_d = block[_C_Q_D * LANES + b]
            psi_d = block[_C_PSI_D * LANES + b]
            r_d = block[_C_R_D * LANES + b]
            theta_int = block[_C_THETA_INT * LANES + b]
            psi_int = block[_C_PSI_INT * LANES + b]
            v_c = block[_C_V_C * LANES + b]
            beta_c = block[_C_BETA_C * LANES + b]
            w_c = block[_C_W_C * LANES + b]
            leg = (block[_C_X_K * LANES + b], block[_C_Y_K * LANES + b], block[_C_Z_K * LANES + b],
                   block[_C_X_NEXT * LANES + b], block[_C_Y_NEXT * LANES + b], block[_C_Z_NEXT * LANES + b],
                   block[_C_PI_H * LANES + b], block[_C_PI_V * LANES + b], block[_C_COS_H * LANES + b],
                   block[_C_SIN_H * LANES + b],
                   block[_C_COS_V * LANES + b], block[_C_SIN_V * LANES + b])

            psi_ref, theta_ref, y_e, z_e, switch, alpha_next, beta_next = alos_3d_track(
                x[6], x[7], x[8], leg, block[_C_CAN_SWITCH * LANES + b] != 0.0, alpha_hat, beta_hat,
                c.delta_h, c.delta_v, c.gamma_h, c.gamma_v, c.m_theta, h, c.r_switch)
            theta_d, q_d = los_observer_lanes(theta_d, q_d, theta_ref, h, c.k_f, phi)
            psi_d, r_d = los_observer_lanes(psi_d, r_d, psi_ref, h, c.k_f, phi)

            e_theta = ssa_lanes(x[10] - theta_d)
            e_psi = ssa_lanes(x[11] - psi_d)
            tau_pitch = _pid_moment(e_theta, x[4], theta_int, c.kp_theta, c.kd_theta, c.ki_theta)
            tau_yaw = _pid_moment(e_psi, x[5], psi_int, c.kp_psi, c.kd_psi, c.ki_psi)
            fins = _allocate(x[0], tau_pitch, tau_yaw, b_pseudo, c.fin_max)
            n_cmd = _propeller_command(x[16], c.n_target, c.n_increment, c.n_max)
            if has_noise:
                v_c, beta_c, w_c = _current_random_walk(
                    v_c, beta_c, w_c, c, h, block[_B_NOISE * LANES + b], block[(_B_NOISE + 1) * LANES + b],
                    block[(_B_NOISE + 2) * LANES + b])

            # log row i: the state before the step, the step's commands and references
            if not lean:
                block[(_B_LOG + ROW_POSITION) * LANES + b] = x[6]
                block[(_B_LOG + ROW_POSITION + 1) * LANES + b] = x[7]
                block[(_B_LOG + ROW_POSITION + 2) * LANES + b] = x[8]
                block[(_B_LOG + ROW_ATTITUDE) * LANES + b] = x[9]
                block[(_B_LOG + ROW_ATTITUDE + 1) * LANES + b] = x[10]
                block[(_B_LOG + ROW_ATTITUDE + 2) * LANES + b] = x[11]
                block[(_B_LOG + ROW_VELOCITY) * LANES + b] = x[0]
                block[(_B_LOG + ROW_VELOCITY + 1) * LANES + b] = x[1]
                block[(_B_LOG + ROW_VELOCITY + 2) * LANES + b] = x[2]
                block[(_B_LOG + ROW_VELOCITY + 3) * LANES + b] = x[3]
                block[(_B_LOG + ROW_VELOCITY + 4) * LANES + b] = x[4]
                block[(_B_LOG + ROW_VELOCITY + 5) * LANES + b] = x[5]
                block[(_B_LOG + ROW_Y_E) * LANES + b] = y_e
                block[(_B_LOG + ROW_Z_E) * LANES + b] = z_e
                block[(_B_LOG + _ROW_ACTUAL) * LANES + b] = x[12]
                block[(_B_LOG + _ROW_ACTUAL + 1) * LANES + b] = x[13]
                block[(_B_LOG + _ROW_ACTUAL + 2) * LANES + b] = x[14]
                block[(_B_LOG + _ROW_ACTUAL + 3) * LANES + b] = x[15]
                block[(_B_LOG + _ROW_ACTUAL + 4) * LANES + b] = x[16]
                block[(_B_LOG + _ROW_COMMAND) * LANES + b] = fins[0]
                block[(_B_LOG + _ROW_COMMAND + 1) * LANES + b] = fins[1]
                block[(_B_LOG + _ROW_COMMAND + 2) * LANES + b] = fins[2]
                block[(_B_LOG + _ROW_COMMAND + 3) * LANES + b] = fins[3]
                block[(_B_LOG + _ROW_COMMAND + 4) * LANES + b] = n_cmd
                block[(_B_LOG + _ROW_REFERENCES) * LANES + b] = theta_d
                block[(_B_LOG + _ROW_REFERENCES + 1) * LANES + b] = q_d
                block[(_B_LOG + _ROW_REFERENCES + 2) * LANES + b] = psi_d
                block[(_B_LOG + _ROW_REFERENCES + 3) * LANES + b] = r_d
                block[(_B_LOG + _ROW_REFERENCES + 4) * LANES + b] = psi_ref
                block[(_B_LOG + _ROW_REFERENCES + 5) * LANES + b] = theta_ref
                block[(_B_LOG + _ROW_REFERENCES + 6) * LANES + b] = alpha_hat      # the estimates used (pre-update)
                block[(_B_LOG + _ROW_REFERENCES + 7) * LANES + b] = beta_hat
                block[(_B_LOG + _ROW_REFERENCES + 8) * LANES + b] = tau_pitch
                block[(_B_LOG + _ROW_REFERENCES + 9) * LANES + b] = tau_yaw
                block[(_B_LOG + _ROW_CURRENT) * LANES + b] = v_c
                block[(_B_LOG + _ROW_CURRENT + 1) * LANES + b] = beta_c
                block[(_B_LOG + _ROW_CURRENT + 2) * LANES + b] = w_c
            else:                                       # _LEAN
                block[(_B_LOG + 0) * LANES + b] = x[6]
                block[(_B_LOG + 1) * LANES + b] = x[7]
                block[(_B_LOG + 2) * LANES + b] = x[8]
                block[(_B_LOG + 3) * LANES + b] = x[9]
                block[(_B_LOG + 4) * LANES + b] = x[10]
                block[(_B_LOG + 5) * LANES + b] = x[11]
                block[(_B_LOG + 6) * LANES + b] = x[0]
                block[(_B_LOG + 7) * LANES + b] = x[1]

            x_next = rk4_step(x, ((fins[0], fins[1], fins[2], fins[3], n_cmd),
                                  (v_c, vm.cos(beta_c), vm.sin(beta_c), w_c)), model, h)
            _put_state(block, b, x_next)
            block[_C_K * LANES + b] = k + 1.0 if switch else k
            block[_C_ALPHA_HAT * LANES + b] = alpha_next
            block[_C_BETA_HAT * LANES + b] = beta_next
            block[_C_THETA_D * LANES + b] = theta_d
            block[_C_Q_D * LANES + b] = q_d
            block[_C_PSI_D * LANES + b] = psi_d
            block[_C_R_D * LANES + b] = r_d
            block[_C_THETA_INT * LANES + b] = theta_int + h * e_theta
            block[_C_PSI_INT * LANES + b] = psi_int + h * e_psi
            block[_C_V_C * LANES + b] = v_c
            block[_C_BETA_C * LANES + b] = beta_c
            block[_C_W_C * LANES + b] = w_c
            switched += 1 if switch else 0
        return switched

    return step


@compiled
def _refresh_legs(block, lane_of, args):
    """After a step with a switch: the lanes whose ``k`` moved get their new leg (the next step follows it)."""
    wpt, n_wpt = args
    for b in range(LANES):
        if block[_C_K * LANES + b] != block[_C_LEG_K * LANES + b]:
            lane = lane_of[b]
            _put_leg(block, b, wpt[lane], n_wpt[lane], int(block[_C_K * LANES + b]))


def _kernel(lean: bool, lanes: int):
    """The compiled lockstep loop for a batch of ``lanes`` lanes (any capacity: one loop over blocks)."""
    return _block_kernel(bool(lean), LANES)


@functools.cache
def _block_kernel(lean: bool, width: int):
    """The compiled lockstep loop over blocks of ``width`` lanes (built on first use, cached on disk)."""
    return make_block_loop(_make_step(lean, width), _refresh_legs, width, N_STATE, _C_K, _N_CARRY, _B_LOG, _B_NOISE,
                           _N_NOISE, _N_BLOCK, key=f"{'lean' if lean else 'full'}_{width}")


@compiled
def _initial_lanes(wpt, n_wpt, c, carry):
    """The carried state of step 0 of every lane: at its first waypoint heading for the second,
    at ``u_0`` with the propeller at ``n_0``, the current at its initial value."""
    carry[:, :] = 0.0
    for b in range(carry.shape[1]):
        psi_0 = math.atan2(wpt[b, 1, 1] - wpt[b, 0, 1], wpt[b, 1, 0] - wpt[b, 0, 0])
        carry[0, b] = c.u_0
        carry[11, b] = psi_0
        carry[16, b] = c.n_0
        carry[_C_PSI_D, b] = psi_0
        carry[_C_V_C, b] = c.V_c
        carry[_C_BETA_C, b] = c.beta_c
        carry[_C_W_C, b] = c.w_c
        leg = alos_3d_leg(wpt[b], n_wpt[b], 0)
        for j in range(12):
            carry[_C_LEG + j, b] = leg[j]
        carry[_C_CAN_SWITCH, b] = 1.0 if n_wpt[b] > 1 else 0.0
        carry[_C_LEG_K, b] = 0.0


_MSS_WAYPOINTS = Waypoints(np.column_stack((
    [0.0, 50.0, 100.0, 0.0, 100.0, 200.0, 400.0],
    [0.0, 200.0, 600.0, 950.0, 1300.0, 1800.0, 2200.0],
    [0.0, 10.0, 100.0, 200.0, 200.0, 200.0, 150.0],
)))


@dataclass(frozen=True)
class NPSAUV(Vessel):
    """NPS AUV in 3-D ALOS path following (MSS SIMnpsauv, ControlFlag 2).

    ``h = 0.05 s``, ``T_final = 1500 s``; search half-width ``delta = 150 m``.
    ``max_depth = 1000 m`` is MSS's own limit for this vehicle (SIMnpsauv checks
    depth commands with ``rangeCheck(z_step, 0, 1000)``, "max 1000 m"); the
    Healey & Lienard papers give no depth rating.  It admits the reference runs
    (<= 230 m) and the search space (original depth + 150 m).
    The run starts at the first waypoint heading for the second, at
    ``u_0 = 1 m/s`` with the propeller at ``n_0 = 1000 RPM``.
    """

    name = "npsauv"
    dim = 3
    h = 0.05
    t_final = 1500.0
    delta = 150.0
    max_depth = 1000.0
    compile_seconds = 30.0
    #: its block loop gains nothing from more lanes per call: populations of 10 on AVX2 took
    #: 11.0 ms per lane in calls of 4 or 8 lanes, 12.0 in one call (bench_search, A/B/A/B)
    call_lanes = 8

    parameters: NPSAUVParameters = field(default_factory=NPSAUVParameters)
    navigation: NPSAUVNavigation = field(default_factory=NPSAUVNavigation)
    current: NPSAUVCurrent = field(default_factory=NPSAUVCurrent)
    u_0: float = 1.0
    n_0: float = 1000.0

    @property
    def model(self) -> NPSAUVParameters:
        """The vehicle's parameters under their former name (every vessel calls them ``parameters``)."""
        return self.parameters

    @property
    def default_waypoints(self) -> Waypoints:
        return _MSS_WAYPOINTS

    def pid_gains(self, navigation: NPSAUVNavigation | None = None) -> PIDGains:
        """The PID gains of ``navigation`` (default: the vessel's) on this model's inertias."""
        nav = self.navigation if navigation is None else navigation
        m = self.parameters.mass_matrix
        return nav.pid_gains(m[4, 4], m[5, 5])

    def allocation(self, navigation: NPSAUVNavigation | None = None) -> np.ndarray:
        """The (4, 2) pseudo-inverse from [tau5, tau6] / u^2 to the four fin angles."""
        nav = self.navigation if navigation is None else navigation
        return allocation_matrix(self.parameters.b_delta, nav.allocation_weights)

    def _noise(self, rng: np.random.Generator, n_steps: int) -> np.ndarray:
        """(n_steps, 3) standard normal draws for the current's random walk.

        Columns in MSS's draw order within a step: beta_c, V_c, w_c (see
        :class:`NPSAUVCurrent` for how they are scaled and saturated).
        """
        return rng.standard_normal((n_steps, 3))

    def _settings(self, navigation: NPSAUVNavigation):
        gains = self.pid_gains(navigation)
        values = {f: getattr(navigation, f) for f in ("delta_h", "delta_v", "gamma_h", "gamma_v",
                                                      "m_theta", "r_switch", "k_f", "fin_max",
                                                      "n_max", "n_target", "n_increment")}
        values.update({f: getattr(gains, f) for f in ("kp_theta", "kd_theta", "ki_theta",
                                                      "kp_psi", "kd_psi", "ki_psi")})
        values.update({f: getattr(self.current, f) for f in ("V_c", "beta_c", "w_c", "sigma_beta",
                                                             "sigma_v", "sigma_w", "beta_max",
                                                             "v_max", "w_max")})
        values.update(u_0=self.u_0, n_0=self.n_0)
        return to_record(_LoopRecord, _LoopSettings(**values))

    _n_rows = _N_ROWS
    _signals = _SIGNALS
    _n_carry = _N_CARRY
    _n_state = N_STATE
    _row_k = _C_K
    _lean = _LEAN

    def _initial_lanes(self, wpt, n_wpt, navigation, carry) -> None:
        _initial_lanes(wpt, n_wpt, self._settings(navigation), carry)

    def _lockstep(self, lean, wpt, n_wpt, noise, navigation):
        b_pseudo = tuple(float(v) for v in self.allocation(navigation).ravel())
        args = (noise, (wpt, n_wpt), (self._settings(navigation), model_records(self.parameters), b_pseudo,
                                      observer_decay(self.h, navigation.k_f), float(self.h)))
        return _kernel(bool(lean), int(wpt.shape[0])), args

    def _state_fields(self, state):
        state = np.asarray(state, dtype=np.float64)
        return state[6:9].copy(), state[9:12].copy(), state[0:6].copy()

