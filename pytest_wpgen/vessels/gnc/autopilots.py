"""Autopilot laws shared by the vessels' navigation (Fossen 2021 ch. 15), in lane form.

Pure functions of scalars (angles in rad, rates in rad/s, times in s), inlined into the
vectorised lane loops: MSS's integral sliding-mode heading control and the PID moment law
``-Kp e - Kd rate - Ki integral`` of the pitch and yaw autopilots.
"""

from __future__ import annotations

from ..kernel.jit import compiled
from .angles import ssa_lanes
from .saturation import sat

__all__ = ["integral_smc_heading", "pid_moment"]


@compiled(inline="always")
def integral_smc_heading(psi, r, psi_d, r_d, a_d, psi_int, k_d, k_sigma, lam, phi_b, k_nomoto, t_nomoto, h):
    """MSS's integral sliding-mode heading control without branches: (rudder command, next integral).

    ``sign(sigma)`` outside the boundary layer and ``sigma / phi_b`` inside is
    ``sigma / phi_b`` clipped to [-1, 1].
    """
    e_psi = ssa_lanes(psi - psi_d)
    e_r = r - r_d
    r_r_dot = a_d - 2.0 * lam * e_r - lam ** 2 * e_psi
    r_r = r_d - 2.0 * lam * e_psi - lam ** 2 * psi_int
    sigma = r - r_r
    switching = sat(sigma / phi_b, 1.0)
    delta = (t_nomoto * r_r_dot + r_r - k_d * sigma - k_sigma * switching) / k_nomoto
    return delta, psi_int + h * e_psi




@compiled(inline="always")
def pid_moment(error, rate, integral, kp, kd, ki):
    """PID moment ``-Kp e - Kd rate - Ki integral`` (N m) for the angle error ``e = ssa(angle - angle_d)``."""
    return -kp * error - kd * rate - ki * integral
