"""The ocean current of SIMnpsauv: its parameters and one random-walk step (m/s, rad)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..gnc.saturation import sat
from ..kernel.jit import compiled

__all__ = ["NPSAUVCurrent", "current_random_walk"]

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class NPSAUVCurrent:
    """Ocean current of SIMnpsauv: speed ``V_c`` (m/s) from ``beta_c`` (rad), heave ``w_c`` (m/s).

    With noise on, each step takes MSS's random-walk steps
    ``beta_c = sat(beta_c + sigma_beta h n1, beta_max)``,
    ``V_c = sat(V_c + sigma_v h n2, v_max)``, ``w_c = sat(w_c + sigma_w h n3, w_max)``
    with standard normal ``n1, n2, n3``; without noise the current is constant.
    """

    V_c: float = 0.3
    beta_c: float = 20.0 * _DEG
    w_c: float = 0.1
    sigma_beta: float = 0.01
    sigma_v: float = 0.05
    sigma_w: float = 0.01
    beta_max: float = 100.0 * _DEG
    v_max: float = 1.0
    w_max: float = 0.2


@compiled(inline="always")
def current_random_walk(v_c, beta_c, w_c, c, h, n_beta, n_v, n_w):
    """One MSS random-walk step of the current ``(V_c, beta_c, w_c)`` from 3 standard normal draws."""
    beta_c = sat(beta_c + c.sigma_beta * h * n_beta, c.beta_max)
    v_c = sat(v_c + c.sigma_v * h * n_v, c.v_max)
    w_c = sat(w_c + c.sigma_w * h * n_w, c.w_max)
    return v_c, beta_c, w_c
