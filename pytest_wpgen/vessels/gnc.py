"""Shared guidance-navigation-control helpers, compiled with numba.

Every function here is a pure function over scalars or small arrays, written
once and shared by every vessel (MSS ``ssa`` in lane form, ``sat``, ``sign``,
``euler2q``).  Arrays are written into caller-provided ``out`` arrays so that the
compiled closed loops never allocate per step.

Conventions (Fossen 2021): NED frame, metres, radians; Euler angles are the
zyx convention (roll ``phi``, pitch ``theta``, yaw ``psi``); a unit quaternion is
``q = [eta, eps1, eps2, eps3]`` with the scalar part first.
"""

from __future__ import annotations

import math

from .jit import compiled

_TWO_PI = 2.0 * math.pi
_INV_TWO_PI = 1.0 / _TWO_PI


@compiled(inline="always")
def ssa_lanes(angle: float) -> float:
    """Smallest signed angle (MSS ``ssa``, ``angle`` mapped to [-pi, pi), rad) written with ``floor``
    instead of MSS's float modulo.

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


