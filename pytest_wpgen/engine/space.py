"""The search space around a plan: decision-vector encoding, bounds and feasibility.

A plan ``W_o`` has N waypoints of D = 2 (x, y) or D = 3 (x, y, z down)
coordinates (m, NED).  The first waypoint is the vessel's start and is never
searched (paper, section 3.2); the decision vector holds waypoints 2..N,
**waypoint-major**::

    x = [x_2, y_2, (z_2,) x_3, y_3, (z_3,) ..., x_N, y_N, (z_N)]     (n_var = (N-1) * D)

so ``x.reshape(N - 1, D)`` gives the searched waypoints and the coordinates of
one waypoint are contiguous (the crossover moves them together).

Bounds are ``W_o[i] +- delta`` per coordinate; depth is additionally clipped to
``[0, max_depth]`` (m, z down), or spans ``[0, z + delta]`` with
``depth_bounds="surface"`` (the authors' code).  An individual is *feasible* when it is within
the bounds and every pair of consecutive waypoints (the fixed first one
included) is at least ``min_wp_distance`` apart (m, Euclidean over all D
coordinates).  The search follows a death penalty: infeasible individuals are
re-drawn and never simulated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..waypoints import Waypoints

__all__ = ["SearchSpace", "InfeasibleDraw", "redraw_until_feasible"]


class InfeasibleDraw(RuntimeError):
    """Raised when no feasible individual was found in the allowed number of draws."""


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.float64)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class SearchSpace:
    """The ``+-delta`` box around ``plan[1:]`` with the minimum-spacing constraint.

    Parameters
    ----------
    plan : the original waypoints W_o (N >= 2, D = 2 or 3; m, NED).
    delta : half-width Δ of the box around every searched coordinate (m, > 0).
    min_wp_distance : smallest allowed distance between consecutive waypoints (m, >= 0).
    max_depth : deepest allowed z (m, down) for a 3-D plan; None for no limit.
        Depth is always kept >= 0.
    depth_bounds : ``"plan-delta"`` (``z - delta`` at the surface at most, the
        paper's box) or ``"surface"`` (down from the surface: ``[0, z + delta]``,
        the authors' code).

    Raises ``ValueError`` naming the value for a non-positive Δ, a negative
    spacing, or a plan that is itself infeasible (too close waypoints, depth
    outside ``[0, max_depth]``).
    """

    plan: Waypoints
    delta: float
    min_wp_distance: float
    max_depth: float | None = None
    depth_bounds: str = "plan-delta"
    lower: np.ndarray = field(init=False, repr=False)
    upper: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        plan = Waypoints(self.plan)
        object.__setattr__(self, "plan", plan)
        delta = _positive_number("delta", self.delta)
        object.__setattr__(self, "delta", delta)
        spacing = _number("min_wp_distance", self.min_wp_distance)
        if spacing < 0.0:
            raise ValueError(f"min_wp_distance must be >= 0 m; got {spacing}")
        object.__setattr__(self, "min_wp_distance", spacing)
        if self.max_depth is not None:
            max_depth = _positive_number("max_depth", self.max_depth)
            object.__setattr__(self, "max_depth", max_depth)

        legs = plan.leg_lengths
        i = int(np.argmin(legs))
        if legs[i] < spacing:
            raise ValueError(
                f"the plan itself is infeasible: waypoints {i} and {i + 1} are {legs[i]:.3f} m apart, "
                f"less than min_wp_distance = {spacing} m"
            )
        searched = plan.array[1:]
        lower = searched - delta
        upper = searched + delta
        if plan.dim == 3:
            depth = plan.array[:, 2]
            j = int(np.argmin(depth))
            if depth[j] < 0.0:
                raise ValueError(f"the plan itself is infeasible: waypoint {j} has negative depth z = {depth[j]} m")
            if self.depth_bounds not in ("plan-delta", "surface"):
                raise ValueError(f"unknown depth_bounds {self.depth_bounds!r}; known: plan-delta, surface")
            lower[:, 2] = 0.0 if self.depth_bounds == "surface" else np.maximum(lower[:, 2], 0.0)
            if self.max_depth is not None:
                j = int(np.argmax(depth))
                if depth[j] > self.max_depth:
                    raise ValueError(
                        f"the plan itself is infeasible: waypoint {j} has depth z = {depth[j]} m, "
                        f"beyond max_depth = {self.max_depth} m"
                    )
                upper[:, 2] = np.minimum(upper[:, 2], self.max_depth)
        object.__setattr__(self, "lower", _readonly(lower.reshape(-1)))
        object.__setattr__(self, "upper", _readonly(upper.reshape(-1)))

    # ---- construction ----------------------------------------------------------
    @classmethod
    def for_vessel(cls, vessel: Any, plan: Any = None, delta: float | None = None,
                   min_wp_distance: float | None = None, depth_bounds: str = "plan-delta") -> "SearchSpace":
        """The space a vessel's search uses: ``vessel.delta``, ``vessel.min_wp_distance``,
        ``vessel.max_depth`` and (by default) ``vessel.default_waypoints``.  A profile
        lifts a depth rating by handing in ``profile.vessel_for(vessel)``."""
        if plan is None:
            plan = vessel.default_waypoints
        plan = Waypoints(plan)
        if plan.dim != vessel.dim:
            raise ValueError(
                f"{vessel.name} needs {vessel.dim}-D waypoints; got a plan of shape {plan.array.shape}"
            )
        return cls(
            plan=plan,
            delta=vessel.delta if delta is None else delta,
            min_wp_distance=vessel.min_wp_distance if min_wp_distance is None else min_wp_distance,
            max_depth=getattr(vessel, "max_depth", None) if plan.dim == 3 else None,
            depth_bounds=depth_bounds,
        )

    # ---- shape -------------------------------------------------------------------
    @property
    def n_waypoints(self) -> int:
        """N, the number of waypoints of the plan (the first one included)."""
        return self.plan.n

    @property
    def dim(self) -> int:
        """D, coordinates per waypoint (2 or 3)."""
        return self.plan.dim

    @property
    def n_var(self) -> int:
        """Length of the decision vector, (N - 1) * D."""
        return (self.plan.n - 1) * self.plan.dim

    @property
    def origin(self) -> np.ndarray:
        """The decision vector of the original plan (read-only)."""
        return _readonly(self.plan.array[1:].reshape(-1))

    @property
    def max_distance(self) -> float:
        """The largest fit_distWPs (m, eq. 1's Euclidean form) an individual of this space can have
        (farthest box corner)."""
        return self.largest_distance("euclidean")

    def largest_distance(self, form: str = "euclidean") -> float:
        """The largest fit_distWPs (m) in ``form`` (:data:`~pytest_wpgen.engine.fitness.DISTANCE_FORMS`)
        an individual of this space can have: every waypoint at its box's farthest corner."""
        reach = np.maximum(self.origin - self.lower, self.upper - self.origin)
        if form == "euclidean":
            return float(np.sqrt(np.sum(reach ** 2)))
        if form == "sum":
            return float(np.sum(np.sqrt(np.sum(reach.reshape(-1, self.dim) ** 2, axis=1))))
        raise ValueError(f"unknown fit_distWPs form {form!r}; known: euclidean, sum")

    # ---- encoding ---------------------------------------------------------------
    def encode(self, waypoints: Any) -> np.ndarray:
        """The decision vector (n_var,) of a waypoint set with this plan's shape and first waypoint."""
        w = Waypoints(waypoints)
        if w.array.shape != self.plan.array.shape:
            raise ValueError(f"waypoints of shape {w.array.shape} do not fit a plan of shape {self.plan.array.shape}")
        if not np.array_equal(w.array[0], self.plan.array[0]):
            raise ValueError(
                f"the first waypoint is fixed at {self.plan.array[0].tolist()}; got {w.array[0].tolist()}"
            )
        return w.array[1:].reshape(-1).copy()

    def points(self, X: np.ndarray) -> np.ndarray:
        """Full waypoint arrays (P, N, D) of decision vectors X (P, n_var) or (n_var,)."""
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        if X.shape[1] != self.n_var:
            raise ValueError(f"decision vectors must have {self.n_var} variables; got {X.shape[1]}")
        P = X.shape[0]
        first = np.broadcast_to(self.plan.array[0], (P, 1, self.dim))
        return np.concatenate([first, X.reshape(P, self.n_waypoints - 1, self.dim)], axis=1)

    def decode(self, x: np.ndarray) -> Waypoints:
        """The modified waypoint set W_m of one decision vector (first waypoint = the plan's)."""
        x = np.asarray(x, dtype=np.float64)
        if x.ndim != 1:
            raise ValueError(f"decode takes one decision vector; got shape {x.shape}")
        return Waypoints(self.points(x)[0])

    # ---- constraints -------------------------------------------------------------
    def spacing(self, X: np.ndarray) -> np.ndarray:
        """(P, N-1) distances (m) between consecutive waypoints of each individual."""
        return np.linalg.norm(np.diff(self.points(X), axis=1), axis=2)

    def in_bounds(self, X: np.ndarray) -> np.ndarray:
        """(P,) True where every variable is within [lower, upper]."""
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        return np.all((X >= self.lower) & (X <= self.upper), axis=1)

    def feasible(self, X: np.ndarray) -> np.ndarray:
        """(P,) True where the individual is within bounds and respects min_wp_distance."""
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        return self.in_bounds(X) & np.all(self.spacing(X) >= self.min_wp_distance, axis=1)

    def clip(self, X: np.ndarray) -> np.ndarray:
        """X clipped to the bounds (a new array)."""
        return np.clip(np.asarray(X, dtype=np.float64), self.lower, self.upper)

    # ---- sampling ----------------------------------------------------------------
    def sample_uniform(self, rng: np.random.Generator, n: int, max_draws: int = 1000) -> np.ndarray:
        """n feasible individuals (n, n_var) drawn uniformly in the box (death penalty: re-draw).

        Raises :class:`InfeasibleDraw` when some slot stays infeasible after
        ``max_draws`` rounds (the constraint leaves almost no room).
        """
        return redraw_until_feasible(
            lambda m: rng.uniform(self.lower, self.upper, size=(m, self.n_var)), self, n, max_draws
        )


def redraw_until_feasible(draw, space: SearchSpace, n: int, max_draws: int = 1000) -> np.ndarray:
    """Fill n rows with ``draw(m) -> (m, n_var)``, re-drawing the infeasible rows (death penalty).

    Rows are filled in order, so the result depends only on the generator behind ``draw``.
    """
    out = np.empty((n, space.n_var))
    todo = np.arange(n)
    for _ in range(max_draws):
        if todo.size == 0:
            return out
        candidates = draw(todo.size)
        ok = space.feasible(candidates)
        out[todo[ok]] = candidates[ok]
        todo = todo[~ok]
    if todo.size == 0:
        return out
    raise InfeasibleDraw(
        f"no feasible individual in {max_draws} draws: the spacing constraint "
        f"(min_wp_distance = {space.min_wp_distance} m) leaves almost no room in the +-{space.delta} m box"
    )


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a number; got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number; got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite; got {value!r}")
    return v


def _positive_number(name: str, value: Any) -> float:
    v = _number(name, value)
    if v <= 0.0:
        raise ValueError(f"{name} must be > 0 m; got {value!r}")
    return v
