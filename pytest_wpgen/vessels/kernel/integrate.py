"""The one fixed-step integrator: the classic four-stage Runge-Kutta step (MSS ``rk4``).

MSS calls ``x = rk4(@model, h, x, u...)`` with the input held over the step.  A
compiled closed loop cannot take the model as a run-time argument and still be
cached by numba, so :func:`make_rk4_tuple_step` builds, once per model, a compiled
step bound to that model.  The model contract is MSS's ``xdot = f(x, u)`` on a state
held in registers (a float tuple, one lane of a batched kernel)::

    f(x, u, params) -> xdot           # xdot a tuple of the length of x

``u`` and ``params`` are whatever the model needs (tuples, records, scalars).
"""

from __future__ import annotations

from collections.abc import Callable

from .intrinsics import tuple_axpy, tuple_rk4_update
from .jit import compiled

__all__ = ["make_rk4_tuple_step"]


def make_rk4_tuple_step(model: Callable) -> Callable:
    """Return a compiled ``rk4(x, u, params, h) -> x_next`` over a state *tuple*, bound to ``model``.

    For the lanes of a batched kernel: the model is ``f(x, u, params) -> xdot`` with ``x``
    and ``xdot`` float tuples of one length, so that a lane's state never leaves registers
    within the step.  MSS's stages, in MSS's order of floating-point operations:
    ``x + h/6 (k1 + 2 k2 + 2 k3 + k4)`` with the input held over the step, ``h`` in s.
    """

    @compiled(inline="always")
    def rk4(x, u, params, h):
        k1 = model(x, u, params)
        k2 = model(tuple_axpy(x, 0.5 * h, k1), u, params)
        k3 = model(tuple_axpy(x, 0.5 * h, k2), u, params)
        k4 = model(tuple_axpy(x, h, k3), u, params)
        return tuple_rk4_update(x, h / 6.0, k1, k2, k3, k4)

    return rk4
