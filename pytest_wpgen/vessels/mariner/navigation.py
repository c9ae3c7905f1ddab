"""The Mariner's navigation under test (MSS ``SIMmariner.m``, ControlFlag 2): its parameters and the
gains the compiled loop reads.

LOS guidance with along-track switching (:func:`..gnc.guidance.los_track`), a LOS observer with a
course-rate limit, a PID course autopilot with course-rate feedforward (pole placement on the
Nomoto model), a 1 s low-pass on the rudder command, and the SOG/COG EKF (:mod:`.ekf`).
Distances in m, angles in rad, times in s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base import check_parameters, record_type
from ..kernel.jit import compiled

__all__ = ["MarinerNavigation", "NavigationGains", "NavigationRecord", "course_autopilot"]

_DEG = math.pi / 180.0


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
class NavigationGains:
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


NavigationRecord = record_type(NavigationGains, "NavigationRecord")


@compiled(inline="always")
def course_autopilot(e, e_int, omega_chi_d, omega_chi_hat, nav):
    """The rudder command (rad, before its low-pass): a PID on the course error with course-rate feedforward.

    ``delta = omega_chi_d / K - Kp (e + Td (omega_chi_hat - omega_chi_d) + e_int / Ti)`` for the course
    error ``e = ssa(chi_hat - chi_d)`` (rad), its integral ``e_int`` (rad s), the observer's course-rate
    reference ``omega_chi_d`` and the EKF's course rate ``omega_chi_hat`` (rad/s); ``nav`` the
    :class:`NavigationGains` record (Nomoto gain ``K``, ``Kp``, ``Td``, ``Ti`` of :class:`MarinerNavigation`).
    """
    return omega_chi_d / nav.k_nomoto - nav.kp * (e + nav.td * (omega_chi_hat - omega_chi_d) + e_int / nav.ti)
