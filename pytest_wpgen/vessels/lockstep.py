"""The one closed-loop skeleton: B waypoint plans stepped in lockstep, one lane each.

A vessel module supplies its *step* — one sample period of its closed loop (measure,
guide, command, log, integrate) for every lane — and :func:`make_closed_loop` wraps it
in everything that is the same for every vessel: the time loop, the per-lane stopping
rules (last waypoint active, non-finite state), the batch ending when no lane runs,
the supervisory hook of an adaptation callback, and resuming.

Data layout (structure of arrays; ``b`` is the lane, always the last index; the arrays
have room for ``L`` lanes, the kernel's *lane capacity*, of which the first ``n_lanes``
are used):

* ``carry`` (n_carry, L) float64 — the carried state, and the only one: the kernel reads
  and writes it in place, so stopping after any step and calling again resumes bit for
  bit.  Rows ``0 .. n_state - 1`` are the vessel state (checked for finiteness), row
  ``row_k`` the active waypoint index ``k`` (as a float); the vessel module documents
  the other rows (observers, integrators, estimator, cached leg geometry).
* ``log`` (K, n_rows, L) float64 — the full or the lean log (:mod:`.logs`), written by
  the step; ``legs`` (K, L) int16 — ``k`` used for each sample's command, written here.
* ``n_wpt`` (L,) int64 — waypoints of each lane's plan.
* ``status`` (L,) int64 — :data:`RUNNING`, or why the lane stopped (``adaptation.RAN``,
  ``LAST_WAYPOINT``, ``DIVERGED``, ``HOOK_STOP``); ``rows`` (B,) int64 — its samples;
  ``k_end`` (L,) int64 — its active waypoint index after its last step.

A lane that stopped keeps being computed with the others (cheaper than branching on
it); its log beyond its ``rows`` is never read, and its column of ``carry`` then holds
no meaningful state.  Lanes never read each other's data, so a lane's result does not
depend on its neighbours (and with :mod:`.vecmath` is bit-identical in any lane).

Why a fixed lane capacity: LLVM vectorises the lane loop only when it can prove that the
lanes do not depend on each other, i.e. that two rows of ``carry`` (or of one sample of
the log) are a *constant* distance apart.  So each kernel is compiled for one capacity
``L`` (a closure constant of the vessel's step, see :func:`lane_capacity`), and the step
re-views its arrays with that constant shape (:func:`fixed_shape`, a view);
the lane loop runs over ``n_lanes <= L``.

The step contract::

    step(i, noise_row, n_lanes, carry, log, args) -> None

runs step ``i`` for every lane ``b in range(n_lanes)`` (the innermost loop, so
that LLVM vectorises it; ``n_lanes`` here is the batch rounded up to whole vectors, at most
the capacity); ``noise_row`` is ``i`` when the measurement noise is on and 0
otherwise (the noise array is then one row of zeros, so the step needs no branch);
``args`` is a tuple of whatever else the vessel needs.  It must be compiled with
``jit.compiled`` (cached; not inlined).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from types import FunctionType

from llvmlite import ir as llvm_ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from .adaptation import HOOK_STOP, RAN, step_status
from .jit import compiled, source_tag
from .vecmath import vector_width

__all__ = ["RUNNING", "MAX_LANES", "LANE_CAPACITIES", "lane_capacity", "make_closed_loop", "fixed_shape", "lane_function"]

#: ``status`` of a lane still running (or that ran to ``stop``)
RUNNING = -1

#: lanes per vector on this CPU (:mod:`.vecmath`); capacities below it would not vectorise
_WIDTH = vector_width()

#: the lane capacities kernels are compiled for (one compile each, on first use): 1 (a
#: single run) and multiples of the vector width; a larger batch runs in chunks of :data:`MAX_LANES`
LANE_CAPACITIES = (1,) + tuple(c for c in (2, 4, 8, 16, 32, 64) if c >= _WIDTH)
MAX_LANES = LANE_CAPACITIES[-1]


def lane_capacity(n_lanes: int) -> int:
    """The smallest lane capacity that holds ``n_lanes`` (1 .. :data:`MAX_LANES`) lanes."""
    for capacity in LANE_CAPACITIES:
        if n_lanes <= capacity:
            return capacity
    raise ValueError(f"a lockstep kernel holds at most {MAX_LANES} lanes; got {n_lanes}")


def make_closed_loop(step: Callable, n_state: int, row_k: int, key: str | None = None) -> Callable:
    """The compiled lockstep closed loop around a vessel's ``step`` (see the module docstring).

    Returns ``closed_loop(start, stop, period, hook, n_lanes, carry, log, legs, n_wpt,
    stop_at_last_waypoint, has_noise, status, rows, k_end, args) -> None``, which runs steps
    ``start .. stop - 1`` of every lane whose ``status`` is :data:`RUNNING`.  After each
    step a lane stops when its state is not finite (``DIVERGED``) or, with
    ``stop_at_last_waypoint``, when its last waypoint became active (``LAST_WAYPOINT``);
    ``rows[b]`` is then its number of samples and ``k_end[b]`` its waypoint index.  Every
    ``period`` steps (0: never; used with B = 1) ``hook(steps done)`` is called; a non-zero
    answer stops the running lanes with ``HOOK_STOP``.  Lanes still running at ``stop`` keep :data:`RUNNING` with
    ``rows = stop``: call again from ``start = stop`` to go on.

    ``key`` names this loop among those of the vessel module: it is its name in numba's
    cache, so two different steps must never share one.  By default it is made of the
    step's closure values (``True_16`` for a ``_make_step(lean=True, lanes=16)``), which is
    what tells the steps of one factory apart.
    """
    if key is None:
        cells = (cell.cell_contents for cell in (step.py_func.__closure__ or ()))
        key = "_".join(str(value) for value in cells if isinstance(value, (bool, int, str))) or "step"
    key = re.sub(r"[^A-Za-z0-9_]", "_", key)

    name = f"closed_loop__{step.py_func.__module__.rsplit('.', 1)[-1]}__{key}__{source_tag()}"
    namespace = dict(_closed_loop_template.__globals__, _STEP=step, _N_STATE=int(n_state), _ROW_K=int(row_k))
    function = FunctionType(_closed_loop_template.__code__, namespace, name)
    function.__qualname__ = name
    function.__doc__ = make_closed_loop.__doc__
    return compiled(function)


# The skeleton itself.  ``make_closed_loop`` binds its three names ``_STEP``, ``_N_STATE``
# and ``_ROW_K`` as *globals* of a copy of it (not as closure variables: numba keys a
# cached closure by its pickled closure values, and a compiled ``step`` pickles with a
# random per-process identity, so the loop would compile again in every process, every
# worker of a pool included).  Each copy has its own name, hence its own cache entry.
_STEP = _N_STATE = _ROW_K = None


def _closed_loop_template(start, stop, period, hook, n_lanes, carry, log, legs, n_wpt, stop_at_last_waypoint,
                          has_noise, status, rows, k_end, args):
    next_hook = (start // period + 1) * period if period > 0 else -1
    # whole vectors: the spare lanes of the last one are computed too (they hold a valid
    # plan and are never read), so that no lane runs the slower scalar remainder loop
    n_compute = min(carry.shape[1], (n_lanes + _WIDTH - 1) // _WIDTH * _WIDTH)
    running = 0
    for b in range(n_lanes):
        if status[b] == RUNNING:
            running += 1
    if running == 0:
        return
    for i in range(start, stop):
        for b in range(n_lanes):
            legs[i, b] = int(carry[_ROW_K, b])
        _STEP(i, i if has_noise else 0, n_compute, carry, log, args)
        # Does a running lane stop after this step?  One branch-free pass over the lanes
        # (x * 0 is NaN exactly when x is inf or NaN); the lanes are looked at one by one
        # only on the rare steps where one does.
        stopping = False
        for b in range(n_lanes):
            not_finite = 0.0
            for j in range(_N_STATE):
                not_finite += carry[j, b] * 0.0
            at_last = int(carry[_ROW_K, b]) == n_wpt[b] - 1
            stopping |= (status[b] == RUNNING) & ((not_finite != not_finite) | (stop_at_last_waypoint & at_last))
        if stopping:
            for b in range(n_lanes):
                if status[b] == RUNNING:
                    finite = True
                    for j in range(_N_STATE):
                        finite = finite and math.isfinite(carry[j, b])
                    k = int(carry[_ROW_K, b])
                    why = step_status(finite, k, n_wpt[b], stop_at_last_waypoint)
                    if why != RAN:
                        running -= 1
                        status[b] = why
                        rows[b] = i + 1
                        k_end[b] = k
            if running == 0:
                return
        if i + 1 == next_hook:
            next_hook += period
            if i + 1 < stop and hook(i + 1) != 0:
                for b in range(n_lanes):
                    if status[b] == RUNNING:
                        status[b] = HOOK_STOP
                        rows[b] = i + 1
                        k_end[b] = int(carry[_ROW_K, b])
                return
    for b in range(n_lanes):
        if status[b] == RUNNING:
            rows[b] = stop
            k_end[b] = int(carry[_ROW_K, b])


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
    """Declare the compiled function that calls this a per-lane helper of a step (returns nothing).

    It becomes LLVM ``alwaysinline``, and its array arguments ``noalias`` (the caller
    promises that no two of them overlap — true of the separate carry, log, noise and
    waypoint arrays of a kernel).  Why: numba's own ``inline="always"`` splices a helper
    in at its IR level, where passing an array adds reference-count updates (atomic
    instructions) inside the lane loop, and LLVM would need run-time overlap checks
    between every pair of arrays; both stop it from vectorising the lane loop.  Compiled
    as a function and inlined by LLVM, a call passes its arrays as borrowed references,
    and the ``noalias`` promise survives the inlining.
    """

    def codegen(context, builder, signature, args):
        function = builder.function
        function.attributes.add("alwaysinline")
        for argument in context.call_conv.get_arguments(function):
            if isinstance(argument.type, llvm_ir.PointerType):
                argument.add_attribute("noalias")
        return context.get_dummy_value()

    return types.none(), codegen
