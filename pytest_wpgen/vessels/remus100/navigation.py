"""The Remus 100's navigation under test (MSS ``SIMremus100.m``, ControlFlag 4): its parameters, the
gains the compiled loop reads, and its autopilots.

3-D adaptive LOS guidance (:func:`..gnc.guidance.alos_3d_track`) gives the yaw and pitch
references; two LOS observers filter them; the rudder follows an integral sliding-mode heading
controller (:func:`heading_autopilot`), the stern planes a PID pitch (depth) autopilot
(:func:`pitch_autopilot`); the propeller speed ramps to ``n_d`` (:func:`propeller_command`).
Distances in m, angles in rad, rates in rad/s, times in s, propeller in RPM.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..base import check_parameters, record_type
from ..gnc.angles import ssa_lanes
from ..gnc.autopilots import integral_smc_heading, pid_moment
from ..gnc.saturation import sat
from ..kernel.jit import compiled

__all__ = ["Remus100Navigation", "Remus100PitchGains", "NavigationGains", "NavigationRecord", "heading_autopilot",
           "pitch_autopilot", "propeller_command"]

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class Remus100Navigation:
    """The navigation under test: 3-D ALOS, LOS observers, SMC heading, PID pitch (SIMremus100 mode 4).

    Distances in m, angles in rad, rates in rad/s, times in s, propeller in RPM.
    The pitch PID gains follow from pole placement on the pitch inertia M55
    (:attr:`Remus100Parameters.mass_matrix`): ``Kp = M55 w^2``, ``Kd = 2 zeta w M55``,
    ``Ki = Kp w / 10`` (5.0095, 10.019, 0.40076 by default).
    """

    delta_h: float = 20.0               # horizontal look-ahead distance Delta_h (m)
    delta_v: float = 20.0               # vertical look-ahead distance Delta_v (m)
    gamma_h: float = 0.001              # adaptation gain of beta_c_hat
    gamma_v: float = 0.001              # adaptation gain of alpha_c_hat
    m_theta: float = 20.0 * _DEG        # bound M_theta of the crab-angle estimates (rad)
    r_switch: float = 5.0               # radius of the sphere of acceptance R_switch (m)
    k_f: float = 0.5                    # LOS observer gain
    r_max: float = 5.0 * _DEG           # yaw-rate reference limit (rad/s)
    k_yaw: float = 5.0 / 20.0           # Nomoto gain K (1/s): max turn rate / max rudder
    t_yaw: float = 1.0                  # Nomoto time constant T (s)
    lam: float = 1.0                    # SMC lambda (SIMremus100 passes a literal 1 in mode 4)
    phi_b: float = 0.1                  # SMC boundary-layer thickness
    k_d: float = 0.0                    # SMC derivative gain
    k_sigma: float = 0.05               # SMC switching gain
    w_theta: float = 0.8                # pitch-loop natural frequency (rad/s)
    zeta_theta: float = 0.8             # pitch-loop relative damping
    delta_max: float = 20.0 * _DEG      # rudder and stern-plane command limit (rad)
    n_start: float = 1000.0             # initial propeller speed (RPM)
    n_d: float = 1300.0                 # desired propeller speed (RPM)
    n_rate: float = 0.1                 # propeller rate limit (RPM per step)
    n_max: float = 1525.0               # propeller command limit (RPM)

    def __post_init__(self):
        check_parameters(self, positive=("delta_h", "delta_v", "m_theta", "r_switch", "k_f", "r_max", "k_yaw",
                                         "t_yaw", "lam", "phi_b", "w_theta", "zeta_theta", "delta_max", "n_max"),
                         non_negative=("gamma_h", "gamma_v", "k_d", "k_sigma", "n_start", "n_d", "n_rate"))

    def pitch_gains(self, m55: float) -> "Remus100PitchGains":
        """The pitch PID gains for pitch inertia ``m55`` (kg m^2), by pole placement."""
        kp = m55 * self.w_theta ** 2
        return Remus100PitchGains(kp=kp, kd=m55 * 2.0 * self.zeta_theta * self.w_theta, ki=kp * self.w_theta / 10.0)


@dataclass(frozen=True)
class Remus100PitchGains:
    """Gains of the pitch PID on the stern planes: ``delta_s = -kp ssa(theta - theta_d) - kd q - ki theta_int``
    (N m per rad, per rad/s, per rad s; SIMremus100: 5.0095, 10.019, 0.40076)."""

    kp: float
    kd: float
    ki: float


@dataclass(frozen=True)
class NavigationGains:
    """The navigation as the compiled loop reads it (pitch gains included)."""

    delta_h: float
    delta_v: float
    gamma_h: float
    gamma_v: float
    m_theta: float
    r_switch: float
    k_f: float
    r_max: float
    k_yaw: float
    t_yaw: float
    lam: float
    phi_b: float
    k_d: float
    k_sigma: float
    kp_theta: float
    kd_theta: float
    ki_theta: float
    delta_max: float
    n_start: float
    n_d: float
    n_rate: float
    n_max: float


NavigationRecord = record_type(NavigationGains, "NavigationRecord")


@compiled(inline="always")
def propeller_command(n_p, nav):
    """Move the propeller command ``n_rate`` RPM towards ``n_d`` and saturate it (SIMremus100)."""
    step = (1.0 if n_p < nav.n_d else 0.0) - (1.0 if n_p > nav.n_d else 0.0)
    return sat(n_p + step * nav.n_rate, nav.n_max)


@compiled(inline="always")
def heading_autopilot(psi, r, psi_d, r_d, psi_int, nav, h):
    """The rudder: MSS's integral sliding-mode heading control (``integralSMCheading``, ``a_d = 0``).

    Yaw ``psi`` (rad) and yaw rate ``r`` (rad/s), the references ``psi_d``, ``r_d`` of the LOS
    observer, the SMC integral ``psi_int`` (rad s), ``nav`` the :class:`NavigationGains` record,
    ``h`` (s).  Returns the rudder command (rad, saturated at ``delta_max``) and the next integral.
    """
    delta_r, psi_int_next = integral_smc_heading(
        psi, r, psi_d, r_d, 0.0, psi_int, nav.k_d, nav.k_sigma, nav.lam, nav.phi_b, nav.k_yaw, nav.t_yaw, h)
    return sat(delta_r, nav.delta_max), psi_int_next


@compiled(inline="always")
def pitch_autopilot(theta, q, theta_d, theta_int, nav):
    """The stern planes (the depth autopilot: ALOS turns depth errors into ``theta_d``): a PID on pitch.

    ``delta_s = sat(-Kp ssa(theta - theta_d) - Kd q - Ki theta_int, delta_max)`` (rad) for pitch
    ``theta`` (rad), pitch rate ``q`` (rad/s), the observer's reference ``theta_d`` (rad) and the
    integral ``theta_int`` (rad s); gains from :meth:`Remus100Navigation.pitch_gains`.  The model
    takes ``-delta_s`` (SIMremus100's sign).
    """
    return sat(pid_moment(ssa_lanes(theta - theta_d), q, theta_int, nav.kp_theta, nav.kd_theta, nav.ki_theta),
               nav.delta_max)
