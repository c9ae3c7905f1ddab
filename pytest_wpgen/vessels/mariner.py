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

The closed loop runs on the lockstep skeleton (:mod:`.lockstep`): B plans side by side,
one lane each.  Carried state (``_C_*``, one column per lane of the (n_carry, L) array):
``x`` (7), the EKF prediction ``x_prd`` (5) and covariance ``P_prd`` (5x5, row-major), the
EKF estimate ``x_hat`` (5), then ``k`` (active waypoint), ``count`` (EKF decimation
counter, the same in every lane), ``chi_d``, ``omega_chi_d`` (LOS observer), ``e_int``
(course-error integral), ``delta_c`` (low-passed rudder command), the active leg's cached
geometry (``_C_LEG_*``, refreshed at each switch), the step's GNSS fix, and EKF scratch rows.

One step (:func:`_make_step`), in MSS's order: measure the position (with the MSS noise
when on), LOS guidance on the cached leg (the switch takes effect at the next step), LOS
observer and course-rate limit, PID course autopilot, log, RK4 with the saturated rudder
command, the course-error integral and the rudder low-pass; then the EKF (corrector every
``gnss_decimation``-th step, predictor every step).  The lane loops are vectorised
(``vecmath`` for sin, cos, atan; ``gnc.ssa_lanes`` for ``ssa``): the results agree with
the scalar formulas to rounding, and every lane gets the same bits in any batch.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from ..waypoints import Waypoints
from . import vecmath as vm
from .base import Vessel, check_parameters, record_type, to_record
from .gnc import clamp, ssa_lanes
from .guidance import los_leg_geometry
from .integrate import make_rk4_tuple_step
from .jit import compiled
from .lockstep import fixed_shape, lane_function, make_closed_loop
from .logs import ROW_ATTITUDE, ROW_POSITION, ROW_SIGNALS, ROW_VELOCITY, ROW_Y_E, ROW_Z_E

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

# Carried state, one column per lane (see the module docstring and :mod:`.lockstep`).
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
_C_LEG_K = _C_K + 6             # the active leg's geometry, cached at each switch
_C_LEG_X = _C_LEG_K + 1
_C_LEG_Y = _C_LEG_K + 2
_C_LEG_COS = _C_LEG_K + 3
_C_LEG_SIN = _C_LEG_K + 4
_C_LEG_LENGTH = _C_LEG_K + 5
_C_LEG_ANGLE = _C_LEG_K + 6
_C_MEAS_X = _C_LEG_K + 7        # the GNSS fix of the step, for the EKF
_C_MEAS_Y = _C_MEAS_X + 1
_C_GAIN = _C_MEAS_X + 2         # EKF scratch: gain (5x2), Ad P_hat (5x5), P_hat (5x5)
_C_TMP = _C_GAIN + 10
_C_P_HAT = _C_TMP + 25
_N_CARRY = _C_P_HAT + 25

#: rows of the lean log (:data:`.logs.LEAN_NAMES`)
_LEAN = ("x", "y", "yaw", "surge", "sway")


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
def mariner_derivatives(x, delta_command, model):
    """State derivative of the Mariner (MSS ``mariner.m``): ``xdot`` as a 7-tuple.

    ``x`` is the state 7-tuple ``(u, v, r, x_n, y_e, psi, delta)`` (module docstring),
    ``model`` is ``(parameters, mass terms)``.  ``delta_command`` is the commanded
    rudder (rad); the model's internal command is its negative, saturated at
    ``delta_max``, and the rudder follows it with a 1 s time constant limited to
    ``ddelta_max`` (rad/s).  Non-dimensional states: ``u' = u/U``, ``v' = v/U``,
    ``r' = r L/U`` with ``U = sqrt((U0 + u)^2 + v^2)``.  Branch-free (the lane loops
    of the batched kernel vectorise it).
    """
    p, mass = model
    L = p.L
    U = vm.sqrt((p.U0 + x[0]) ** 2 + x[1] ** 2)
    inv_U = 1.0 / U
    u = x[0] * inv_U
    v = x[1] * inv_U
    r = x[2] * L * inv_U
    psi = x[5]
    delta = x[6]

    delta_c = clamp(-delta_command, -p.delta_max, p.delta_max)
    delta_dot = clamp(delta_c - delta, -p.ddelta_max, p.ddelta_max)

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
    cpsi = vm.cos(psi)
    spsi = vm.sin(psi)
    return (X * u2_over_l * mass.inv_m11,
            -(-mass.m33 * Y + mass.m23 * N) * u2_over_l * mass.inv_det,
            (-mass.m32 * Y + mass.m22 * N) * u2_over_l * mass.inv_L * mass.inv_det,
            (cpsi * (p.U0 * inv_U + u) - spsi * v) * U,
            (spsi * (p.U0 * inv_U + u) + cpsi * v) * U,
            r * U * mass.inv_L,
            delta_dot)


