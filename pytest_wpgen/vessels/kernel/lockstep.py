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
re-views its arrays with that constant shape (:func:`.intrinsics.fixed_shape`, a view);
the lane loop runs over ``n_lanes <= L``.

The step contract::

    step(i, noise_row, n_lanes, carry, log, args) -> None

runs step ``i`` for every lane ``b in range(n_lanes)`` (the innermost loop, so
that LLVM vectorises it; ``n_lanes`` here is the batch rounded up to whole vectors, at most
the capacity); ``noise_row`` is ``i`` when the measurement noise is on and 0
otherwise (the noise array is then one row of zeros, so the step needs no branch);
``args`` is a tuple of whatever else the vessel needs.  It must be compiled with
``jit.compiled`` (cached; not inlined by numba) and call :func:`.intrinsics.lane_function`
first, so that LLVM inlines it into the loop.  Why: numba passes a tuple argument as its
flattened fields, and a vessel's ``args`` hold its parameter records (the NPS AUV's about
250 numbers); a step called as a function receives them all again at every step, while
inlined it has them once per call of the loop, its lane-uniform constants hoisted out of the
time loop (the NPS AUV's ``simulate()`` took about 16 % less time, benchmarks/README.md).

Every vessel uses this one contract.  Its step's lane loop vectorises when the loop body has
no branch around a memory access (a branch on a lane-uniform flag included: the NPS AUV
computes its current's random walk in every lane and selects it, rather than reading its
noise under ``if has_noise``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from types import FunctionType

from ..adaptation import HOOK_STOP, RAN, step_status
from .jit import closure_values, compiled, kernel_name
from .vecmath import vector_width

__all__ = ["RUNNING", "MAX_LANES", "LANE_CAPACITIES", "lane_capacity", "make_closed_loop"]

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


def make_closed_loop(step: Callable, n_state: int, row_k: int) -> Callable:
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
    """
    return _bound_copy(_closed_loop_template, "closed_loop", step, _STEP=step, _N_STATE=int(n_state),
                       _ROW_K=int(row_k))


def _bound_copy(template: FunctionType, kind: str, step: Callable, **constants) -> Callable:
    """A compiled copy of the loop ``template`` with ``constants`` bound as its globals.

    Globals, not closure variables: numba keys a cached closure by its pickled closure values,
    and a compiled ``step`` pickles with a random per-process identity, so the loop would
    compile again in every process, every worker of a pool included.  The copy is named by
    :func:`.jit.kernel_name` after ``kind``, the vessel module of ``step`` and ``step``'s closure
    values (``closed_loop__mariner_step__16_True_5__<tag>`` for a step of capacity 16 writing
    the lean log): its name in numba's cache, which two different steps never share.
    """
    owner = re.sub(r"[^A-Za-z0-9_]", "_", step.py_func.__module__.split(".vessels.", 1)[-1])
    name = kernel_name(f"{kind}__{owner}", closure_values(step.py_func))
    function = FunctionType(template.__code__, dict(template.__globals__, **constants), name)
    function.__qualname__ = name
    function.__doc__ = f"The {kind.replace('_', ' ')} of {owner} (:func:`make_{kind}`)."
    return compiled(function)


# The skeleton itself.  ``make_closed_loop`` binds its three names ``_STEP``, ``_N_STATE``
# and ``_ROW_K`` as globals of a named copy of it (:func:`_bound_copy`).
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
