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

Carried state of the resumable loop (``_C_*``, one float64 array): the 17 model
states, then ``k`` (active waypoint), the crab-angle estimates ``alpha_hat``,
``beta_hat``, the LOS observers ``theta_d, q_d, psi_d, r_d``, the PID integrators
``theta_int``, ``psi_int`` and the current ``V_c``, ``beta_c``, ``w_c``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from numbers import Real

import numpy as np

from ..waypoints import Waypoints
from .adaptation import HOOK_STOP, RAN, step_status
from .base import (ROW_ATTITUDE, ROW_POSITION, ROW_SIGNALS, ROW_VELOCITY, ROW_Y_E, ROW_Z_E, Vessel,
                   check_parameters, record_type, to_record)
from .gnc import all_finite, sat, ssa
from .guidance import alos_3d, los_observer
from .integrate import make_rk4_step
from .jit import compiled
from .npsauv_hydro import N_STATE, NPSAUVParameters, model_records, npsauv_derivatives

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

# Log rows after the shared Trajectory rows (``base.ROW_*``): the vessel's own signals.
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

_rk4_step = make_rk4_step(npsauv_derivatives)

# Carried state of the resumable loop (see the module docstring).
_C_K = N_STATE
_C_ALPHA_HAT = _C_K + 1
_C_BETA_HAT = _C_K + 2
_C_THETA_D = _C_K + 3
_C_Q_D = _C_K + 4
_C_PSI_D = _C_K + 5
_C_R_D = _C_K + 6
_C_THETA_INT = _C_K + 7
_C_PSI_INT = _C_K + 8
_C_V_C = _C_K + 9
_C_BETA_C = _C_K + 10
_C_W_C = _C_K + 11
_N_CARRY = _C_K + 12


@compiled
def _pid_moment(error, rate, integral, kp, kd, ki):
    """PID moment ``-Kp e - Kd rate - Ki integral`` (N m) for the angle error ``e = ssa(angle - angle_d)``."""
    return -kp * error - kd * rate - ki * integral


@compiled
def _allocate(u, tau_pitch, tau_yaw, b_pseudo, fin_max, u_com):
    """Fin commands ``u_com[0:4] = sat(B+ [tau5, tau6] / u^2, fin_max)`` (rad), as MSS orders it."""
    inv_u2 = 1 / u ** 2
    for j in range(4):
        u_com[j] = sat(inv_u2 * b_pseudo[j, 0] * tau_pitch + inv_u2 * b_pseudo[j, 1] * tau_yaw, fin_max)


@compiled
def _propeller_command(n, n_target, n_increment, n_max):
    """Propeller command (RPM): the actual speed, plus ``n_increment`` while below target, saturated."""
    if n < n_target:
        n = n + n_increment
    return sat(n, n_max)


@compiled
def _current_random_walk(v_c, beta_c, w_c, c, h, draws):
    """One MSS random-walk step of the current ``(V_c, beta_c, w_c)`` from 3 standard normal draws."""
    beta_c = sat(beta_c + c.sigma_beta * h * draws[0], c.beta_max)
    v_c = sat(v_c + c.sigma_v * h * draws[1], c.v_max)
    w_c = sat(w_c + c.sigma_w * h * draws[2], c.w_max)
    return v_c, beta_c, w_c




@compiled
def _log_row(log, i, x, u_com, refs, alos, tau_pitch, tau_yaw, v_c, beta_c, w_c):
    """Write sample ``i``: the state before the step and the step's commands and references."""
    for j in range(3):
        log[ROW_POSITION + j, i] = x[6 + j]
        log[ROW_ATTITUDE + j, i] = x[9 + j]
    for j in range(6):
        log[ROW_VELOCITY + j, i] = x[j]
    log[ROW_Y_E, i] = alos[0]
    log[ROW_Z_E, i] = alos[1]
    for j in range(5):
        log[_ROW_ACTUAL + j, i] = x[12 + j]
        log[_ROW_COMMAND + j, i] = u_com[j]
    for j in range(6):
        log[_ROW_REFERENCES + j, i] = refs[j]
    log[_ROW_REFERENCES + 6, i] = alos[2]
    log[_ROW_REFERENCES + 7, i] = alos[3]
    log[_ROW_REFERENCES + 8, i] = tau_pitch
    log[_ROW_REFERENCES + 9, i] = tau_yaw
    log[_ROW_CURRENT, i] = v_c
    log[_ROW_CURRENT + 1, i] = beta_c
    log[_ROW_CURRENT + 2, i] = w_c


