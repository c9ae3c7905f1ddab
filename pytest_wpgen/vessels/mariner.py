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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from .jit import compiled

from ..waypoints import Waypoints
from .autopilot import ekf5_ned, pid_course
from .base import ClosedLoopLog, Vessel, record_type, to_record
from .gnc import sat, sign, ssa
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
        for name in ("delta_h", "r_switch", "k_f", "omega_chi_max", "wn", "t_nomoto",
                     "k_nomoto", "rudder_max", "t_rudder", "ekf_q", "ekf_r"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"MarinerNavigation.{name} must be a positive number; got {value!r}")
        if int(self.gnss_decimation) != self.gnss_decimation or self.gnss_decimation < 1:
            raise ValueError(f"MarinerNavigation.gnss_decimation must be an integer >= 1; got {self.gnss_decimation!r}")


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

# Rows of the log written by the compiled loop, one column per sample (the state
# before the step and the commands of the step).  The first 14 rows are laid out
# as the Trajectory fields, so packing is free: position (x, y, z), attitude
# (roll, pitch, yaw), velocity (u, v, w, p, q, r), y_e, z_e.
_ROW_POSITION = 0
_ROW_ATTITUDE = 3
_ROW_VELOCITY = 6
_ROW_Y_E = 12
_ROW_Z_E = 13
_SIGNALS = ("u_perturbation", "rudder", "rudder_command", "chi_ref", "chi_d", "omega_chi_d",
            "U_hat", "chi_hat", "omega_chi_hat")
_ROW_SIGNALS = 14
_N_ROWS = _ROW_SIGNALS + len(_SIGNALS)
_N_STATE = 7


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
def _closed_loop(wpt, n_steps, stop_at_last_waypoint, noise, model, nav, h, log, k_used, k_after):
    """The SIMmariner LOS loop (ControlFlag 2), one row of ``rows`` per step.

    Column ``i`` of ``log`` (rows as ``_ROW_*``) receives sample ``i``.  Returns
    ``(n_samples, diverged)``.  ``noise`` is (n_steps, 4) measurement noise on
    (r, x, y, psi) or empty for a noise-free run.  Nothing is allocated per step.
    """
    p = model[0]
    n_wpt = wpt.shape[0]
    psi0 = math.atan2(wpt[1, 1] - wpt[0, 1], wpt[1, 0] - wpt[0, 0])
    x = np.zeros(_N_STATE)
    x[5] = psi0
    work = np.empty((5, _N_STATE))
    has_noise = noise.shape[0] > 0

    # EKF: x = [x, y, U, chi, omega_chi]
    x_prd = np.array([x[3], x[4], p.U0, psi0, 0.0])
    p_prd = np.eye(5)
    x_hat = x_prd.copy()
    p_hat = np.eye(5)
    ekf_work = np.empty((2, 5, 5))
    q_d = np.eye(2) * nav.ekf_q
    r_d = np.eye(2) * nav.ekf_r
    count = 1
    z_decim = int(nav.gnss_decimation)

    k = 0
    chi_d = psi0
    omega_chi_d = 0.0
    e_int = 0.0
    delta_c = 0.0
    n_rows = n_steps
    diverged = False
    for i in range(n_steps):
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
        log[_ROW_POSITION, i] = x[3]
        log[_ROW_POSITION + 1, i] = x[4]
        log[_ROW_POSITION + 2, i] = 0.0
        log[_ROW_ATTITUDE, i] = 0.0
        log[_ROW_ATTITUDE + 1, i] = 0.0
        log[_ROW_ATTITUDE + 2, i] = x[5]
        log[_ROW_VELOCITY, i] = u_surge
        log[_ROW_VELOCITY + 1, i] = x[1]
        log[_ROW_VELOCITY + 2, i] = 0.0
        log[_ROW_VELOCITY + 3, i] = 0.0
        log[_ROW_VELOCITY + 4, i] = 0.0
        log[_ROW_VELOCITY + 5, i] = x[2]
        log[_ROW_Y_E, i] = y_e
        log[_ROW_Z_E, i] = 0.0
        log[_ROW_SIGNALS, i] = x[0]
        log[_ROW_SIGNALS + 1, i] = -x[6]
        log[_ROW_SIGNALS + 2, i] = delta_c
        log[_ROW_SIGNALS + 3, i] = chi_ref
        log[_ROW_SIGNALS + 4, i] = chi_d
        log[_ROW_SIGNALS + 5, i] = omega_chi_d
        log[_ROW_SIGNALS + 6, i] = u_hat
        log[_ROW_SIGNALS + 7, i] = chi_hat
        log[_ROW_SIGNALS + 8, i] = omega_chi_hat
        k_used[i] = k
        k_after[i] = k_next
        k = k_next

        _rk4_step(x, delta_c, model, h, work)
        e_int += h * e
        delta_c += h * (delta_pid - delta_c) / nav.t_rudder
        count = ekf5_ned(x_prd, p_prd, count, xpos, ypos, h, z_decim, q_d, r_d,
                         nav.ekf_alpha_speed, nav.ekf_alpha_course_rate, x_hat, p_hat, ekf_work)

        finite = True
        for j in range(_N_STATE):
            if not math.isfinite(x[j]):
                finite = False
        if not finite:
            diverged = True
            n_rows = i + 1
            break
        if stop_at_last_waypoint and k == n_wpt - 1:
            n_rows = i + 1
            break
    return n_rows, diverged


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

    def _run(self, wpt, n_steps, stop_at_last_waypoint, noise, navigation) -> ClosedLoopLog:
        gains = _NavigationGains(
            **{f: getattr(navigation, f) for f in _NavigationRecord._fields})
        log = np.empty((_N_ROWS, n_steps))
        k_used = np.empty(n_steps, dtype=np.int64)
        k_after = np.empty(n_steps, dtype=np.int64)
        n_samples, diverged = _closed_loop(
            wpt, n_steps, stop_at_last_waypoint, noise,
            (to_record(_ParameterRecord, self.parameters),
             to_record(_MassRecord, _MassTerms.of(self.parameters))),
            to_record(_NavigationRecord, gains),
            self.h, log, k_used, k_after)
        return ClosedLoopLog(log[:, :n_samples], k_used[:n_samples], k_after[:n_samples], diverged)

    def _pack(self, plan, log, t):
        rows = log.rows
        return {
            "position": rows[_ROW_POSITION:_ROW_POSITION + 3].T,
            "attitude": rows[_ROW_ATTITUDE:_ROW_ATTITUDE + 3].T,
            "velocity": rows[_ROW_VELOCITY:_ROW_VELOCITY + 6].T,
            "cross_track": rows[_ROW_Y_E],
            "vertical_track": rows[_ROW_Z_E],
            "signals": {name: rows[_ROW_SIGNALS + j] for j, name in enumerate(_SIGNALS)},
        }
