"""The Mariner-class cargo ship (L = 160.93 m) with MSS's LOS path-following navigation.

Ports MSS ``mariner.m`` (Chislett & Strom-Tejsen 1965 manoeuvring model) driven as
``SIMmariner.m`` in its LOS mode (ControlFlag 2): LOS course guidance with along-track
waypoint switching, a LOS observer, a PID course autopilot with course-rate
feedforward, a 1 s low-pass on the rudder command, and the 5-state EKF that
estimates speed and course over ground from GNSS positions every second step.

State ``x = [u, v, r, x_n, y_e, psi, delta]`` (7): surge and sway *perturbations*
about the nominal speed U0 (m/s), yaw rate (rad/s), North and East position (m),
yaw (rad, not wrapped), actual rudder angle (rad, the model's internal sign,
``delta = -rudder``).  The ship has no speed control: it runs at U0 + u.

Carried state of the resumable loop (``_C_*``, one float64 array): ``x`` (7), the EKF
prediction ``x_prd`` (5) and covariance ``P_prd`` (5x5, row-major), the EKF estimate
``x_hat`` (5), then the scalars ``k`` (active waypoint), ``count`` (EKF decimation
counter), ``chi_d``, ``omega_chi_d`` (LOS observer), ``e_int`` (course-error
integral) and ``delta_c`` (low-passed rudder command).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from .jit import compiled

from ..waypoints import Waypoints
from .autopilot import ekf5_ned, pid_course
from .adaptation import HOOK_STOP, RAN, step_status
from .base import (ROW_ATTITUDE, ROW_POSITION, ROW_SIGNALS, ROW_VELOCITY, ROW_Y_E, ROW_Z_E, Vessel,
                   check_parameters, record_type, to_record)
from .gnc import all_finite, sat, sign
from .guidance import los_chi, los_observer
from .integrate import make_rk4_step

__all__ = ["Mariner", "MarinerNavigation", "MarinerParameters"]

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class MarinerParameters:
    """Non-dimensional hydrodynamic derivatives of the Mariner (``mariner.m``; prime system).

    Forces are made dimensional with ``U^2 / L`` (and moments ``U^2 / L^2``), where
    ``U = sqrt((U0 + u)^2 + v^2)``.  Rudder limits in rad and rad/s.
    """

    L: float = 160.93           # length between perpendiculars (m)
    U0: float = 7.7175          # nominal speed (m/s), 15 knots
    delta_max: float = 40.0 * _DEG    # rudder angle limit (rad)
    ddelta_max: float = 5.0 * _DEG    # rudder rate limit (rad/s)
    m: float = 798e-5
    Iz: float = 39.2e-5
    xG: float = -0.023
    Xudot: float = -42e-5
    Yvdot: float = -748e-5
    Nvdot: float = 4.646e-5
    Xu: float = -184e-5
    Yrdot: float = -9.354e-5
    Nrdot: float = -43.8e-5
    Xuu: float = -110e-5
    Yv: float = -1160e-5
    Nv: float = -264e-5
    Xuuu: float = -215e-5
    Yr: float = -499e-5
    Nr: float = -166e-5
    Xvv: float = -899e-5
    Yvvv: float = -8078e-5
    Nvvv: float = 1636e-5
    Xrr: float = 18e-5
    Yvvr: float = 15356e-5
    Nvvr: float = -5483e-5
    Xdd: float = -95e-5
    Yvu: float = -1160e-5
    Nvu: float = -264e-5
    Xudd: float = -190e-5
    Yru: float = -499e-5
    Nru: float = -166e-5
    Xrv: float = 798e-5
    Yd: float = 278e-5
    Nd: float = -139e-5
    Xvd: float = 93e-5
    Yddd: float = -90e-5
    Nddd: float = 45e-5
    Xuvd: float = 93e-5
    Yud: float = 556e-5
    Nud: float = -278e-5
    Yuud: float = 278e-5
    Nuud: float = -139e-5
    Yvdd: float = -4e-5
    Nvdd: float = 13e-5
    Yvvd: float = 1190e-5
    Nvvd: float = -489e-5
    Y0: float = -4e-5
    N0: float = 3e-5
    Y0u: float = -8e-5
    N0u: float = 6e-5
    Y0uu: float = -4e-5
    N0uu: float = 3e-5


@dataclass(frozen=True)
class MarinerNavigation:
    """The navigation under test: LOS guidance, course autopilot and SOG/COG EKF (SIMmariner).

    Distances in m, angles in rad, times in s.  The PID gains follow from pole
    placement on the Nomoto model (Fossen 2021, sec. 15.3.4): ``Kp = (T/K) wn^2``,
    ``Td = T/(K Kp) (2 wn - 1/T)``, ``Ti = 10 / wn``.
    """

    delta_h: float = 500.0              # look-ahead distance Delta_h (m)
    r_switch: float = 400.0             # along-track switching distance R_switch (m)
    k_f: float = 0.2                    # LOS observer gain
    omega_chi_max: float = 1.0 * _DEG   # course-rate command limit (rad/s)
    wn: float = 0.05                    # closed-loop natural frequency (rad/s)
    t_nomoto: float = 107.3             # Nomoto time constant T (s)
    k_nomoto: float = 0.185             # Nomoto gain K (1/s)
    rudder_max: float = 40.0 * _DEG     # rudder command limit (rad)
    t_rudder: float = 1.0               # time constant of the rudder-command low-pass (s)
    gnss_decimation: int = 2            # EKF corrector every Z-th step
    ekf_q: float = 10.0                 # Qd = ekf_q I2 (process noise)
    ekf_r: float = 1000.0               # Rd = ekf_r I2 (GNSS noise)
    ekf_alpha_speed: float = 1e-5       # Singer constant of the speed
    ekf_alpha_course_rate: float = 1e-5 # Singer constant of the course rate

    @property
    def kp(self) -> float:
        return self.t_nomoto / self.k_nomoto * self.wn ** 2

    @property
    def td(self) -> float:
        return self.t_nomoto / (self.k_nomoto * self.kp) * (2.0 * self.wn - 1.0 / self.t_nomoto)

    @property
    def ti(self) -> float:
        return 10.0 / self.wn

    def __post_init__(self):
        check_parameters(self, positive=("delta_h", "r_switch", "k_f", "omega_chi_max", "wn", "t_nomoto",
                                         "k_nomoto", "rudder_max", "t_rudder", "ekf_q", "ekf_r"),
                         non_negative=("ekf_alpha_speed", "ekf_alpha_course_rate"))
        z = self.gnss_decimation
        if (isinstance(z, bool) or not isinstance(z, (int, float, np.integer, np.floating))
                or not math.isfinite(z) or int(z) != z or z < 1):
            raise ValueError(f"MarinerNavigation.gnss_decimation must be an integer >= 1; got {z!r}")


@dataclass(frozen=True)
class _NavigationGains:
    """The navigation as the compiled loop reads it (derived gains included)."""

    delta_h: float
    r_switch: float
    k_f: float
    omega_chi_max: float
    k_nomoto: float
    kp: float
    td: float
    ti: float
    rudder_max: float
    t_rudder: float
    gnss_decimation: float
    ekf_q: float
    ekf_r: float
    ekf_alpha_speed: float
    ekf_alpha_course_rate: float


_ParameterRecord = record_type(MarinerParameters, "_ParameterRecord")
_NavigationRecord = record_type(_NavigationGains, "_NavigationRecord")

# Log rows after the shared Trajectory rows (``base.ROW_*``): the vessel's own signals.
_SIGNALS = ("u_perturbation", "rudder", "rudder_command", "chi_ref", "chi_d", "omega_chi_d",
            "U_hat", "chi_hat", "omega_chi_hat")
_N_ROWS = ROW_SIGNALS + len(_SIGNALS)
_N_STATE = 7

# Carried state of the resumable loop (see the module docstring).
_C_X = 0
_C_X_PRD = _C_X + _N_STATE
_C_P_PRD = _C_X_PRD + 5
_C_X_HAT = _C_P_PRD + 25
_C_K = _C_X_HAT + 5
_C_COUNT = _C_K + 1
_C_CHI_D = _C_K + 2
_C_OMEGA_CHI_D = _C_K + 3
_C_E_INT = _C_K + 4
_C_DELTA_C = _C_K + 5
_N_CARRY = _C_K + 6


@dataclass(frozen=True)
class _MassTerms:
    """Inertia terms of ``mariner.m`` derived once from the parameters (reciprocals spare divisions)."""

    inv_L: float
    inv_m11: float
    m22: float
    m23: float
    m32: float
    m33: float
    inv_det: float

    @classmethod
    def of(cls, p: MarinerParameters) -> "_MassTerms":
        m11 = p.m - p.Xudot
        m22 = p.m - p.Yvdot
        m23 = p.m * p.xG - p.Yrdot
        m32 = p.m * p.xG - p.Nvdot
        m33 = p.Iz - p.Nrdot
        return cls(1.0 / p.L, 1.0 / m11, m22, m23, m32, m33, 1.0 / (m22 * m33 - m23 * m32))


_MassRecord = record_type(_MassTerms, "_MassRecord")


@compiled(inline="always")
def mariner_derivatives(x, delta_command, model, xdot):
    """State derivative of the Mariner (MSS ``mariner.m``), written into ``xdot`` (7,).

    ``model`` is ``(parameters, mass terms)``.  ``delta_command`` is the commanded
    rudder (rad); the model's internal command is its negative, saturated at
    ``delta_max``, and the rudder follows it with a 1 s time constant limited to
    ``ddelta_max`` (rad/s).  Non-dimensional states: ``u' = u/U``, ``v' = v/U``,
    ``r' = r L/U`` with ``U = sqrt((U0 + u)^2 + v^2)``.
    """
    p, mass = model
    L = p.L
    U = math.sqrt((p.U0 + x[0]) ** 2 + x[1] ** 2)
    inv_U = 1.0 / U
    u = x[0] * inv_U
    v = x[1] * inv_U
    r = x[2] * L * inv_U
    psi = x[5]
    delta = x[6]

    delta_c = -delta_command
    if abs(delta_c) >= p.delta_max:
        delta_c = sign(delta_c) * p.delta_max
    delta_dot = delta_c - delta
    if abs(delta_dot) >= p.ddelta_max:
        delta_dot = sign(delta_dot) * p.ddelta_max

    X = (p.Xu * u + p.Xuu * u ** 2 + p.Xuuu * u ** 3 + p.Xvv * v ** 2 + p.Xrr * r ** 2
         + p.Xrv * r * v + p.Xdd * delta ** 2 + p.Xudd * u * delta ** 2 + p.Xvd * v * delta
         + p.Xuvd * u * v * delta)
    Y = (p.Yv * v + p.Yr * r + p.Yvvv * v ** 3 + p.Yvvr * v ** 2 * r + p.Yvu * v * u
         + p.Yru * r * u + p.Yd * delta + p.Yddd * delta ** 3 + p.Yud * u * delta
         + p.Yuud * u ** 2 * delta + p.Yvdd * v * delta ** 2 + p.Yvvd * v ** 2 * delta
         + (p.Y0 + p.Y0u * u + p.Y0uu * u ** 2))
    N = (p.Nv * v + p.Nr * r + p.Nvvv * v ** 3 + p.Nvvr * v ** 2 * r + p.Nvu * v * u
         + p.Nru * r * u + p.Nd * delta + p.Nddd * delta ** 3 + p.Nud * u * delta
         + p.Nuud * u ** 2 * delta + p.Nvdd * v * delta ** 2 + p.Nvvd * v ** 2 * delta
         + (p.N0 + p.N0u * u + p.N0uu * u ** 2))

    u2_over_l = U * U * mass.inv_L
    cpsi = math.cos(psi)
    spsi = math.sin(psi)
    xdot[0] = X * u2_over_l * mass.inv_m11
    xdot[1] = -(-mass.m33 * Y + mass.m23 * N) * u2_over_l * mass.inv_det
    xdot[2] = (-mass.m32 * Y + mass.m22 * N) * u2_over_l * mass.inv_L * mass.inv_det
    xdot[3] = (cpsi * (p.U0 * inv_U + u) - spsi * v) * U
    xdot[4] = (spsi * (p.U0 * inv_U + u) + cpsi * v) * U
    xdot[5] = r * U * mass.inv_L
    xdot[6] = delta_dot


_rk4_step = make_rk4_step(mariner_derivatives)


@compiled
def _initial_state(wpt, u0, carry):
    """The carried state of step 0: at the first waypoint, heading for the second, at speed ``u0``."""
    psi0 = math.atan2(wpt[1, 1] - wpt[0, 1], wpt[1, 0] - wpt[0, 0])
    carry[:] = 0.0
    carry[_C_X + 5] = psi0
    # EKF: x = [x, y, U, chi, omega_chi], P = I
    carry[_C_X_PRD + 2] = u0
    carry[_C_X_PRD + 3] = psi0
    for j in range(5):
        carry[_C_P_PRD + 6 * j] = 1.0
        carry[_C_X_HAT + j] = carry[_C_X_PRD + j]
    carry[_C_COUNT] = 1.0
    carry[_C_CHI_D] = psi0


@compiled(inline="always")
def _copy_arrays(carry, x, x_prd, p_prd, x_hat, to_carry):
    """Copy the carried arrays between ``carry`` and the loop's own (``to_carry``: into ``carry``)."""
    for j in range(_N_STATE):
        if to_carry:
            carry[_C_X + j] = x[j]
        else:
            x[j] = carry[_C_X + j]
    for j in range(5):
        if to_carry:
            carry[_C_X_PRD + j] = x_prd[j]
            carry[_C_X_HAT + j] = x_hat[j]
        else:
            x_prd[j] = carry[_C_X_PRD + j]
            x_hat[j] = carry[_C_X_HAT + j]
        for m in range(5):
            if to_carry:
                carry[_C_P_PRD + 5 * j + m] = p_prd[j, m]
            else:
                p_prd[j, m] = carry[_C_P_PRD + 5 * j + m]


