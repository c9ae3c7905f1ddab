"""The Mariner's equations of motion (MSS ``mariner.m``) on a state held in registers, and its RK4 step.

State ``x = (u, v, r, x_n, y_e, psi, delta)`` (7): surge and sway *perturbations* about the
nominal speed U0 (m/s), yaw rate (rad/s), North and East position (m, NED), yaw (rad, not
wrapped), actual rudder angle (rad, the model's internal sign, ``delta = -rudder``).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..base import record_type
from ..gnc.saturation import clamp
from ..kernel import vecmath as vm
from ..kernel.integrate import make_rk4_tuple_step
from ..kernel.jit import compiled
from .parameters import MarinerParameters

__all__ = ["MassTerms", "MassRecord", "mariner_derivatives", "rk4_step"]


@dataclass(frozen=True)
class MassTerms:
    """Inertia terms of ``mariner.m`` derived once from the parameters (reciprocals spare divisions)."""

    inv_L: float
    inv_m11: float
    m22: float
    m23: float
    m32: float
    m33: float
    inv_det: float

    @classmethod
    def of(cls, p: MarinerParameters) -> "MassTerms":
        m11 = p.m - p.Xudot
        m22 = p.m - p.Yvdot
        m23 = p.m * p.xG - p.Yrdot
        m32 = p.m * p.xG - p.Nvdot
        m33 = p.Iz - p.Nrdot
        return cls(1.0 / p.L, 1.0 / m11, m22, m23, m32, m33, 1.0 / (m22 * m33 - m23 * m32))


MassRecord = record_type(MassTerms, "MassRecord")


@compiled(inline="always")
def mariner_derivatives(x, delta_command, model):
    """State derivative of the Mariner (MSS ``mariner.m``): ``xdot`` as a 7-tuple.

    ``x`` is the state 7-tuple ``(u, v, r, x_n, y_e, psi, delta)`` (module docstring),
    ``model`` is ``(parameters, mass terms)``.  ``delta_command`` is the commanded
    rudder (rad); the model's internal command is its negative, saturated at
    ``delta_max``, and the rudder follows it with a 1 s time constant limited to
    ``ddelta_max`` (rad/s).  Non-dimensional states: ``u' = u/U``, ``v' = v/U``,
    ``r' = r L/U`` with ``U = sqrt((U0 + u)^2 + v^2)``.  Branch-free (the lane loops
    of the batched kernel vectorise it).
    """
    p, mass = model
    L = p.L
    U = vm.sqrt((p.U0 + x[0]) ** 2 + x[1] ** 2)
    inv_U = 1.0 / U
    u = x[0] * inv_U
    v = x[1] * inv_U
    r = x[2] * L * inv_U
    psi = x[5]
    delta = x[6]

    delta_c = clamp(-delta_command, -p.delta_max, p.delta_max)
    delta_dot = clamp(delta_c - delta, -p.ddelta_max, p.ddelta_max)

    X = (p.Xu * u + p.Xuu * u ** 2 + p.Xuuu * u ** 3 + p.Xvv * v ** 2 + p.Xrr * r ** 2
         + p.Xrv * r * v + p.Xdd * delta ** 2 + p.Xudd * u * delta ** 2 + p.Xvd * v * delta
         + p.Xuvd * u * v * delta)
    Y = (p.Yv * v + p.Yr * r + p.Yvvv * v ** 3 + p.Yvvr * v ** 2 * r + p.Yvu * v * u
         + p.Yru * r * u + p.Yd * delta + p.Yddd * delta ** 3 + p.Yud * u * delta
         + p.Yuud * u ** 2 * delta + p.Yvdd * v * delta ** 2 + p.Yvvd * v ** 2 * delta
         + (p.Y0 + p.Y0u * u + p.Y0uu * u ** 2))
    N = (p.Nv * v + p.Nr * r + p.Nvvv * v ** 3 + p.Nvvr * v ** 2 * r + p.Nvu * v * u
         + p.Nru * r * u + p.Nd * delta + p.Nddd * delta ** 3 + p.Nud * u * delta
         + p.Nuud * u ** 2 * delta + p.Nvdd * v * delta ** 2 + p.Nvvd * v ** 2 * delta
         + (p.N0 + p.N0u * u + p.N0uu * u ** 2))

    u2_over_l = U * U * mass.inv_L
    cpsi = vm.cos(psi)
    spsi = vm.sin(psi)
    return (X * u2_over_l * mass.inv_m11,
            -(-mass.m33 * Y + mass.m23 * N) * u2_over_l * mass.inv_det,
            (-mass.m32 * Y + mass.m22 * N) * u2_over_l * mass.inv_L * mass.inv_det,
            (cpsi * (p.U0 * inv_U + u) - spsi * v) * U,
            (spsi * (p.U0 * inv_U + u) + cpsi * v) * U,
            r * U * mass.inv_L,
            delta_dot)


rk4_step = make_rk4_tuple_step(mariner_derivatives)
