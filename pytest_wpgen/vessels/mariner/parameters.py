"""The Mariner's hydrodynamic derivatives (MSS ``mariner.m``; Chislett & Strom-Tejsen 1965)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..base import record_type

__all__ = ["MarinerParameters", "ParameterRecord"]

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class MarinerParameters:
    """Non-dimensional hydrodynamic derivatives of the Mariner (``mariner.m``; prime system).

    Forces are made dimensional with ``U^2 / L`` (and moments ``U^2 / L^2``), where
    ``U = sqrt((U0 + u)^2 + v^2)``.  Rudder limits in rad and rad/s.
    """

    L: float = 160.93           # length between perpendiculars (m)
    U0: float = 7.7175          # nominal speed (m/s), 15 knots
    delta_max: float = 40.0 * _DEG    # rudder angle limit (rad)
    ddelta_max: float = 5.0 * _DEG    # rudder rate limit (rad/s)
    m: float = 798e-5
    Iz: float = 39.2e-5
    xG: float = -0.023
    Xudot: float = -42e-5
    Yvdot: float = -748e-5
    Nvdot: float = 4.646e-5
    Xu: float = -184e-5
    Yrdot: float = -9.354e-5
    Nrdot: float = -43.8e-5
    Xuu: float = -110e-5
    Yv: float = -1160e-5
    Nv: float = -264e-5
    Xuuu: float = -215e-5
    Yr: float = -499e-5
    Nr: float = -166e-5
    Xvv: float = -899e-5
    Yvvv: float = -8078e-5
    Nvvv: float = 1636e-5
    Xrr: float = 18e-5
    Yvvr: float = 15356e-5
    Nvvr: float = -5483e-5
    Xdd: float = -95e-5
    Yvu: float = -1160e-5
    Nvu: float = -264e-5
    Xudd: float = -190e-5
    Yru: float = -499e-5
    Nru: float = -166e-5
    Xrv: float = 798e-5
    Yd: float = 278e-5
    Nd: float = -139e-5
    Xvd: float = 93e-5
    Yddd: float = -90e-5
    Nddd: float = 45e-5
    Xuvd: float = 93e-5
    Yud: float = 556e-5
    Nud: float = -278e-5
    Yuud: float = 278e-5
    Nuud: float = -139e-5
    Yvdd: float = -4e-5
    Nvdd: float = 13e-5
    Yvvd: float = 1190e-5
    Nvvd: float = -489e-5
    Y0: float = -4e-5
    N0: float = 3e-5
    Y0u: float = -8e-5
    N0u: float = 6e-5
    Y0uu: float = -4e-5
    N0uu: float = 3e-5


#: the parameters as the compiled model reads them
ParameterRecord = record_type(MarinerParameters, "ParameterRecord")
