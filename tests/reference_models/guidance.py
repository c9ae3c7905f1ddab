"""MSS's guidance laws in their scalar, one-call-per-step form: ``ssa``, ``LOSchi``, ``ALOS3D``,
``LOSobserver`` (Fossen 2021, ch. 12), with the active waypoint passed in and returned.

Waypoints are a (N, 2) or (N, 3) float64 array in NED (x north, y east, z down; metres); the
active index ``k`` is 0-based and ``k == N - 1`` holds the bearing (and depth) of the last leg.
The simulators use the lane forms of :mod:`pytest_wpgen.vessels.gnc.guidance`.
"""

from __future__ import annotations

import math

from pytest_wpgen.vessels.gnc.guidance import next_point
from pytest_wpgen.vessels.kernel import compiled

_TWO_PI = 2.0 * math.pi


@compiled(cache=False)
def ssa(angle: float) -> float:
    """Smallest signed angle: ``angle`` mapped to [-pi, pi) (rad), as MSS ``ssa``."""
    return (angle + math.pi) % _TWO_PI - math.pi


@compiled(cache=False)
def los_chi(x, y, wpt, k, delta_h, r_switch):
    """LOS course guidance with along-track waypoint switching (MSS ``LOSchi``).

    Position ``x``, ``y`` (m, NED), waypoints ``wpt`` (N, >=2), active index ``k``, look-ahead
    ``delta_h`` (m), switching distance ``r_switch`` (m).  Returns ``(chi_ref, y_e, k_next)``:
    the course command (rad) and cross-track error (m) of the pre-switch leg, the index after
    the along-track switching test ``leg_length - x_e < r_switch``.
    """
    n = wpt.shape[0]
    xk = wpt[k, 0]
    yk = wpt[k, 1]
    x_next, y_next = next_point(wpt, n, k)
    pi_h = math.atan2(y_next - yk, x_next - xk)
    x_e = (x - xk) * math.cos(pi_h) + (y - yk) * math.sin(pi_h)
    y_e = -(x - xk) * math.sin(pi_h) + (y - yk) * math.cos(pi_h)
    d = math.sqrt((x_next - xk) ** 2 + (y_next - yk) ** 2)
    k_next = k
    if d - x_e < r_switch and k < n - 1:
        k_next = k + 1
    chi_ref = pi_h - math.atan(y_e / delta_h)
    return chi_ref, y_e, k_next


@compiled(cache=False)
def _projection(theta_hat, tau, m_theta):
    """MSS ``proj``: 0 when the estimate is beyond +-M_theta and still growing, else tau."""
    if abs(theta_hat) > m_theta and theta_hat * tau > 0.0:
        return 0.0
    return tau


@compiled(cache=False)
def alos_3d(x, y, z, wpt, k, alpha_hat, beta_hat, delta_h, delta_v, gamma_h, gamma_v, m_theta, h, r_switch):
    """3-D adaptive LOS guidance with a sphere of acceptance (MSS ``ALOS3D``).

    Position ``x, y, z`` (m, NED), waypoints ``wpt`` (N, 3), active index ``k``, crab-angle
    estimates ``alpha_hat`` (vertical), ``beta_hat`` (horizontal) (rad), look-ahead distances
    ``delta_h``, ``delta_v`` (m), adaptation gains, bound ``m_theta`` (rad), sample time ``h``
    (s), switching radius ``r_switch`` (m).  Returns ``(psi_ref, theta_ref, y_e, z_e,
    alpha_c_hat, beta_c_hat, k_next, alpha_next, beta_next)``.
    """
    n = wpt.shape[0]
    xk = wpt[k, 0]
    yk = wpt[k, 1]
    zk = wpt[k, 2]
    x_next, y_next = next_point(wpt, n, k)
    z_next = wpt[min(k + 1, n - 1), 2]
    pi_h = math.atan2(y_next - yk, x_next - xk)
    pi_v = math.atan2(-(z_next - zk), math.sqrt((x_next - xk) ** 2 + (y_next - yk) ** 2))
    dx = x - xk
    dy = y - yk
    dz = z - zk
    ch = math.cos(pi_h)
    sh = math.sin(pi_h)
    cv = math.cos(pi_v)
    sv = math.sin(pi_v)
    a1 = ch * dx + sh * dy
    a2 = -sh * dx + ch * dy
    y_e = a2
    z_e = sv * a1 + cv * dz
    d = math.sqrt((x_next - x) ** 2 + (y_next - y) ** 2 + (z_next - z) ** 2)
    k_next = k
    if d < r_switch and k < n - 1:
        k_next = k + 1
    psi_ref = pi_h - beta_hat - math.atan(y_e / delta_h)
    theta_ref = pi_v + alpha_hat + math.atan(z_e / delta_v)
    alpha_next = alpha_hat + h * gamma_v * delta_v / math.sqrt(delta_v ** 2 + z_e ** 2) \
        * _projection(alpha_hat, z_e, m_theta)
    beta_next = beta_hat + h * gamma_h * delta_h / math.sqrt(delta_h ** 2 + y_e ** 2) \
        * _projection(beta_hat, y_e, m_theta)
    return psi_ref, theta_ref, y_e, z_e, alpha_hat, beta_hat, k_next, alpha_next, beta_next


@compiled(cache=False)
def los_observer(angle, rate, command, h, k_f):
    """LOS observer (MSS ``LOSobserver``): the filtered angle (rad) and its rate (rad/s) after one
    step of ``h`` s towards ``command`` (rad), gain ``k_f``, ``T_f = 1 / (K_f + 2 sqrt(K_f) + 1)``."""
    t_f = 1.0 / (k_f + 2.0 * math.sqrt(k_f) + 1.0)
    xi = angle - rate
    angle_next = angle + h * (rate + k_f * ssa(command - angle))
    phi = math.exp(-h / t_f)
    xi = phi * xi + (1.0 - phi) * angle
    return angle_next, angle_next - xi
