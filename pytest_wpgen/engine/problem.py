"""The pymoo problem: decode decision vectors, evaluate them, return the objectives.

pymoo minimises, so the objective vector of a case is ``F = (dist, -unstable)``.
The problem holds no search state: evaluation is delegated to the callable it
is given (the runner's recorder, which keeps every case).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from pymoo.core.problem import Problem

from .result import Case
from .space import SearchSpace

__all__ = ["WPgenProblem", "objectives"]


def objectives(cases: Sequence[Case]) -> np.ndarray:
    """pymoo's (P, 2) objective matrix ``(dist, -unstable)`` of cases."""
    return np.array([[c.dist, -c.unstable] for c in cases], dtype=np.float64).reshape(len(cases), 2)


class WPgenProblem(Problem):
    """WPgen as a pymoo problem over a :class:`SearchSpace` (2 objectives, box bounds).

    ``evaluate_points(points) -> list[Case]`` receives the (P, N, D) waypoint
    arrays of a batch.  The constraint is enforced by the operators (death
    penalty), so an infeasible individual reaching here is a bug and raises.
    """

    def __init__(self, space: SearchSpace, evaluate_points: Callable[[np.ndarray], Sequence[Case]]):
        super().__init__(n_var=space.n_var, n_obj=2, xl=np.array(space.lower), xu=np.array(space.upper))
        self.space = space
        self._evaluate_points = evaluate_points

    def _evaluate(self, X, out, *args, **kwargs):
        X = np.atleast_2d(X)
        bad = np.flatnonzero(~self.space.feasible(X))
        if bad.size:
            raise RuntimeError(f"internal error: infeasible individual {X[bad[0]].tolist()} reached evaluation")
        out["F"] = objectives(self._evaluate_points(self.space.points(X)))
