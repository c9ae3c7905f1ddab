"""Waypoint guidance in lane form: LOS course (2-D) and adaptive LOS (3-D), written once.

The laws are MSS's ``LOSchi`` and ``ALOS3D`` (Fossen 2021, ch. 12), with one difference of
form: MSS keeps the active waypoint index and the crab angle estimates in ``persistent``
variables; here that state is passed in and returned explicitly, so simulations never
influence each other.

Waypoints are a (N, 2) or (N, 3) float64 array in NED (x north, y east, z down;
metres).  The active-waypoint index ``k`` is 0-based: the active leg runs from
waypoint ``k`` to ``k + 1``; ``k == N - 1`` means the last waypoint is active and
the vessel holds the bearing (and depth) of the last leg.

Each law is split into the geometry of the active leg, computed once per switch with scalar
``math`` (:func:`los_leg_geometry`, :func:`alos_3d_leg`), and the per-step law on it
(:func:`los_track`, :func:`alos_3d_track`; vector maths from :mod:`..kernel.vecmath`).  The
tests check them against MSS's one-call form (``tests/reference_models/guidance.py``).
"""

from __future__ import annotations

import math

from ..kernel import vecmath as vm
from ..kernel.jit import compiled

#: Distance (m) of the virtual point placed beyond the last waypoint (MSS: R = 1e10).
_BEYOND = 1e10


@compiled
def next_point(wpt, n, k):
    """The (x, y) the active leg heads for (m): waypoint k+1, or far along the last leg once
    ``k = n - 1`` (``n``: the plan's waypoints, the first ``n`` rows of ``wpt``)."""
    if k < n - 1:
        return wpt[k + 1, 0], wpt[k + 1, 1]
    bearing = math.atan2(wpt[n - 1, 1] - wpt[n - 2, 1], wpt[n - 1, 0] - wpt[n - 2, 0])
    return (wpt[n - 1, 0] + _BEYOND * math.cos(bearing),
            wpt[n - 1, 1] + _BEYOND * math.sin(bearing))


@compiled
def los_leg_geometry(wpt, n, k):
    """The active leg as LOSchi reads it, once per switch: what :func:`los_track` reads every step.

    ``wpt`` (>= n, >= 2) waypoints (only the first ``n`` are the plan), ``k`` the active
    index.  Returns ``(x_k, y_k, cos pi_h, sin pi_h, leg length, pi_h)``: the leg's
    start (m, NED), the cosine and sine of its course ``pi_h`` (rad) and its length (m)
    to the point it heads for (waypoint k+1, or far along the last leg when ``k = n - 1``).
    """
    xk = wpt[k, 0]
    yk = wpt[k, 1]
    x_next, y_next = next_point(wpt, n, k)
    pi_h = math.atan2(y_next - yk, x_next - xk)
    length = math.sqrt((x_next - xk) ** 2 + (y_next - yk) ** 2)
    return xk, yk, math.cos(pi_h), math.sin(pi_h), length, pi_h


@compiled(inline="always")
def los_track(x, y, leg, can_switch, delta_h, r_switch):
    """One step of LOSchi (MSS; Fossen 2021 sec. 12.4) on a cached ``leg`` (from :func:`los_leg_geometry`).

    Position ``x``, ``y`` (m, NED), ``can_switch`` whether a next waypoint exists, look-ahead
    distance ``delta_h`` (m), along-track switching distance ``r_switch`` (m).  Returns ``(chi_ref,
    y_e, switch)``: the course command (rad) and cross-track error (m) of the pre-switch leg, and
    whether the along-track distance left, ``length - x_e``, is below ``r_switch``.
    """
    xk, yk, cos_h, sin_h, length, pi_h = leg
    dx = x - xk
    dy = y - yk
    x_e = dx * cos_h + dy * sin_h
    y_e = -dx * sin_h + dy * cos_h
    switch = (length - x_e < r_switch) & can_switch
    chi_ref = pi_h - vm.atan(y_e / delta_h)
    return chi_ref, y_e, switch


