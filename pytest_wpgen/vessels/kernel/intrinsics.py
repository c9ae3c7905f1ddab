"""LLVM-level building blocks of the lockstep kernels, written as numba intrinsics.

Each one is code numba's own lowering cannot express well enough for LLVM to vectorise a
lane loop: a view of an array with compile-time trailing extents (:func:`fixed_shape`), a
per-lane helper inlined by LLVM with non-aliasing arrays (:func:`lane_function`), and the
two elementwise operations of an RK4 step on a state tuple held in registers
(:func:`tuple_axpy`, :func:`tuple_rk4_update`, in MSS's order of floating-point operations).
"""

from __future__ import annotations

from llvmlite import ir as llvm_ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["fixed_shape", "lane_function", "tuple_axpy", "tuple_rk4_update"]


@intrinsic
def fixed_shape(typingctx, array, shape):
    """A view of C-contiguous ``array`` whose trailing shape is the compile-time ``shape``.

    ``shape`` is a tuple of integer literals for every axis but the first (which stays
    the array's own): ``fixed_shape(carry, (N_CARRY, LANES))`` for a 2-D array — the first
    entry is then ignored (written as the array's first extent) — or ``(n_rows, LANES)``
    for a 3-D log ``(K, n_rows, LANES)``.  The view's extents and strides are constants
    in the compiled code, so LLVM sees two rows a constant distance apart (what it needs to
    vectorise the lane loop); numba's ``reshape`` passes them through a C helper instead.
    The caller guarantees that the array has that shape.
    """
    if not (isinstance(array, types.Array) and array.layout == "C" and isinstance(shape, types.BaseTuple)
            and len(shape) == array.ndim - 1 + (1 if array.ndim == 2 else 0)):
        return None
    literal = [getattr(t, "literal_value", None) for t in shape]
    if any(not isinstance(v, int) for v in literal):
        return None
    trailing = literal[-(array.ndim - 1):]

    def codegen(context, builder, signature, args):
        value = args[0]
        aryty = signature.args[0]
        source = context.make_array(aryty)(context, builder, value=value)
        view = context.make_array(aryty)(context, builder)
        intp = context.get_value_type(types.intp)
        first = cgutils.unpack_tuple(builder, source.shape, aryty.ndim)[0]
        extents = [first] + [intp(v) for v in trailing]
        itemsize = context.get_abi_sizeof(context.get_data_type(aryty.dtype))
        strides = []
        step = itemsize
        for v in reversed(trailing):
            strides.append(step)
            step *= v
        strides = [intp(step)] + [intp(s) for s in reversed(strides)]
        context.populate_array(view, data=source.data, shape=extents, strides=strides, itemsize=source.itemsize,
                               meminfo=source.meminfo, parent=source.parent)
        result = view._getvalue()
        context.nrt.incref(builder, aryty, result)
        return result

    return array(array, shape), codegen


@intrinsic
def lane_function(typingctx):
    """Declare the compiled function that calls this inlined by LLVM into its caller (returns nothing):
    a per-lane helper of a step, or a step into the lockstep loop (:mod:`.lockstep`).

    It becomes LLVM ``alwaysinline``, and its array arguments ``noalias`` (the caller
    promises that no two of them overlap — true of the separate carry, log, noise and
    waypoint arrays of a kernel).  Why: numba's own ``inline="always"`` splices a helper
    in at its IR level, where passing an array adds reference-count updates (atomic
    instructions) inside the lane loop, and LLVM would need run-time overlap checks
    between every pair of arrays; both stop it from vectorising the lane loop.  Compiled
    as a function and inlined by LLVM, a call passes its arrays as borrowed references,
    and the ``noalias`` promise survives the inlining.  A step inlined into the loop also
    stops receiving its flattened parameter records anew at every step.
    """

    def codegen(context, builder, signature, args):
        function = builder.function
        function.attributes.add("alwaysinline")
        for argument in context.call_conv.get_arguments(function):
            if isinstance(argument.type, llvm_ir.PointerType):
                argument.add_attribute("noalias")
        return context.get_dummy_value()

    return types.none(), codegen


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
