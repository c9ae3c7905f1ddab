"""The ocean current of SIMremus100 mode 4: its schedule and one step of it (m/s, rad, s)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..base import record_type
from ..kernel.jit import compiled

__all__ = ["Remus100Current", "CurrentRecord", "ocean_current"]

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class Remus100Current:
    """The ocean current of SIMremus100 mode 4 (speed in m/s, directions in rad, times in s).

    ``V_c = v_c0`` until ``t_speed``, then ``V_c -> v_c_final`` with bandwidth
    ``w_speed``; ``beta_Vc = beta_c0`` until ``t_direction``, then ``-> beta_c_final``
    with ``w_direction`` (first-order, ``x = exp(-h w) x + (1 - exp(-h w)) x_final``).
    ``w_c`` is a constant heave current in BODY (MSS uses it directly as such).
    """

    v_c0: float = 0.5
    t_speed: float = 800.0
    v_c_final: float = 0.65
    w_speed: float = 0.05
    beta_c0: float = 150.0 * _DEG
    t_direction: float = 500.0
    beta_c_final: float = 160.0 * _DEG
    w_direction: float = 0.1
    w_c: float = 0.1


CurrentRecord = record_type(Remus100Current, "CurrentRecord")

@compiled(inline="always")
def ocean_current(t, v_c, beta_c, cur, decay_speed, decay_direction):
    """The current speed (m/s) and direction (rad) of step time ``t`` (s), SIMremus100 mode 4.

    Constant until ``cur.t_speed`` / ``cur.t_direction``, then a first-order approach to
    the final values (``x -> decay x + (1 - decay) x_final``); ``decay_*`` are the
    precomputed ``exp(-h w)``.
    """
    v_c = decay_speed * v_c + (1.0 - decay_speed) * cur.v_c_final if t > cur.t_speed else cur.v_c0
    beta_c = (decay_direction * beta_c + (1.0 - decay_direction) * cur.beta_c_final if t > cur.t_direction
              else cur.beta_c0)
    return v_c, beta_c