_rk4_step = make_rk4_tuple_step(mariner_derivatives)


@compiled
def _initial_state(wpt, n_wpt, u0, carry):
    """The carried state of step 0 of every lane: at its first waypoint, heading for the second, at ``u0``."""
    for b in range(carry.shape[1]):
        psi0 = math.atan2(wpt[b, 1, 1] - wpt[b, 0, 1], wpt[b, 1, 0] - wpt[b, 0, 0])
        for j in range(carry.shape[0]):
            carry[j, b] = 0.0
        carry[_C_X + 5, b] = psi0
        # EKF: x = [x, y, U, chi, omega_chi], P = I
        carry[_C_X_PRD + 2, b] = u0
        carry[_C_X_PRD + 3, b] = psi0
        for j in range(5):
            carry[_C_P_PRD + 6 * j, b] = 1.0
            carry[_C_X_HAT + j, b] = carry[_C_X_PRD + j, b]
        carry[_C_COUNT, b] = 1.0
        carry[_C_CHI_D, b] = psi0
        _refresh_leg(wpt, n_wpt, carry, b)


@compiled(inline="always")
def _refresh_leg(wpt, n_wpt, carry, b):
    """Cache lane ``b``'s active-leg geometry (``_C_LEG*``) for its waypoint index ``k``."""
    k = int(carry[_C_K, b])
    xk, yk, cos_h, sin_h, length, pi_h = los_leg_geometry(wpt[b], n_wpt[b], k)
    carry[_C_LEG_K, b] = k
    carry[_C_LEG_X, b] = xk
    carry[_C_LEG_Y, b] = yk
    carry[_C_LEG_COS, b] = cos_h
    carry[_C_LEG_SIN, b] = sin_h
    carry[_C_LEG_LENGTH, b] = length
    carry[_C_LEG_ANGLE, b] = pi_h


@compiled
def _ekf_gain(carry, b, r):
    """EKF corrector, part 1 (MSS ``EKF_5states``) on lane ``b``:
    the Kalman gain (rows ``_C_GAIN``, 5x2) and the corrected estimate ``x_hat`` from the GNSS
    fix saved in ``_C_MEAS_X``/``_C_MEAS_Y``; ``Rd = r I2``."""
    lane_function()
    s00 = carry[_C_P_PRD + 0, b] + r
    s01 = carry[_C_P_PRD + 1, b]
    s10 = carry[_C_P_PRD + 5, b]
    s11 = carry[_C_P_PRD + 6, b] + r
    det = s00 * s11 - s01 * s10
    i00 = s11 / det
    i01 = -s01 / det
    i10 = -s10 / det
    i11 = s00 / det
    eps_x = carry[_C_MEAS_X, b] - carry[_C_X_PRD, b]
    eps_y = carry[_C_MEAS_Y, b] - carry[_C_X_PRD + 1, b]
    for i in range(5):
        pi0 = carry[_C_P_PRD + 5 * i, b]
        pi1 = carry[_C_P_PRD + 5 * i + 1, b]
        g0 = pi0 * i00 + pi1 * i10
        g1 = pi0 * i01 + pi1 * i11
        carry[_C_GAIN + 2 * i, b] = g0
        carry[_C_GAIN + 2 * i + 1, b] = g1
        carry[_C_X_HAT + i, b] = carry[_C_X_PRD + i, b] + g0 * eps_x + g1 * eps_y


