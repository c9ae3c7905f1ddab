"""The smallest signed angle (MSS ``ssa``) in the branch-free form of the lane loops (rad)."""

from __future__ import annotations

import math

from ..kernel.jit import compiled

__all__ = ["ssa_lanes"]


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
