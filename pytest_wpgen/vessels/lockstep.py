"""The one closed-loop skeleton: B waypoint plans stepped in lockstep, one lane each.

A vessel module supplies its *step* — one sample period of its closed loop (measure,
guide, command, log, integrate) for every lane — and :func:`make_closed_loop` wraps it
in everything that is the same for every vessel: the time loop, the per-lane stopping
rules (last waypoint active, non-finite state), the batch ending when no lane runs,
the supervisory hook of an adaptation callback, and resuming.

Data layout (structure of arrays; ``b`` is the lane, always the last index):

* ``carry`` (n_carry, B) float64 — the carried state, and the only one: the kernel reads
  and writes it in place, so stopping after any step and calling again resumes bit for
  bit.  Rows ``0 .. n_state - 1`` are the vessel state (checked for finiteness), row
  ``row_k`` the active waypoint index ``k`` (as a float); the vessel module documents
  the other rows (observers, integrators, estimator, cached leg geometry).
* ``log`` (n_rows, K, B) float64 — the full or the lean log (:mod:`.logs`), written by
  the step; ``legs`` (K, B) int16 — ``k`` used for each sample's command, written here.
* ``n_wpt`` (B,) int64 — waypoints of each lane's plan.
* ``status`` (B,) int64 — :data:`RUNNING`, or why the lane stopped (``adaptation.RAN``,
  ``LAST_WAYPOINT``, ``DIVERGED``, ``HOOK_STOP``); ``rows`` (B,) int64 — its samples;
  ``k_end`` (B,) int64 — its active waypoint index after its last step.

A lane that stopped keeps being computed with the others (cheaper than branching on
it); its log beyond its ``rows`` is never read, and its column of ``carry`` then holds
no meaningful state.  Lanes never read each other's data, so a lane's result does not
depend on its neighbours (and with :mod:`.vecmath` is bit-identical in any lane).

The step contract::

    step(i, noise_row, carry, log, args) -> None

runs step ``i`` for every lane ``b in range(carry.shape[1])`` (the innermost loop, so
that LLVM vectorises it); ``noise_row`` is ``i`` when the measurement noise is on and 0
otherwise (the noise array is then one row of zeros, so the step needs no branch);
``args`` is a tuple of whatever else the vessel needs.  It must be compiled with
``jit.compiled`` (cached; not inlined).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from .adaptation import HOOK_STOP, RAN, step_status
from .jit import compiled

__all__ = ["RUNNING", "make_closed_loop"]

#: ``status`` of a lane still running (or that ran to ``stop``)
RUNNING = -1


def make_closed_loop(step: Callable, n_state: int, row_k: int) -> Callable:
    """The compiled lockstep closed loop around a vessel's ``step`` (see the module docstring).

    Returns ``closed_loop(start, stop, period, hook, carry, log, legs, n_wpt,
    stop_at_last_waypoint, has_noise, status, rows, k_end, args) -> None``, which runs steps
    ``start .. stop - 1`` of every lane whose ``status`` is :data:`RUNNING`.  After each
    step a lane stops when its state is not finite (``DIVERGED``) or, with
    ``stop_at_last_waypoint``, when its last waypoint became active (``LAST_WAYPOINT``);
    ``rows[b]`` is then its number of samples and ``k_end[b]`` its waypoint index.  Every ``period`` steps (0: never; used
    with B = 1) ``hook(steps done)`` is called; a non-zero answer stops the running lanes
    with ``HOOK_STOP``.  Lanes still running at ``stop`` keep :data:`RUNNING` with
    ``rows = stop``: call again from ``start = stop`` to go on.
    """

    @compiled
    def closed_loop(start, stop, period, hook, carry, log, legs, n_wpt, stop_at_last_waypoint, has_noise,
                    status, rows, k_end, args):
        n_lanes = carry.shape[1]
        next_hook = (start // period + 1) * period if period > 0 else -1
        for i in range(start, stop):
            for b in range(n_lanes):
                legs[i, b] = int(carry[row_k, b])
            step(i, i if has_noise else 0, carry, log, args)
            running = 0
            for b in range(n_lanes):
                if status[b] == RUNNING:
                    finite = True
                    for j in range(n_state):
                        finite = finite and math.isfinite(carry[j, b])
                    k = int(carry[row_k, b])
                    why = step_status(finite, k, n_wpt[b], stop_at_last_waypoint)
                    if why == RAN:
                        running += 1
                    else:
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
                            k_end[b] = int(carry[row_k, b])
                    return
        for b in range(n_lanes):
            if status[b] == RUNNING:
                rows[b] = stop
                k_end[b] = int(carry[row_k, b])

    return closed_loop