@compiled
def _ekf_joseph_row(carry, b, i, r):
    """EKF corrector, part 2, on lane ``b``: row ``i`` of the Joseph-form covariance
    ``P_hat = (I - K C) P (I - K C)' + K Rd K'`` (rows ``_C_P_HAT``), ``C = [I2 0]``."""
    lane_function()
    gi0 = carry[_C_GAIN + 2 * i, b]
    gi1 = carry[_C_GAIN + 2 * i + 1, b]
    # row i of (I - K C) P: P[i] - K[i, 0] P[0] - K[i, 1] P[1]
    ti0 = carry[_C_P_PRD + 5 * i, b] - gi0 * carry[_C_P_PRD, b] - gi1 * carry[_C_P_PRD + 5, b]
    ti1 = carry[_C_P_PRD + 5 * i + 1, b] - gi0 * carry[_C_P_PRD + 1, b] - gi1 * carry[_C_P_PRD + 6, b]
    for j in range(5):
        tij = carry[_C_P_PRD + 5 * i + j, b] - gi0 * carry[_C_P_PRD + j, b] - gi1 * carry[_C_P_PRD + 5 + j, b]
        gj0 = carry[_C_GAIN + 2 * j, b]
        gj1 = carry[_C_GAIN + 2 * j + 1, b]
        krk = gi0 * (r * gj0 + 0.0 * gj1) + gi1 * (0.0 * gj0 + r * gj1)
        carry[_C_P_HAT + 5 * i + j, b] = (tij - gj0 * ti0 - gj1 * ti1) + krk


@compiled
def _ekf_predict(carry, b, src, h, q, alpha_1, alpha_2):
    """EKF predictor on lane ``b``: ``x_prd = x_hat + h f(x_hat)``, ``P_prd = Ad P Ad' + Ed Qd Ed'``
    with ``P`` the rows from ``src`` (``_C_P_HAT`` after a correction, else ``_C_P_PRD`` itself,
    which equals P_hat then); ``Qd = q I2``; ``_C_TMP`` rows are scratch."""
    lane_function()
    u_sog = carry[_C_X_HAT + 2, b]
    chi = carry[_C_X_HAT + 3, b]
    omega = carry[_C_X_HAT + 4, b]
    cchi = vm.cos(chi)
    schi = vm.sin(chi)
    carry[_C_X_PRD, b] = carry[_C_X_HAT, b] + h * u_sog * cchi
    carry[_C_X_PRD + 1, b] = carry[_C_X_HAT + 1, b] + h * u_sog * schi
    carry[_C_X_PRD + 2, b] = u_sog + h * (-alpha_1 * u_sog)
    carry[_C_X_PRD + 3, b] = chi + h * omega
    carry[_C_X_PRD + 4, b] = omega + h * (-alpha_2 * omega)
    a02 = h * cchi
    a03 = -h * u_sog * schi
    a12 = h * schi
    a13 = h * u_sog * cchi
    a22 = 1.0 - h * alpha_1
    a34 = h
    a44 = 1.0 - h * alpha_2
    for j in range(5):          # Ad P_hat
        p0 = carry[src + j, b]
        p1 = carry[src + 5 + j, b]
        p2 = carry[src + 10 + j, b]
        p3 = carry[src + 15 + j, b]
        p4 = carry[src + 20 + j, b]
        carry[_C_TMP + j, b] = p0 + a02 * p2 + a03 * p3
        carry[_C_TMP + 5 + j, b] = p1 + a12 * p2 + a13 * p3
        carry[_C_TMP + 10 + j, b] = a22 * p2
        carry[_C_TMP + 15 + j, b] = p3 + a34 * p4
        carry[_C_TMP + 20 + j, b] = a44 * p4
    for i in range(5):          # (Ad P_hat) Ad'
        t0 = carry[_C_TMP + 5 * i, b]
        t1 = carry[_C_TMP + 5 * i + 1, b]
        t2 = carry[_C_TMP + 5 * i + 2, b]
        t3 = carry[_C_TMP + 5 * i + 3, b]
        t4 = carry[_C_TMP + 5 * i + 4, b]
        carry[_C_P_PRD + 5 * i, b] = t0 + a02 * t2 + a03 * t3
        carry[_C_P_PRD + 5 * i + 1, b] = t1 + a12 * t2 + a13 * t3
        carry[_C_P_PRD + 5 * i + 2, b] = a22 * t2
        carry[_C_P_PRD + 5 * i + 3, b] = t3 + a34 * t4
        carry[_C_P_PRD + 5 * i + 4, b] = a44 * t4
    h2 = h * h              # + Ed Qd Ed', Ed = h [0 0; 0 0; 1 0; 0 0; 0 1]
    carry[_C_P_PRD + 12, b] += h2 * q
    carry[_C_P_PRD + 14, b] += h2 * 0.0
    carry[_C_P_PRD + 22, b] += h2 * 0.0
    carry[_C_P_PRD + 24, b] += h2 * q


