"""Variation operators: waypoint-wise SBX and constrained polynomial mutation (paper, section 3.5).

Both use PlatEMO's defaults, as the paper does: crossover probability 1 and
distribution index 20; polynomial mutation with one mutated variable expected
per individual (probability 1 / n_var per variable) and distribution index 20.

*Crossover never splits a waypoint.*  PlatEMO's SBX draws a spread factor
``beta`` per variable, flips its sign with probability 1/2, and leaves a
variable uncrossed with probability 1/2.  Here those three draws are made per
*waypoint* and shared by its D coordinates, so each child waypoint is either a
parent's waypoint or lies on the line through the two parents' waypoints
(``mean +- beta * (p1 - p2) / 2``).  Where a child would leave the box, |beta| is
shrunk for that waypoint (never below 1, which gives back the parents), so the
waypoint still moves as a whole.  A pair whose children break the spacing
constraint is re-drawn (death penalty); after ``max_redraws`` the parents are
returned unchanged.

*A mutation that breaks the spacing constraint is not applied*: mutations are
applied variable by variable and each one is kept only where the individual
stays feasible.

The kernels are pure functions over numpy arrays drawing from an explicit
``numpy.random.Generator``; the pymoo operator classes only pass pymoo's
``random_state`` in.
"""

from __future__ import annotations

import numpy as np
from pymoo.core.crossover import Crossover
from pymoo.core.mutation import Mutation

from .space import SearchSpace

__all__ = [
    "SBX_ETA", "SBX_PROB", "PM_ETA",
    "sbx_spread", "sbx_waypoints", "crossover_feasible",
    "polynomial_mutation_values", "mutate_feasible",
    "WaypointSBX", "WaypointPM",
]

#: PlatEMO defaults (proC, disC, disM); proM = 1 means one mutated variable expected.
SBX_PROB = 1.0
SBX_ETA = 20.0
PM_ETA = 20.0


# ---- crossover kernels -----------------------------------------------------------------
def sbx_spread(mu: np.ndarray, eta: float) -> np.ndarray:
    """SBX spread factor beta for uniform draws ``mu`` in [0, 1) (distribution index ``eta``)."""
    mu = np.asarray(mu, dtype=np.float64)
    low = mu <= 0.5
    beta = np.empty_like(mu)
    beta[low] = (2.0 * mu[low]) ** (1.0 / (eta + 1.0))
    beta[~low] = (2.0 - 2.0 * mu[~low]) ** (-1.0 / (eta + 1.0))
    return beta