@compiled
def _initial_state(wpt, c, carry):
    """The carried state of step 0: at the first waypoint heading for the second, at ``u_0``, ``n_0``."""
    psi_0 = math.atan2(wpt[1, 1] - wpt[0, 1], wpt[1, 0] - wpt[0, 0])
    carry[:] = 0.0
    carry[0] = c.u_0
    carry[11] = psi_0
    carry[16] = c.n_0
    carry[_C_PSI_D] = psi_0
    carry[_C_V_C] = c.V_c
    carry[_C_BETA_C] = c.beta_c
    carry[_C_W_C] = c.w_c


@compiled(inline="always")
def _save_scalars(carry, k, alpha_hat, beta_hat, theta_d, q_d, psi_d, r_d, theta_int, psi_int, v_c, beta_c, w_c):
    carry[_C_K] = k
    carry[_C_ALPHA_HAT] = alpha_hat
    carry[_C_BETA_HAT] = beta_hat
    carry[_C_THETA_D] = theta_d
    carry[_C_Q_D] = q_d
    carry[_C_PSI_D] = psi_d
    carry[_C_R_D] = r_d
    carry[_C_THETA_INT] = theta_int
    carry[_C_PSI_INT] = psi_int
    carry[_C_V_C] = v_c
    carry[_C_BETA_C] = beta_c
    carry[_C_W_C] = w_c