@compiled
def _lane(i, noise_row, b, carry, log, n_wpt, noise, model, nav, h, phi, lean):
    """Step ``i`` of lane ``b`` (SIMmariner, ControlFlag 2) up to the EKF, in MSS's order: measure,
    LOS guidance, LOS observer, course autopilot, log, RK4.  The GNSS fix is kept in
    ``_C_MEAS_X``/``_C_MEAS_Y`` for the EKF, which runs after it (it reads nothing this writes)."""
    lane_function()
    p = model[0]
    x = (carry[0, b], carry[1, b], carry[2, b], carry[3, b], carry[4, b], carry[5, b], carry[6, b])
    xpos = x[3] + noise[noise_row, 1, b]
    ypos = x[4] + noise[noise_row, 2, b]
    u_hat = carry[_C_X_HAT + 2, b]
    chi_hat = carry[_C_X_HAT + 3, b]
    omega_chi_hat = carry[_C_X_HAT + 4, b]

    # LOS guidance (guidance.los_chi on the cached leg geometry)
    k = carry[_C_K, b]
    dx = xpos - carry[_C_LEG_X, b]
    dy = ypos - carry[_C_LEG_Y, b]
    cos_h = carry[_C_LEG_COS, b]
    sin_h = carry[_C_LEG_SIN, b]
    x_e = dx * cos_h + dy * sin_h
    y_e = -dx * sin_h + dy * cos_h
    switch = (carry[_C_LEG_LENGTH, b] - x_e < nav.r_switch) & (k < n_wpt[b] - 1)     # no branch
    chi_ref = carry[_C_LEG_ANGLE, b] - vm.atan(y_e / nav.delta_h)

    # LOS observer (guidance.los_observer), course-rate limit, PID course autopilot
    chi_d = carry[_C_CHI_D, b]
    omega_chi_d = carry[_C_OMEGA_CHI_D, b]
    xi = chi_d - omega_chi_d
    chi_d_next = chi_d + h * (omega_chi_d + nav.k_f * ssa_lanes(chi_ref - chi_d))
    xi = phi * xi + (1.0 - phi) * chi_d
    omega_chi_d = clamp(chi_d_next - xi, -nav.omega_chi_max, nav.omega_chi_max)
    chi_d = chi_d_next
    e = ssa_lanes(chi_hat - chi_d)
    e_int = carry[_C_E_INT, b]
    delta_pid = omega_chi_d / nav.k_nomoto - nav.kp * (e + nav.td * (omega_chi_hat - omega_chi_d) + e_int / nav.ti)
    delta_c = clamp(carry[_C_DELTA_C, b], -nav.rudder_max, nav.rudder_max)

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

    x = _rk4_step(x, delta_c, model, h)
    for j in range(_N_STATE):
        carry[_C_X + j, b] = x[j]
    carry[_C_K, b] = k + 1.0 if switch else k
    carry[_C_CHI_D, b] = chi_d
    carry[_C_OMEGA_CHI_D, b] = omega_chi_d
    carry[_C_E_INT, b] = e_int + h * e
    carry[_C_DELTA_C, b] = delta_c + h * (delta_pid - delta_c) / nav.t_rudder
    carry[_C_MEAS_X, b] = xpos
    carry[_C_MEAS_Y, b] = ypos