@compiled(inline="always")
def _save_scalars(carry, k, count, chi_d, omega_chi_d, e_int, delta_c):
    carry[_C_K] = k
    carry[_C_COUNT] = count
    carry[_C_CHI_D] = chi_d
    carry[_C_OMEGA_CHI_D] = omega_chi_d
    carry[_C_E_INT] = e_int
    carry[_C_DELTA_C] = delta_c


@compiled
def _closed_loop(wpt, start, stop, stop_at_last_waypoint, noise, model, nav, h, carry, log, k_used, k_after,
                 period, hook):
    """The SIMmariner LOS loop (ControlFlag 2), steps ``start .. stop - 1`` from the state in ``carry``.

    Column ``i`` of ``log`` (rows as ``_ROW_*``) receives sample ``i``; ``carry``
    (``_C_*``) holds the state after the last step run.  Every ``period`` steps
    (0: never) ``hook(steps done)`` is called with the state saved; a non-zero
    answer stops the loop.  Returns ``(rows, status)``: the number of samples now
    in the log and ``RAN``, ``LAST_WAYPOINT``, ``DIVERGED`` or ``HOOK_STOP``.
    ``noise`` is (n_steps, 4) measurement noise on (r, x, y, psi) or empty for a
    noise-free run.  Nothing is allocated per step.
    """
    p = model[0]
    n_wpt = wpt.shape[0]
    x = np.empty(_N_STATE)
    x_prd = np.empty(5)
    p_prd = np.empty((5, 5))
    x_hat = np.empty(5)
    _copy_arrays(carry, x, x_prd, p_prd, x_hat, False)
    k = int(carry[_C_K])
    count = int(carry[_C_COUNT])
    chi_d = carry[_C_CHI_D]
    omega_chi_d = carry[_C_OMEGA_CHI_D]
    e_int = carry[_C_E_INT]
    delta_c = carry[_C_DELTA_C]

    work = np.empty((5, _N_STATE))
    has_noise = noise.shape[0] > 0
    p_hat = np.empty((5, 5))          # written before it is read in every step
    ekf_work = np.empty((2, 5, 5))
    q_d = np.eye(2) * nav.ekf_q
    r_d = np.eye(2) * nav.ekf_r
    z_decim = int(nav.gnss_decimation)
    next_hook = (start // period + 1) * period if period > 0 else -1

    rows = stop
    status = RAN
    for i in range(start, stop):
        xpos = x[3]
        ypos = x[4]
        if has_noise:
            xpos += noise[i, 1]
            ypos += noise[i, 2]
        u_hat = x_hat[2]
        chi_hat = x_hat[3]
        omega_chi_hat = x_hat[4]

        chi_ref, y_e, k_next = los_chi(xpos, ypos, wpt, k, nav.delta_h, nav.r_switch)
        chi_d, omega_chi_d = los_observer(chi_d, omega_chi_d, chi_ref, h, nav.k_f)
        omega_chi_d = sat(omega_chi_d, nav.omega_chi_max)
        delta_pid, e = pid_course(chi_hat, omega_chi_hat, chi_d, omega_chi_d, e_int,
                                  nav.k_nomoto, nav.kp, nav.td, nav.ti)
        delta_c = sat(delta_c, nav.rudder_max)

        u_surge = p.U0 + x[0]
        log[ROW_POSITION, i] = x[3]
        log[ROW_POSITION + 1, i] = x[4]
        log[ROW_POSITION + 2, i] = 0.0
        log[ROW_ATTITUDE, i] = 0.0
        log[ROW_ATTITUDE + 1, i] = 0.0
        log[ROW_ATTITUDE + 2, i] = x[5]
        log[ROW_VELOCITY, i] = u_surge
        log[ROW_VELOCITY + 1, i] = x[1]
        log[ROW_VELOCITY + 2, i] = 0.0
        log[ROW_VELOCITY + 3, i] = 0.0
        log[ROW_VELOCITY + 4, i] = 0.0
        log[ROW_VELOCITY + 5, i] = x[2]
        log[ROW_Y_E, i] = y_e
        log[ROW_Z_E, i] = 0.0
        log[ROW_SIGNALS, i] = x[0]
        log[ROW_SIGNALS + 1, i] = -x[6]
        log[ROW_SIGNALS + 2, i] = delta_c
        log[ROW_SIGNALS + 3, i] = chi_ref
        log[ROW_SIGNALS + 4, i] = chi_d
        log[ROW_SIGNALS + 5, i] = omega_chi_d
        log[ROW_SIGNALS + 6, i] = u_hat
        log[ROW_SIGNALS + 7, i] = chi_hat
        log[ROW_SIGNALS + 8, i] = omega_chi_hat
        k_used[i] = k
        k_after[i] = k_next
        k = k_next

        _rk4_step(x, delta_c, model, h, work)
        e_int += h * e
        delta_c += h * (delta_pid - delta_c) / nav.t_rudder
        count = ekf5_ned(x_prd, p_prd, count, xpos, ypos, h, z_decim, q_d, r_d,
                         nav.ekf_alpha_speed, nav.ekf_alpha_course_rate, x_hat, p_hat, ekf_work)

        status = step_status(all_finite(x), k, n_wpt, stop_at_last_waypoint)
        if status != RAN:
            rows = i + 1
            break
        if i + 1 == next_hook:
            next_hook += period
            if i + 1 < stop:
                _save_scalars(carry, k, count, chi_d, omega_chi_d, e_int, delta_c)
                _copy_arrays(carry, x, x_prd, p_prd, x_hat, True)
                if hook(i + 1) != 0:
                    status = HOOK_STOP
                    rows = i + 1
                    break
    _save_scalars(carry, k, count, chi_d, omega_chi_d, e_int, delta_c)
    _copy_arrays(carry, x, x_prd, p_prd, x_hat, True)
    return rows, status


_MSS_WAYPOINTS = Waypoints(np.column_stack((
    [0.0, 2000.0, 5000.0, 3000.0, 6000.0, 10000.0],
    [0.0, 0.0, 5000.0, 8000.0, 12000.0, 12000.0],
)))

#: MSS measurement noise standard deviations on (r rad/s, x m, y m, psi rad).
_NOISE_STD = np.array([1e-4, 0.01, 0.01, 1e-4])


@dataclass(frozen=True)
class Mariner(Vessel):
    """Mariner-class cargo ship in LOS path following (MSS SIMmariner, ControlFlag 2).

    ``h = 0.05 s``, ``T_final = 3000 s``; search half-width ``delta = 400 m``.
    """

    name = "mariner"
    dim = 2
    h = 0.05
    t_final = 3000.0
    delta = 400.0
    max_depth = None

    parameters: MarinerParameters = field(default_factory=MarinerParameters)
    navigation: MarinerNavigation = field(default_factory=MarinerNavigation)

    @property
    def default_waypoints(self) -> Waypoints:
        return _MSS_WAYPOINTS

    def _noise(self, rng: np.random.Generator, n_steps: int) -> np.ndarray:
        return rng.standard_normal((n_steps, 4)) * _NOISE_STD

    _n_rows = _N_ROWS
    _signals = _SIGNALS
    _n_carry = _N_CARRY
    _n_state = _N_STATE

    def _initial_state(self, wpt, navigation, carry) -> None:
        _initial_state(wpt, float(self.parameters.U0), carry)

    def _loop(self, wpt, stop_at_last_waypoint, noise, navigation, log, k_used, k_after, carry):
        gains = _NavigationGains(
            **{f: getattr(navigation, f) for f in _NavigationRecord._fields})
        model = (to_record(_ParameterRecord, self.parameters),
                 to_record(_MassRecord, _MassTerms.of(self.parameters)))
        nav = to_record(_NavigationRecord, gains)
        h = self.h

        def run(start, stop, period, hook):
            return _closed_loop(wpt, start, stop, stop_at_last_waypoint, noise, model, nav, h,
                                carry, log, k_used, k_after, period, hook)
        return run

    def _state_fields(self, state):
        u, v, r, x_n, y_e, psi, _ = state
        return (np.array([x_n, y_e, 0.0]), np.array([0.0, 0.0, psi]),
                np.array([self.parameters.U0 + u, v, 0.0, 0.0, 0.0, r]))

