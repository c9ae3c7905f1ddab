"""Attitude kinematics: zyx Euler angles and unit quaternions (MSS ``euler2q``, ``q2euler``,
the exact quaternion step of the AUV scripts).

Conventions (Fossen 2021): BODY to NED; Euler angles roll ``phi``, pitch ``theta``, yaw ``psi``
(rad, zyx); a unit quaternion ``q = [eta, eps1, eps2, eps3]`` with the scalar part first;
angular velocity ``w = [p, q, r]`` (rad/s, BODY); sample time ``h`` (s).
"""

from __future__ import annotations

import math

from ..kernel import vecmath as vm
from ..kernel.jit import compiled

__all__ = ["euler2q", "quaternion_update", "euler_of_quaternion"]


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




@compiled(inline="always")
def quaternion_update(eta, e1, e2, e3, w0, w1, w2, h):
    """``expm(h Tquat(omega)) q`` normalised, on scalars (the MSS step).

    ``Omega = Tquat(omega) = 0.5 [[0, -w'], [w, -S(w)]]`` satisfies ``Omega^2 = -(|w|/2)^2 I``, so with
    ``th = |w| h / 2``: ``expm(h Omega) = cos(th) I + sin(th) / (|w|/2) Omega`` (exact); ``w = [p, q, r]``
    (rad/s), ``h`` (s).
    """
    w_norm = vm.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    th = 0.5 * w_norm * h
    c = vm.cos(th)
    s_rotating = vm.sin(th) / w_norm          # sin(th) / (|w|/2) times the 0.5 of Omega
    s = s_rotating if th > 1e-8 else 0.5 * h * (1.0 - th * th / 6.0)
    # 2 Omega q = [-w.eps ; eta w - w x eps]
    q0 = c * eta + s * (-w0 * e1 - w1 * e2 - w2 * e3)
    q1 = c * e1 + s * (eta * w0 - (w1 * e3 - w2 * e2))
    q2 = c * e2 + s * (eta * w1 - (w2 * e1 - w0 * e3))
    q3 = c * e3 + s * (eta * w2 - (w0 * e2 - w1 * e1))
    norm = vm.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    return q0 / norm, q1 / norm, q2 / norm, q3 / norm


@compiled(inline="always")
def euler_of_quaternion(eta, e1, e2, e3):
    """Zyx Euler angles (phi, theta, psi) of a quaternion, normalised first (MSS ``q2euler``)."""
    norm = vm.sqrt(eta * eta + e1 * e1 + e2 * e2 + e3 * e3)
    eta = eta / norm
    e1 = e1 / norm
    e2 = e2 / norm
    e3 = e3 / norm
    r31 = min(max(2.0 * (e1 * e3 - e2 * eta), -1.0), 1.0)       # |R31| > 1 by rounding: sign(R31)
    return (vm.atan2(2.0 * (e2 * e3 + e1 * eta), 1.0 - 2.0 * (e1 * e1 + e2 * e2)), -vm.asin(r31),
            vm.atan2(2.0 * (e1 * e2 + e3 * eta), 1.0 - 2.0 * (e2 * e2 + e3 * e3)))
