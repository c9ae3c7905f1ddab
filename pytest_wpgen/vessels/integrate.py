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

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from .jit import compiled


def _check_state_tuple(x, *others):
    if not (isinstance(x, types.UniTuple) and isinstance(x.dtype, types.Float)):
        return False
    return all(o == x for o in others)


@intrinsic
def tuple_axpy(typingctx, x, a, y):
    """``x + a * y`` elementwise for two equal float tuples (``a`` a float): one RK4 stage."""
    if not (_check_state_tuple(x, y) and isinstance(a, (types.Float, types.Integer))):
        return None

    def codegen(context, builder, signature, args):
        tx, ta, ty = signature.args
        vx, va, vy = args
        va = context.cast(builder, va, ta, tx.dtype)
        out = cgutils.get_null_value(context.get_value_type(tx))
        for j in range(tx.count):
            term = builder.fmul(va, builder.extract_value(vy, j))
            out = builder.insert_value(out, builder.fadd(builder.extract_value(vx, j), term), j)
        return out

    return x(x, a, y), codegen


@intrinsic
def tuple_rk4_update(typingctx, x, c, k1, k2, k3, k4):
    """``x + c * (k1 + 2 k2 + 2 k3 + k4)`` elementwise (``c = h / 6``), in that order of operations."""
    if not (_check_state_tuple(x, k1, k2, k3, k4) and isinstance(c, (types.Float, types.Integer))):
        return None

    def codegen(context, builder, signature, args):
        tx = signature.args[0]
        vx, vc, v1, v2, v3, v4 = args
        vc = context.cast(builder, vc, signature.args[1], tx.dtype)
        two = context.get_constant(tx.dtype, 2.0)
        out = cgutils.get_null_value(context.get_value_type(tx))
        for j in range(tx.count):
            s = builder.fadd(builder.extract_value(v1, j), builder.fmul(two, builder.extract_value(v2, j)))
            s = builder.fadd(s, builder.fmul(two, builder.extract_value(v3, j)))
            s = builder.fadd(s, builder.extract_value(v4, j))
            out = builder.insert_value(out, builder.fadd(builder.extract_value(vx, j), builder.fmul(vc, s)), j)
        return out

    return x(x, c, k1, k2, k3, k4), codegen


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
