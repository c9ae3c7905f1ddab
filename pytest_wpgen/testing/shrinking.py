"""Minimal failing change: move a failing case's waypoints back toward the plan.

Given a waypoint set on which an oracle fails, :func:`shrink` looks for a set closer
to the plan on which it still fails.  Waypoint by waypoint it tries the plan's own
position first, then bisects on the interpolation factor ``a`` of
``plan_i + a (w_i - plan_i)`` (``a`` in [0, 1]) for the smallest ``a`` that still fails,
and repeats the sweep while it makes progress, within an evaluation budget.
Candidates that break the search space's constraints (spacing) are not evaluated.

Every accepted step moves one waypoint strictly closer to its planned position, so
the result is never farther from the plan than the case it started from.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..waypoints import Waypoints

__all__ = ["ShrinkResult", "shrink"]


@dataclass(frozen=True)
class ShrinkResult:
    """The smallest failing waypoint set found and how it was found."""

    waypoints: Waypoints
    dist: float               # fit_distWPs of the result (m)
    start_dist: float         # fit_distWPs of the case shrinking started from (m)
    evaluations: int          # oracle evaluations spent
    accepted_steps: int

    @property
    def improved(self) -> bool:
        return self.accepted_steps > 0


def shrink(waypoints, plan, still_fails: Callable[[Waypoints], bool], *, budget: int = 50,
           feasible: Callable[[Waypoints], bool] | None = None, bisection_steps: int = 5) -> ShrinkResult:
    """Shrink ``waypoints`` toward ``plan`` while ``still_fails`` holds.

    ``still_fails(w)`` evaluates the oracle on ``w`` (simulating it) and returns True
    when it fails; it is called at most ``budget`` times.  ``feasible(w)`` (default:
    always) filters candidates before any evaluation.
    """
    plan = Waypoints(plan)
    current = Waypoints(waypoints)
    if current.array.shape != plan.array.shape:
        raise ValueError(f"cannot shrink waypoints of shape {current.array.shape} toward a plan of shape "
                         f"{plan.array.shape}")
    if budget < 0:
        raise ValueError(f"the shrinking budget must be >= 0; got {budget}")
    feasible = feasible or (lambda w: True)
    start = current.distance_to(plan)
    spent = 0
    accepted = 0

    def fails(candidate: Waypoints) -> bool:
        nonlocal spent
        if spent >= budget or not feasible(candidate):
            return False
        spent += 1
        return bool(still_fails(candidate))

    def moved(base: Waypoints, i: int, a: float) -> Waypoints:
        point = plan.array[i] + a * (base.array[i] - plan.array[i])
        return base.with_points(i, point)

    progress = True
    while progress and spent < budget:
        progress = False
        for i in range(1, plan.n):
            if spent >= budget:
                break
            if np.array_equal(current.array[i], plan.array[i]):
                continue
            if fails(candidate := moved(current, i, 0.0)):
                current, accepted, progress = candidate, accepted + 1, True
                continue
            low, high = 0.0, 1.0            # fails at `high` (the current point), passes at `low`
            best = None
            for _ in range(bisection_steps):
                if spent >= budget:
                    break
                mid = 0.5 * (low + high)
                candidate = moved(current, i, mid)
                if fails(candidate):
                    high, best = mid, candidate
                else:
                    low = mid
            if best is not None:
                current, accepted, progress = best, accepted + 1, True
    return ShrinkResult(current, current.distance_to(plan), start, spent, accepted)
