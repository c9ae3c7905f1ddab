"""The one fixed-step integrator: the classic four-stage Runge-Kutta step (MSS ``rk4``).

MSS calls ``x = rk4(@model, h, x, u...)`` with the input held over the step.  A
compiled closed loop cannot take the model as a run-time argument and still be
cached by numba, so :func:`make_rk4_step` builds, once per model, a compiled
step bound to that model.  The model contract is MSS's ``xdot = f(x, u)``
written without allocation::

    f(x, u, params, xdot) -> None     # fills xdot (same shape as x)

``u`` and ``params`` are whatever the model needs (arrays, tuples, scalars).
"""

from __future__ import annotations

from collections.abc import Callable

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from .jit import compiled


def make_rk4_step(model: Callable) -> Callable:
    """Return a compiled ``rk4_step(x, u, params, h, work)`` bound to ``model``.

    ``x`` (n,) is advanced in place by one step of length ``h`` (s); ``work`` is a
    caller-owned (5, n) scratch array (k1..k4 and the stage state), so that a
    step allocates nothing.
    """

    @compiled
    def rk4_step(x, u, params, h, work):
        n = x.shape[0]
        k1 = work[0]
        k2 = work[1]
        k3 = work[2]
        k4 = work[3]
        stage = work[4]
        model(x, u, params, k1)
        for i in range(n):
            stage[i] = x[i] + 0.5 * h * k1[i]
        model(stage, u, params, k2)
        for i in range(n):
            stage[i] = x[i] + 0.5 * h * k2[i]
        model(stage, u, params, k3)
        for i in range(n):
            stage[i] = x[i] + h * k3[i]
        model(stage, u, params, k4)
        for i in range(n):
            x[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])

    return rk4_step


# ---- the same step on a state held in registers (the batched kernels' lanes) ----------------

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

    The register form of :func:`make_rk4_step` for the lanes of a batched kernel: the
    model is ``f(x, u, params) -> xdot`` with ``x`` and ``xdot`` float tuples of one
    length, so that a lane's state never leaves registers within the step.  Same
    stages and the same order of floating-point operations as :func:`make_rk4_step`.
    """

    @compiled(inline="always")
    def rk4(x, u, params, h):
        k1 = model(x, u, params)
        k2 = model(tuple_axpy(x, 0.5 * h, k1), u, params)
        k3 = model(tuple_axpy(x, 0.5 * h, k2), u, params)
        k4 = model(tuple_axpy(x, h, k3), u, params)
        return tuple_rk4_update(x, h / 6.0, k1, k2, k3, k4)

    return rk4
