"""Shared guidance-navigation-control helpers, compiled with numba.

Every function here is a pure function over scalars or small arrays, written
once and shared by every vessel (MSS ``ssa``, ``sat``, ``Smtrx``, ``Rzyx``,
``Tzyx``, ``Rquat``, ``Tquat``, ``euler2q``, ``q2euler``).  Matrices are written
into caller-provided ``out`` arrays so that the compiled closed loops never
allocate per step.

Conventions (Fossen 2021): NED frame, metres, radians; Euler angles are the
zyx convention (roll ``phi``, pitch ``theta``, yaw ``psi``); a unit quaternion is
``q = [eta, eps1, eps2, eps3]`` with the scalar part first.
"""

from __future__ import annotations

import math

from .jit import compiled

_TWO_PI = 2.0 * math.pi


@compiled
def ssa(angle: float) -> float:
    """Smallest signed angle: ``angle`` mapped to [-pi, pi) (rad), as MSS ``ssa``."""
    return (angle + math.pi) % _TWO_PI - math.pi


_INV_TWO_PI = 1.0 / _TWO_PI


@compiled(inline="always")
def ssa_lanes(angle: float) -> float:
    """:func:`ssa` written with ``floor`` instead of the float modulo (rad, to [-pi, pi)).

    The same map up to rounding (a few ulp of ``angle``), but branch-free and
    vectorisable: the batched kernels' lane loops use it (the modulo is a libm
    ``fmod`` call per lane and a sign fix-up).
    """
    shifted = angle + math.pi
    return shifted - _TWO_PI * math.floor(shifted * _INV_TWO_PI) - math.pi


@compiled(inline="always")
def clamp(x: float, low: float, high: float) -> float:
    """``x`` limited to [low, high], branch-free (NaN stays NaN); ``sat(x, a) == clamp(x, -a, a)``.

    For the lane loops of the batched kernels: numba's ``min``/``max`` are small loops
    over their arguments, which keep the lane loop from being the innermost one.
    """
    y = low if x < low else x
    return high if y > high else y


@compiled
def sat(x: float, x_max: float) -> float:
    """Saturate ``x`` to [-x_max, x_max] (MSS ``sat``; ``x_max`` > 0)."""
    return min(max(x, -x_max), x_max)