@compiled
def _closed_loop(wpt, start, stop, stop_at_last_waypoint, noise, c, model, b_pseudo, h,
                 carry, log, k_used, k_after, period, hook):
    """The SIMnpsauv ALOS loop (ControlFlag 2), steps ``start .. stop - 1``; column ``i`` of ``log`` is sample ``i``.

    ``c`` is the loop record (navigation, gains, initial values, current),
    ``model`` the tuple from :func:`~pytest_wpgen.vessels.npsauv_hydro.model_records`,
    ``b_pseudo`` the (4, 2) allocation matrix.  ``noise`` is (n_steps, 3)
    standard normal draws for the current's random walk, or empty.  The loop
    starts from and leaves its state in ``carry`` (``_C_*``).  Every ``period``
    steps (0: never) ``hook(steps done)`` is called with the state saved; a
    non-zero answer stops the loop.  Returns ``(rows, status)``.  Nothing is
    allocated inside the loop.
    """
    n_wpt = wpt.shape[0]
    x = carry[:N_STATE].copy()        # the loop's own array (a view into carry is slower)
    k = int(carry[_C_K])
    alpha_hat = carry[_C_ALPHA_HAT]
    beta_hat = carry[_C_BETA_HAT]
    theta_d = carry[_C_THETA_D]
    q_d = carry[_C_Q_D]
    psi_d = carry[_C_PSI_D]
    r_d = carry[_C_R_D]
    theta_int = carry[_C_THETA_INT]
    psi_int = carry[_C_PSI_INT]
    v_c = carry[_C_V_C]
    beta_c = carry[_C_BETA_C]
    w_c = carry[_C_W_C]
    u_com = np.zeros(5)
    refs = np.zeros(6)
    alos = np.zeros(4)
    rk4_work = np.empty((5, N_STATE))
    has_noise = noise.shape[0] > 0
    next_hook = (start // period + 1) * period if period > 0 else -1

    rows = stop
    status = RAN
    for i in range(start, stop):
        u = x[0]
        q = x[4]
        r = x[5]
        theta = x[10]
        psi = x[11]

        psi_ref, theta_ref, y_e, z_e, alpha_c_hat, beta_c_hat, k_next, alpha_hat, beta_hat = alos_3d(
            x[6], x[7], x[8], wpt, k, alpha_hat, beta_hat, c.delta_h, c.delta_v,
            c.gamma_h, c.gamma_v, c.m_theta, h, c.r_switch)
        theta_d, q_d = los_observer(theta_d, q_d, theta_ref, h, c.k_f)
        psi_d, r_d = los_observer(psi_d, r_d, psi_ref, h, c.k_f)

        e_theta = ssa(theta - theta_d)
        e_psi = ssa(psi - psi_d)
        tau_pitch = _pid_moment(e_theta, q, theta_int, c.kp_theta, c.kd_theta, c.ki_theta)
        tau_yaw = _pid_moment(e_psi, r, psi_int, c.kp_psi, c.kd_psi, c.ki_psi)

        _allocate(u, tau_pitch, tau_yaw, b_pseudo, c.fin_max, u_com)
        u_com[4] = _propeller_command(x[16], c.n_target, c.n_increment, c.n_max)
        if has_noise:
            v_c, beta_c, w_c = _current_random_walk(v_c, beta_c, w_c, c, h, noise[i])

        refs[0] = theta_d
        refs[1] = q_d
        refs[2] = psi_d
        refs[3] = r_d
        refs[4] = psi_ref
        refs[5] = theta_ref
        alos[0] = y_e
        alos[1] = z_e
        alos[2] = alpha_c_hat
        alos[3] = beta_c_hat
        _log_row(log, i, x, u_com, refs, alos, tau_pitch, tau_yaw, v_c, beta_c, w_c)
        k_used[i] = k
        k_after[i] = k_next
        k = k_next

        _rk4_step(x, (u_com, v_c, beta_c, w_c), model, h, rk4_work)
        theta_int = theta_int + h * e_theta
        psi_int = psi_int + h * e_psi

        status = step_status(all_finite(x), k, n_wpt, stop_at_last_waypoint)
        if status != RAN:
            rows = i + 1
            break
        if i + 1 == next_hook:
            next_hook += period
            if i + 1 < stop:
                _save_scalars(carry, k, alpha_hat, beta_hat, theta_d, q_d, psi_d, r_d, theta_int, psi_int,
                              v_c, beta_c, w_c)
                carry[:N_STATE] = x
                if hook(i + 1) != 0:
                    status = HOOK_STOP
                    rows = i + 1
                    break
    _save_scalars(carry, k, alpha_hat, beta_hat, theta_d, q_d, psi_d, r_d, theta_int, psi_int, v_c, beta_c, w_c)
    carry[:N_STATE] = x
    return rows, status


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

    model: NPSAUVParameters = field(default_factory=NPSAUVParameters)
    navigation: NPSAUVNavigation = field(default_factory=NPSAUVNavigation)
    current: NPSAUVCurrent = field(default_factory=NPSAUVCurrent)
    u_0: float = 1.0
    n_0: float = 1000.0

    @property
    def default_waypoints(self) -> Waypoints:
        return _MSS_WAYPOINTS

    def pid_gains(self, navigation: NPSAUVNavigation | None = None) -> PIDGains:
        """The PID gains of ``navigation`` (default: the vessel's) on this model's inertias."""
        nav = self.navigation if navigation is None else navigation
        m = self.model.mass_matrix
        return nav.pid_gains(m[4, 4], m[5, 5])

    def allocation(self, navigation: NPSAUVNavigation | None = None) -> np.ndarray:
        """The (4, 2) pseudo-inverse from [tau5, tau6] / u^2 to the four fin angles."""
        nav = self.navigation if navigation is None else navigation
        return allocation_matrix(self.model.b_delta, nav.allocation_weights)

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

    def _initial_state(self, wpt, navigation, carry) -> None:
        _initial_state(wpt, self._settings(navigation), carry)

    def _loop(self, wpt, stop_at_last_waypoint, noise, navigation, log, k_used, k_after, carry):
        c = self._settings(navigation)
        model = model_records(self.model)
        b_pseudo = np.ascontiguousarray(self.allocation(navigation))
        h = self.h

        def run(start, stop, period, hook):
            return _closed_loop(wpt, start, stop, stop_at_last_waypoint, noise, c, model, b_pseudo, h,
                                carry, log, k_used, k_after, period, hook)
        return run

    def _state_fields(self, state):
        state = np.asarray(state, dtype=np.float64)
        return state[6:9].copy(), state[9:12].copy(), state[0:6].copy()