@compiled
def alos_3d_leg(wpt, n, k):
    """The active leg as ALOS3D reads it (scalar ``math``; computed once per switch).

    ``wpt`` (>= n, 3) waypoints (NED, m), ``n`` of them the plan, ``k`` the active index.
    Returns ``(x_k, y_k, z_k, x_next, y_next, z_next, pi_h, pi_v, cos pi_h, sin pi_h,
    cos pi_v, sin pi_v)``: the leg's start and the point it heads for (waypoint k+1, or
    far along the last leg once ``k = n - 1``) in m, its azimuth ``pi_h`` and elevation
    ``pi_v`` (rad) with their cosines and sines.
    """
    xk = wpt[k, 0]
    yk = wpt[k, 1]
    zk = wpt[k, 2]
    x_next, y_next = next_point(wpt, n, k)
    z_next = wpt[min(k + 1, n - 1), 2]          # beyond the last waypoint: hold its depth
    pi_h = math.atan2(y_next - yk, x_next - xk)
    pi_v = math.atan2(-(z_next - zk), math.sqrt((x_next - xk) ** 2 + (y_next - yk) ** 2))
    return (xk, yk, zk, x_next, y_next, z_next, pi_h, pi_v,
            math.cos(pi_h), math.sin(pi_h), math.cos(pi_v), math.sin(pi_v))


@compiled(inline="always")
def alos_3d_track(x, y, z, leg, can_switch, alpha_hat, beta_hat, delta_h, delta_v, gamma_h, gamma_v, m_theta,
                  h, r_switch):
    """One step of ALOS3D (MSS; Fossen 2021 sec. 12.5) on a cached ``leg`` (from :func:`alos_3d_leg`).

    Position ``x, y, z`` (m, NED), ``can_switch`` whether a next waypoint exists, crab-angle
    estimates ``alpha_hat`` (vertical) and ``beta_hat`` (horizontal) (rad), look-ahead distances
    ``delta_h``, ``delta_v`` (m), adaptation gains ``gamma_h``, ``gamma_v``, estimate bound
    ``m_theta`` (rad), sample time ``h`` (s), radius of the sphere of acceptance ``r_switch`` (m).

    Returns ``(psi_ref, theta_ref, y_e, z_e, switch, alpha_next, beta_next)``: the
    references (rad) of the pre-switch leg, the cross- and vertical-track errors (m),
    whether the 3-D distance to the next waypoint is below ``r_switch`` (and one exists),
    and the updated crab-angle estimates (rad).
    """
    xk, yk, zk, x_next, y_next, z_next, pi_h, pi_v, ch, sh, cv, sv = leg
    dx = x - xk
    dy = y - yk
    dz = z - zk
    a1 = ch * dx + sh * dy              # e = Ry(pi_v)' Rz(pi_h)' (p - p_k)
    y_e = -sh * dx + ch * dy
    z_e = sv * a1 + cv * dz
    d = vm.sqrt((x_next - x) ** 2 + (y_next - y) ** 2 + (z_next - z) ** 2)
    switch = (d < r_switch) & can_switch
    psi_ref = pi_h - beta_hat - vm.atan(y_e / delta_h)
    theta_ref = pi_v + alpha_hat + vm.atan(z_e / delta_v)
    alpha_next = alpha_hat + h * gamma_v * delta_v / vm.sqrt(delta_v ** 2 + z_e ** 2) \
        * projection_lanes(alpha_hat, z_e, m_theta)
    beta_next = beta_hat + h * gamma_h * delta_h / vm.sqrt(delta_h ** 2 + y_e ** 2) \
        * projection_lanes(beta_hat, y_e, m_theta)
    return psi_ref, theta_ref, y_e, z_e, switch, alpha_next, beta_next


@compiled(inline="always")
def projection_lanes(theta_hat, tau, m_theta):
    """MSS ``proj`` of ALOS3D as a select: 0 when the estimate ``theta_hat`` (rad) is beyond +-``m_theta``
    and ``tau`` would still grow it, else ``tau`` (MSS's smooth factor evaluates to exactly 1)."""
    return 0.0 if (abs(theta_hat) > m_theta and theta_hat * tau > 0.0) else tau
