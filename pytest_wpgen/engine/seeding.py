"""Initial populations: the paper's three seedings (section 3.3) and Algorithm 1.

``"seed"``  the original plan + (P - 1) individuals from Algorithm 1 (closeness seed);
``"comb"``  the original plan + (P - 1 - P // 2) from Algorithm 1 + P // 2 uniform random
            (the authors' code: the plan, P/2 - 1 mutants, P/2 random);
``"rnd"``   the original plan + (P - 1) uniform random.

A seeded individual is drawn in one of two forms (``Profile.seeding``):

``"algorithm-1"`` (the paper)  Algorithm 1: whole waypoints re-drawn in their ±Δ box;
``"plan-mutants"`` (the authors' ``seedPopulation.m``)  the plan with M changes of
    U(-5, 5) m, each to one coordinate drawn uniformly from all of them (with
    replacement), M drawn by ``k = 0; while u < 0.5 ** k: change; k += 1`` -- so
    P(M = 1, 2, 3, 4) = 0.5, 0.375, 0.109, 0.015.

Every individual is feasible (death penalty: an infeasible draw is re-drawn
whole; the authors' buggy spacing test accepts every mutant of the three MSS plans,
whose gaps are hundreds of metres, so a re-draw happens only where a change would
leave the box, e.g. above the surface).  All randomness comes from the
``numpy.random.Generator`` passed in.
"""

from __future__ import annotations

import numpy as np
from pymoo.core.sampling import Sampling

from . import approaches
from .space import SearchSpace, redraw_until_feasible

__all__ = ["SEEDINGS", "SEEDING_FORMS", "MUTANT_CHANGE", "closeness_seed_raw", "closeness_seeds", "plan_mutant_raw",
           "plan_mutants", "initial_population", "WaypointSampling"]

#: Seeding strategies of WPgen's NSGA-II (the random-search baseline is ``"random"`` in the runner).
SEEDINGS = approaches.seedings()
#: How a seeded individual is drawn (see the module doc).
SEEDING_FORMS = ("algorithm-1", "plan-mutants")
#: The largest change (m) of one coordinate of a plan mutant (``seedPopulation.m``'s ``deviationMax``).
MUTANT_CHANGE = 5.0


def closeness_seed_raw(space: SearchSpace, rng: np.random.Generator) -> np.ndarray:
    """One run of Algorithm 1, without the feasibility check (n_var,).

    Starting from the plan, repeat (at least once): pick a waypoint m in 2..N
    uniformly, give it a new uniform random position in its box (all D
    coordinates), then continue with probability ``0.5 ** k`` after k changes.
    The same waypoint may be picked twice (the later draw wins).
    """
    x = space.origin.copy().reshape(space.n_waypoints - 1, space.dim)
    lower = space.lower.reshape(x.shape)
    upper = space.upper.reshape(x.shape)
    k = 0
    while True:
        m = int(rng.integers(0, x.shape[0]))
        x[m] = rng.uniform(lower[m], upper[m])
        k += 1
        if not rng.random() < 0.5 ** k:
            break
    return x.reshape(-1)


def closeness_seeds(space: SearchSpace, rng: np.random.Generator, n: int, max_draws: int = 1000) -> np.ndarray:
    """n feasible individuals (n, n_var) from Algorithm 1 (infeasible ones re-drawn)."""

    def draw(m: int) -> np.ndarray:
        return np.array([closeness_seed_raw(space, rng) for _ in range(m)]).reshape(m, space.n_var)

    return redraw_until_feasible(draw, space, n, max_draws)


def plan_mutant_raw(space: SearchSpace, rng: np.random.Generator) -> np.ndarray:
    """One mutant of the plan as ``seedPopulation.m`` makes it, without the feasibility check (n_var,).

    Changes are made while ``u < 0.5 ** k`` (k = changes so far, so the first always is);
    each adds U(-5, 5) m to one coordinate drawn uniformly from all ``n_var``.
    """
    x = space.origin.copy()
    k = 0
    while rng.random() < 0.5 ** k:
        j = int(rng.integers(0, space.n_var))
        x[j] += rng.uniform(-MUTANT_CHANGE, MUTANT_CHANGE)
        k += 1
    return x


def plan_mutants(space: SearchSpace, rng: np.random.Generator, n: int, max_draws: int = 1000) -> np.ndarray:
    """n feasible plan mutants (n, n_var) (:func:`plan_mutant_raw`; infeasible ones re-drawn)."""

    def draw(m: int) -> np.ndarray:
        return np.array([plan_mutant_raw(space, rng) for _ in range(m)]).reshape(m, space.n_var)

    return redraw_until_feasible(draw, space, n, max_draws)


def initial_population(space: SearchSpace, strategy: str, pop_size: int, rng: np.random.Generator,
                       form: str = "algorithm-1") -> np.ndarray:
    """The initial population (pop_size, n_var) of a seeding strategy; row 0 is the plan.

    ``form`` (:data:`SEEDING_FORMS`) says how the seeded rows are drawn.
    """
    if strategy not in SEEDINGS:
        raise ValueError(f"unknown seeding strategy {strategy!r}; known: {', '.join(SEEDINGS)}")
    if form not in SEEDING_FORMS:
        raise ValueError(f"unknown seeding form {form!r}; known: {', '.join(SEEDING_FORMS)}")
    if pop_size < 1:
        raise ValueError(f"pop_size must be >= 1; got {pop_size}")
    rest = pop_size - 1
    n_random = {"seed": 0, "comb": pop_size // 2, "rnd": rest}[strategy]
    n_random = min(n_random, rest)
    n_seeded = rest - n_random
    parts = [space.origin.reshape(1, -1)]
    if n_seeded:
        seeds = closeness_seeds if form == "algorithm-1" else plan_mutants
        parts.append(seeds(space, rng, n_seeded))
    if n_random:
        parts.append(space.sample_uniform(rng, n_random))
    return np.concatenate(parts, axis=0)


class WaypointSampling(Sampling):
    """pymoo sampling for a seeding strategy (draws from the ``random_state`` pymoo passes)."""

    def __init__(self, space: SearchSpace, strategy: str, form: str = "algorithm-1"):
        super().__init__()
        if strategy not in SEEDINGS:
            raise ValueError(f"unknown seeding strategy {strategy!r}; known: {', '.join(SEEDINGS)}")
        if form not in SEEDING_FORMS:
            raise ValueError(f"unknown seeding form {form!r}; known: {', '.join(SEEDING_FORMS)}")
        self.space = space
        self.strategy = strategy
        self.form = form

    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        return initial_population(self.space, self.strategy, n_samples, random_state, self.form)
