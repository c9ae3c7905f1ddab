"""Saturation and sign (MSS ``sat``, MATLAB ``sign``), compiled for the closed loops.

``sat`` is the form of the saturations of MSS's scripts (``min(max(x, -x_max), x_max)``);
``clamp`` is a branch-free select for the lane loops of the batched kernels.
"""

from __future__ import annotations

from ..kernel.jit import compiled


@compiled(inline="always")
def clamp(x: float, low: float, high: float) -> float:
    """``x`` limited to [low, high], branch-free (NaN stays NaN); ``sat(x, a) == clamp(x, -a, a)``.

    For the lane loops of the batched kernels: numba's ``min``/``max`` are small loops
    over their arguments, which keep the lane loop from being the innermost one.
    """
    y = low if x < low else x
    return high if y > high else y


@compiled(inline="always")
def sat(x: float, x_max: float) -> float:
    """Saturate ``x`` to [-x_max, x_max] (MSS ``sat``; ``x_max`` > 0), inlined into its caller."""
    return min(max(x, -x_max), x_max)


@compiled
def sign(x: float) -> float:
    """MATLAB ``sign``: -1, 0 or 1."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


