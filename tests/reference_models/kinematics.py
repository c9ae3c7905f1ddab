"""Rotations in MSS's matrix form (``Rzyx``), for the reference equations of motion.

Zyx Euler angles (roll ``phi``, pitch ``theta``, yaw ``psi``, rad); BODY to NED.
"""

from __future__ import annotations

import math

from pytest_wpgen.vessels.kernel import compiled


@compiled(cache=False)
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


