"""The LOS observer (MSS ``LOSobserver``, Fossen 2021 ch. 12) in lane form, and its filter pole.

The observer filters a LOS angle command (rad) and estimates its rate (rad/s); the "rate" is
the difference between the angle and a low-pass-filtered copy of it with time constant
``T_f = 1 / (K_f + 2 sqrt(K_f) + 1)`` (s).  The pole ``phi = exp(-h / T_f)`` is the same for
every lane of a run: :func:`observer_decay` computes it once, in Python.
"""

from __future__ import annotations

import math

from ..kernel.jit import compiled
from .angles import ssa_lanes

__all__ = ["los_observer_lanes", "observer_decay"]


@compiled(inline="always")
def los_observer_lanes(angle, rate, command, h, k_f, phi):
    """One step of ``h`` s of the LOS observer towards ``command`` (rad), gain ``k_f``, pole ``phi``
    (:func:`observer_decay`): the updated ``(angle, rate)`` (rad, rad/s)."""
    xi = angle - rate
    angle_next = angle + h * (rate + k_f * ssa_lanes(command - angle))
    xi = phi * xi + (1.0 - phi) * angle
    return angle_next, angle_next - xi


def observer_decay(h: float, k_f: float) -> float:
    """``phi = exp(-h / T_f)``, ``T_f = 1 / (K_f + 2 sqrt(K_f) + 1)``: the LOS observer's filter pole."""
    return math.exp(-h / (1.0 / (k_f + 2.0 * math.sqrt(k_f) + 1.0)))