def sbx_waypoints(p1: np.ndarray, p2: np.ndarray, lower: np.ndarray, upper: np.ndarray, dim: int,
                  rng: np.random.Generator, eta: float = SBX_ETA,
                  prob_waypoint: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Waypoint-wise SBX of parent rows ``p1``, ``p2`` (M, n_var) -> two children (M, n_var).

    One ``beta`` per (pair, waypoint), shared by the waypoint's ``dim``
    coordinates; a waypoint is crossed with probability ``prob_waypoint``
    (PlatEMO: 1/2), otherwise the children inherit the parents' waypoints.
    Children stay within ``[lower, upper]`` (|beta| shrunk per waypoint).
    Draws, in order: mu (M, W), sign (M, W), crossed (M, W), W = n_var / dim.
    """
    p1 = np.atleast_2d(np.asarray(p1, dtype=np.float64))
    p2 = np.atleast_2d(np.asarray(p2, dtype=np.float64))
    M, n_var = p1.shape
    W = n_var // dim
    beta = sbx_spread(rng.random((M, W)), eta)
    beta *= np.where(rng.integers(0, 2, size=(M, W)) == 1, -1.0, 1.0)
    crossed = rng.random((M, W)) < prob_waypoint

    shape = (M, W, dim)
    mean = ((p1 + p2) / 2.0).reshape(shape)
    half = ((p1 - p2) / 2.0).reshape(shape)
    lo = np.broadcast_to(np.asarray(lower, dtype=np.float64).reshape(1, W, dim), shape)
    hi = np.broadcast_to(np.asarray(upper, dtype=np.float64).reshape(1, W, dim), shape)
    # largest |beta| keeping mean +- beta * half inside the box, per coordinate, then per waypoint
    a = np.abs(half)
    with np.errstate(divide="ignore", invalid="ignore"):
        room = np.where(a > 0.0, np.minimum(hi - mean, mean - lo) / a, np.inf)
    t_max = np.maximum(room.min(axis=2), 1.0)
    beta = np.sign(beta) * np.minimum(np.abs(beta), t_max)

    b = beta[:, :, None]
    keep = ~crossed[:, :, None]                   # uncrossed waypoints are inherited exactly
    c1 = np.where(keep, p1.reshape(shape), np.clip(mean + b * half, lo, hi)).reshape(M, n_var)
    c2 = np.where(keep, p2.reshape(shape), np.clip(mean - b * half, lo, hi)).reshape(M, n_var)
    return c1, c2


def crossover_feasible(p1: np.ndarray, p2: np.ndarray, space: SearchSpace, rng: np.random.Generator,
                       eta: float = SBX_ETA, max_redraws: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """:func:`sbx_waypoints` with the death penalty: pairs with an infeasible child are re-drawn.

    After ``max_redraws`` failed draws a pair's children are copies of its parents.
    """
    p1 = np.atleast_2d(np.asarray(p1, dtype=np.float64))
    p2 = np.atleast_2d(np.asarray(p2, dtype=np.float64))
    c1, c2 = p1.copy(), p2.copy()
    todo = np.arange(p1.shape[0])
    for _ in range(max_redraws):
        if todo.size == 0:
            break
        d1, d2 = sbx_waypoints(p1[todo], p2[todo], space.lower, space.upper, space.dim, rng, eta)
        ok = space.feasible(d1) & space.feasible(d2)
        c1[todo[ok]] = d1[ok]
        c2[todo[ok]] = d2[ok]
        todo = todo[~ok]
    return c1, c2


# ---- mutation kernels --------------------------------------------------------------------
def polynomial_mutation_values(x: np.ndarray, lower: np.ndarray, upper: np.ndarray, r: np.ndarray,
                               eta: float = PM_ETA) -> np.ndarray:
    """Deb's bounded polynomial mutation of values ``x`` for uniform draws ``r`` (elementwise).

    The result stays in ``[lower, upper]``; where ``lower == upper`` the value is unchanged.
    """
    x = np.asarray(x, dtype=np.float64)
    lower = np.broadcast_to(np.asarray(lower, dtype=np.float64), x.shape)
    upper = np.broadcast_to(np.asarray(upper, dtype=np.float64), x.shape)
    span = upper - lower
    safe = np.where(span > 0.0, span, 1.0)
    d1 = (x - lower) / safe
    d2 = (upper - x) / safe
    power = 1.0 / (eta + 1.0)
    low = r < 0.5
    val_low = 2.0 * r + (1.0 - 2.0 * r) * (1.0 - d1) ** (eta + 1.0)
    val_high = 2.0 * (1.0 - r) + 2.0 * (r - 0.5) * (1.0 - d2) ** (eta + 1.0)
    with np.errstate(invalid="ignore"):
        dq = np.where(low, np.maximum(val_low, 0.0) ** power - 1.0, 1.0 - np.maximum(val_high, 0.0) ** power)
    y = np.clip(x + dq * span, lower, upper)
    return np.where(span > 0.0, y, x)


def mutate_feasible(X: np.ndarray, space: SearchSpace, rng: np.random.Generator, eta: float = PM_ETA,
                    prob_var: float | None = None) -> np.ndarray:
    """Polynomial mutation of every row of X (P, n_var), keeping only feasible mutations.

    Each variable is selected with probability ``prob_var`` (default 1 / n_var,
    one mutated variable expected).  Selected variables are mutated one at a
    time, in variable order; a mutation that makes the individual infeasible
    (bounds or spacing) is not applied.  Draws: sites (P, n_var), then r (P, n_var).
    """
    X = np.atleast_2d(np.asarray(X, dtype=np.float64)).copy()
    P, n_var = X.shape
    p = 1.0 / n_var if prob_var is None else float(prob_var)
    sites = rng.random((P, n_var)) < p
    r = rng.random((P, n_var))
    for j in np.flatnonzero(sites.any(axis=0)):
        rows = np.flatnonzero(sites[:, j])
        candidate = X[rows].copy()
        candidate[:, j] = polynomial_mutation_values(candidate[:, j], space.lower[j], space.upper[j],
                                                     r[rows, j], eta)
        ok = space.feasible(candidate)
        X[rows[ok]] = candidate[ok]
    return X


# ---- pymoo operators -------------------------------------------------------------------
class WaypointSBX(Crossover):
    """pymoo crossover: 2 parents -> 2 children by :func:`crossover_feasible`."""

    def __init__(self, space: SearchSpace, eta: float = SBX_ETA, prob: float = SBX_PROB, max_redraws: int = 20):
        super().__init__(n_parents=2, n_offsprings=2, prob=prob)
        self.space = space
        self.eta = float(eta)
        self.max_redraws = int(max_redraws)

    def _do(self, problem, X, *args, random_state=None, **kwargs):
        c1, c2 = crossover_feasible(X[0], X[1], self.space, random_state, self.eta, self.max_redraws)
        return np.stack([c1, c2])


class WaypointPM(Mutation):
    """pymoo mutation: :func:`mutate_feasible` (prob 1 per individual, 1/n_var per variable)."""

    def __init__(self, space: SearchSpace, eta: float = PM_ETA, prob_var: float | None = None):
        super().__init__(prob=1.0)
        self.space = space
        self.eta = float(eta)
        self.var_prob = prob_var

    def _do(self, problem, X, *args, random_state=None, **kwargs):
        return mutate_feasible(X, self.space, random_state, self.eta, self.var_prob)