@compiled
def sign(x: float) -> float:
    """MATLAB ``sign``: -1, 0 or 1."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@compiled(inline="always")
def all_finite(a) -> bool:
    """True when every entry of the 1-D array ``a`` is finite (a closed loop's divergence test)."""
    for j in range(a.shape[0]):
        if not math.isfinite(a[j]):
            return False
    return True


@compiled
def smtrx(a, out):
    """Skew-symmetric matrix S(a) with S(a) b = a x b, written into ``out`` (3x3)."""
    out[0, 0] = 0.0
    out[0, 1] = -a[2]
    out[0, 2] = a[1]
    out[1, 0] = a[2]
    out[1, 1] = 0.0
    out[1, 2] = -a[0]
    out[2, 0] = -a[1]
    out[2, 1] = a[0]
    out[2, 2] = 0.0


@compiled
def rzyx(phi, theta, psi, out):
    """Rotation matrix R_b^n (BODY to NED) for zyx Euler angles, into ``out`` (3x3)."""
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    cth = math.cos(theta)
    sth = math.sin(theta)
    cpsi = math.cos(psi)
    spsi = math.sin(psi)
    out[0, 0] = cpsi * cth
    out[0, 1] = -spsi * cphi + cpsi * sth * sphi
    out[0, 2] = spsi * sphi + cpsi * cphi * sth
    out[1, 0] = spsi * cth
    out[1, 1] = cpsi * cphi + sphi * sth * spsi
    out[1, 2] = -cpsi * sphi + sth * spsi * cphi
    out[2, 0] = -sth
    out[2, 1] = cth * sphi
    out[2, 2] = cth * cphi


@compiled
def tzyx(phi, theta, out):
    """Euler-angle attitude transformation T(phi, theta) (3x3), into ``out``.

    ``[phi_dot, theta_dot, psi_dot] = T @ [p, q, r]``; singular at theta = +-90 deg.
    """
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    cth = math.cos(theta)
    sth = math.sin(theta)
    out[0, 0] = 1.0
    out[0, 1] = sphi * sth / cth
    out[0, 2] = cphi * sth / cth
    out[1, 0] = 0.0
    out[1, 1] = cphi
    out[1, 2] = -sphi
    out[2, 0] = 0.0
    out[2, 1] = sphi / cth
    out[2, 2] = cphi / cth


@compiled
def rquat(q, out):
    """Rotation matrix R(q) (BODY to NED) of a unit quaternion, into ``out`` (3x3).

    MSS ``Rquat``: ``R = I + 2 eta S(eps) + 2 S(eps)^2`` (computed elementwise).
    """
    eta = q[0]
    e1 = q[1]
    e2 = q[2]
    e3 = q[3]
    out[0, 0] = 1.0 - 2.0 * (e2 * e2 + e3 * e3)
    out[0, 1] = 2.0 * (e1 * e2 - e3 * eta)
    out[0, 2] = 2.0 * (e1 * e3 + e2 * eta)
    out[1, 0] = 2.0 * (e1 * e2 + e3 * eta)
    out[1, 1] = 1.0 - 2.0 * (e1 * e1 + e3 * e3)
    out[1, 2] = 2.0 * (e2 * e3 - e1 * eta)
    out[2, 0] = 2.0 * (e1 * e3 - e2 * eta)
    out[2, 1] = 2.0 * (e2 * e3 + e1 * eta)
    out[2, 2] = 1.0 - 2.0 * (e1 * e1 + e2 * e2)


@compiled
def tquat(q, out):
    """Quaternion kinematics T(q) (4x3): ``q_dot = T(q) @ [p, q, r]``, into ``out``."""
    eta = q[0]
    e1 = q[1]
    e2 = q[2]
    e3 = q[3]
    out[0, 0] = -0.5 * e1
    out[0, 1] = -0.5 * e2
    out[0, 2] = -0.5 * e3
    out[1, 0] = 0.5 * eta
    out[1, 1] = -0.5 * e3
    out[1, 2] = 0.5 * e2
    out[2, 0] = 0.5 * e3
    out[2, 1] = 0.5 * eta
    out[2, 2] = -0.5 * e1
    out[3, 0] = -0.5 * e2
    out[3, 1] = 0.5 * e1
    out[3, 2] = 0.5 * eta


@compiled
def euler2q(phi, theta, psi, out):
    """Unit quaternion of zyx Euler angles (MSS ``euler2q``), into ``out`` (4,).

    As MSS, the result is divided by ``q'q`` (a no-op up to rounding).
    """
    cy = math.cos(psi * 0.5)
    sy = math.sin(psi * 0.5)
    cp = math.cos(theta * 0.5)
    sp = math.sin(theta * 0.5)
    cr = math.cos(phi * 0.5)
    sr = math.sin(phi * 0.5)
    out[0] = cy * cp * cr + sy * sp * sr
    out[1] = cy * cp * sr - sy * sp * cr
    out[2] = sy * cp * sr + cy * sp * cr
    out[3] = sy * cp * cr - cy * sp * sr
    qq = out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]
    for i in range(4):
        out[i] /= qq


@compiled
def q2euler(q):
    """Zyx Euler angles (phi, theta, psi) in (-pi, pi] of a quaternion (MSS ``q2euler``).

    The quaternion is normalised first, as MSS does.
    """
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    eta = q[0] / norm
    e1 = q[1] / norm
    e2 = q[2] / norm
    e3 = q[3] / norm
    r11 = 1.0 - 2.0 * (e2 * e2 + e3 * e3)
    r21 = 2.0 * (e1 * e2 + e3 * eta)
    r31 = 2.0 * (e1 * e3 - e2 * eta)
    r32 = 2.0 * (e2 * e3 + e1 * eta)
    r33 = 1.0 - 2.0 * (e1 * e1 + e2 * e2)
    if abs(r31) > 1.0:
        r31 = sign(r31)
    phi = math.atan2(r32, r33)
    theta = -math.asin(r31)
    psi = math.atan2(r21, r11)
    return phi, theta, psi