def _make_step(lean: bool, lanes: int):
    """The lockstep step of the Mariner for a lane capacity ``lanes``, writing the full log or
    (``lean``) the lean one."""
    n_log = len(_LEAN) if lean else _N_ROWS

    @compiled
    def step(i, noise_row, n_lanes, carry, log, args):
        vm.wide_vectors()
        wpt, n_wpt, noise, model, nav, h = args
        # constant shapes: LLVM sees the rows a constant distance apart (lockstep module)
        carry = fixed_shape(carry, (_N_CARRY, lanes))
        log = fixed_shape(log, (n_log, lanes))
        noise = fixed_shape(noise, (4, lanes))
        t_f = 1.0 / (nav.k_f + 2.0 * math.sqrt(nav.k_f) + 1.0)       # LOS observer (guidance.los_observer)
        phi = math.exp(-h / t_f)
        for b in range(n_lanes):
            _lane(i, noise_row, b, carry, log, n_wpt, noise, model, nav, h, phi, lean)
        # the EKF (MSS EKF_5states) in phases, each a loop over the lanes; the decimation counter is
        # the same in every lane: the corrector runs (or not) for all of them
        count = int(carry[_C_COUNT, 0])
        if count == 1:
            for b in range(n_lanes):
                _ekf_gain(carry, b, nav.ekf_r)
            for row in range(5):
                for b in range(n_lanes):
                    _ekf_joseph_row(carry, b, row, nav.ekf_r)
            for b in range(n_lanes):
                _ekf_predict(carry, b, _C_P_HAT, h, nav.ekf_q, nav.ekf_alpha_speed, nav.ekf_alpha_course_rate)
            count = int(nav.gnss_decimation)
        else:
            for b in range(n_lanes):
                for j in range(5):
                    carry[_C_X_HAT + j, b] = carry[_C_X_PRD + j, b]
                _ekf_predict(carry, b, _C_P_PRD, h, nav.ekf_q, nav.ekf_alpha_speed, nav.ekf_alpha_course_rate)
            count -= 1
        for b in range(n_lanes):
            carry[_C_COUNT, b] = count
            if carry[_C_K, b] != carry[_C_LEG_K, b]:       # switched: the next step follows the new leg
                _refresh_leg(wpt, n_wpt, carry, b)

    return step


@functools.cache
def _kernel(lean: bool, lanes: int):
    """The compiled lockstep loop for a lane capacity (built on first use; numba caches each on disk)."""
    return make_closed_loop(_make_step(lean, lanes), _N_STATE, _C_K)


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
    compile_seconds = 10.0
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
    _row_k = _C_K

    _lean = _LEAN

    def _initial_lanes(self, wpt, n_wpt, navigation, carry) -> None:
        _initial_state(wpt, n_wpt, float(self.parameters.U0), carry)

    def _lockstep(self, lean, wpt, n_wpt, noise, navigation):
        gains = _NavigationGains(**{f: getattr(navigation, f) for f in _NavigationRecord._fields})
        model = (to_record(_ParameterRecord, self.parameters),
                 to_record(_MassRecord, _MassTerms.of(self.parameters)))
        args = (wpt, n_wpt, noise, model, to_record(_NavigationRecord, gains), float(self.h))
        return _kernel(bool(lean), int(wpt.shape[0])), args

    def _state_fields(self, state):
        u, v, r, x_n, y_e, psi, _ = state
        return (np.array([x_n, y_e, 0.0]), np.array([0.0, 0.0, psi]),
                np.array([self.parameters.U0 + u, v, 0.0, 0.0, 0.0, r]))

