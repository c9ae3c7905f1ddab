"""``run_search``: WPgen's NSGA-II (three seedings) and the random-search baseline.

>>> import pytest_wpgen as wpgen
>>> res = wpgen.run_search("mariner", strategy="comb", budget=100, pop_size=10, seed=0)
>>> res.n_evaluations, len(res.front) > 0
(100, True)

NSGA-II is pymoo's, driven through ask/tell so that exactly ``budget``
simulations run (the last generation is truncated when ``budget`` is not a
multiple of ``pop_size``).  The random search draws a fresh uniform population
of ``pop_size`` every generation for the same budget and keeps every case; its
front is the non-dominated set of all of them.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import approaches
from ..evaluate import EvaluationTask, make_evaluator
from ..fitness import UNSTABLE_DENOMINATORS
from .. import profiles
from ..oracles.classify import ClassifierSettings
from ..validation import integer
from ..vessels import Vessel, is_vessel
from ..vessels import get as get_vessel
from ..vessels.contract import check_vessel
from ..describe import missed_waypoint
from .operators import PM_ETA, SBX_ETA, SBX_PROB, WaypointPM, WaypointSBX
from .problem import WPgenProblem
from .result import Case, SearchResult, non_dominated
from .seeding import WaypointSampling
from .space import SearchSpace

__all__ = ["STRATEGIES", "SearchProgress", "run_search"]

#: Strategies ``run_search`` knows: the three WPgen seedings and the random-search baseline.
STRATEGIES = approaches.names()


@dataclass(frozen=True)
class SearchProgress:
    """What the ``progress`` callback receives after every batch of evaluations.

    n_evaluations / budget : evaluations done / planned.
    front_size : cases on the current non-dominated front.
    best_dist : smallest fit_distWPs on the front (m; 0 once the plan is evaluated).
    best_unstable : largest fit_unstable on the front.
    n_diverged : diverged cases so far.
    elapsed : wall-clock seconds since the search started.
    best_missed_waypoint : the waypoint (1-based) the front's most unstable case never reached,
        or None: such a case's fit_unstable only counts an unfinished leg.
    """

    n_evaluations: int
    budget: int
    front_size: int
    best_dist: float
    best_unstable: float
    n_diverged: int
    elapsed: float
    best_missed_waypoint: int | None = None


class _Recorder:
    """Evaluates batches for one run and keeps every case (state local to the run)."""

    def __init__(self, task: EvaluationTask, evaluator: Any, budget: int,
                 progress: Callable[[SearchProgress], Any] | None):
        self.task = task
        self.evaluator = evaluator
        self.budget = budget
        self.progress = progress
        self.cases: list[Case] = []
        self.front: list[int] = []
        self.n_diverged = 0
        self.evaluate_seconds = 0.0
        self.start = time.perf_counter()

    def __call__(self, points: np.ndarray) -> list[Case]:
        t0 = time.perf_counter()
        cases = list(self.evaluator.evaluate(self.task, list(points)))
        self.evaluate_seconds += time.perf_counter() - t0
        if len(cases) != len(points):
            raise RuntimeError(f"the evaluator returned {len(cases)} cases for {len(points)} waypoint sets")
        if not self.cases and cases and all(c.error for c in cases):
            raise RuntimeError(f"every simulation of the first batch failed; first error: {cases[0].error}")
        offset = len(self.cases)
        self.cases.extend(cases)
        self.n_diverged += sum(c.diverged for c in cases)
        candidates = self.front + list(range(offset, offset + len(cases)))
        keep = non_dominated([self.cases[i].dist for i in candidates], [self.cases[i].unstable for i in candidates],
                             [not self.cases[i].diverged for i in candidates])
        self.front = [candidates[k] for k in keep]
        if self.progress is not None:
            front = [self.cases[i] for i in self.front]
            most_unstable = max(front, key=lambda c: c.unstable, default=None)
            self.progress(SearchProgress(
                n_evaluations=len(self.cases),
                budget=self.budget,
                front_size=len(front),
                best_dist=min((c.dist for c in front), default=float("nan")),
                best_unstable=max((c.unstable for c in front), default=float("nan")),
                n_diverged=self.n_diverged,
                elapsed=time.perf_counter() - self.start,
                best_missed_waypoint=None if most_unstable is None else missed_waypoint(most_unstable.leg_classes),
            ))
        return cases


# ---- validation -------------------------------------------------------------------------
def _resolve_vessel(vessel: Any) -> Vessel:
    if isinstance(vessel, str):
        return get_vessel(vessel)
    if is_vessel(vessel):
        return check_vessel(vessel)
    raise ValueError(f"vessel must be a registered vessel name or a vessel (a Vessel or SimulatedVessel "
                     f"instance); got {vessel!r}")


def _resolve_seed(seed: Any) -> int:
    if seed is None:
        return int(np.random.SeedSequence().entropy % (2 ** 32))
    return integer("seed", seed, 0)


# ---- the two algorithms ----------------------------------------------------------------
def _run_nsga2(space: SearchSpace, seeding: str, budget: int, pop_size: int, seed: int,
               recorder: _Recorder) -> tuple[int, ...]:
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.population import Population
    from pymoo.core.termination import NoTermination

    problem = WPgenProblem(space, recorder)
    algorithm = NSGA2(
        pop_size=pop_size,
        sampling=WaypointSampling(space, seeding),
        crossover=WaypointSBX(space),
        mutation=WaypointPM(space),
        eliminate_duplicates=True,
    )
    algorithm.setup(problem, termination=NoTermination(), seed=seed, verbose=False)
    while len(recorder.cases) < budget:
        remaining = budget - len(recorder.cases)
        infills = algorithm.ask()
        if infills is None or len(infills) == 0:
            # mating produced only duplicates (a collapsed population): inject fresh random individuals
            algorithm.termination.force_termination = False
            infills = Population.new("X", space.sample_uniform(algorithm.random_state, min(pop_size, remaining)))
        infills = infills[:remaining]
        first = len(recorder.cases)
        algorithm.evaluator.eval(problem, infills)
        infills.set("case", np.arange(first, first + len(infills)))
        algorithm.tell(infills=infills)
    return tuple(int(i) for i in algorithm.pop.get("case"))


def _run_random(space: SearchSpace, budget: int, pop_size: int, seed: int, recorder: _Recorder) -> tuple[int, ...]:
    rng = np.random.default_rng(seed)
    while len(recorder.cases) < budget:
        n = min(pop_size, budget - len(recorder.cases))
        recorder(space.points(space.sample_uniform(rng, n)))
    return tuple(recorder.front)


# ---- the public entry point ------------------------------------------------------------
def run_search(vessel: Any, strategy: str = "comb", budget: int = 10_000, pop_size: int = 10,
               seed: int | None = 0, workers: Any = 1,
               progress: Callable[[SearchProgress], Any] | None = None, *,
               plan: Any = None, delta: float | None = None,
               classifier: ClassifierSettings | None = None,
               unstable_denominator: str | None = None,
               profile: Any = None, classify_cases: bool = True) -> SearchResult:
    """Search for waypoint sets near ``plan`` that make ``vessel`` navigate unstably.

    Parameters
    ----------
    vessel : a vessel (an MSS :class:`~pytest_wpgen.vessels.Vessel` or your own
        :class:`~pytest_wpgen.vessels.SimulatedVessel`) or a registered name ("mariner", ...).
    strategy : ``"seed"``, ``"comb"``, ``"rnd"`` (NSGA-II with that seeding) or
        ``"random"`` (random search).
    budget : number of simulations (exactly; >= pop_size).
    pop_size : NSGA-II population size / random-search batch size (>= 2; paper 10).
    seed : seeds everything random (a non-negative int; None draws one, recorded in the result).
    workers : 1 (serial), k > 1 processes, ``"auto"``, a ``distributed.Client``, a
        Dask scheduler address, or an :class:`~pytest_wpgen.evaluate.Evaluator`.
        Results do not depend on it.
    progress : called with a :class:`SearchProgress` after every batch.
    plan : the original waypoints (default: the vessel's MSS plan).
    delta : search half-width Δ (m; default ``vessel.delta``).
    profile : the reading of the method, a name from :func:`pytest_wpgen.profiles.names`
        (``"paper"``, the default, or ``"authors-code"``) or a
        :class:`~pytest_wpgen.profiles.Profile`: classifier, fit_unstable
        denominator, search-space depth bounds and depth rating.  Recorded in
        ``settings["profile"]``.
    classifier : leg-classification settings (default: the profile's for this vessel).
    unstable_denominator : ``"plan"`` (paper) or ``"switch"`` (authors' code), see
        :mod:`pytest_wpgen.fitness` (default: the profile's).
    classify_cases : classify every case's legs (default); False leaves
        ``leg_classes`` empty (campaigns classify their fronts afterwards).

    Raises ``ValueError`` naming the value for bad arguments (unknown strategy or
    vessel, budget <= 0 or < pop_size, pop_size < 2, Δ <= 0, an infeasible plan).
    """
    seeding = approaches.get(strategy).seeding      # ValueError listing the known strategies
    pop_size = integer("pop_size", pop_size, 2)
    budget = integer("budget", budget, 1)
    if budget < pop_size:
        raise ValueError(f"budget = {budget} is smaller than pop_size = {pop_size}")
    seed = _resolve_seed(seed)
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be a callable or None; got {progress!r}")
    profile = profiles.get(profile)
    modified = [name for name, value in (("classifier", classifier), ("unstable_denominator", unstable_denominator))
                if value is not None]
    if unstable_denominator is None:
        unstable_denominator = profile.unstable_denominator
    if unstable_denominator not in UNSTABLE_DENOMINATORS:
        raise ValueError(f"unknown unstable_denominator {unstable_denominator!r}; "
                         f"known: {', '.join(UNSTABLE_DENOMINATORS)}")
    if classifier is not None and not isinstance(classifier, ClassifierSettings):
        raise ValueError(f"classifier must be a ClassifierSettings; got {classifier!r}")
    vessel = profile.vessel_for(_resolve_vessel(vessel))
    if classifier is None:
        classifier = profile.classifier_for(vessel.name)
    space = SearchSpace.for_vessel(vessel, plan=plan, delta=delta, depth_bounds=profile.depth_bounds)
    vessel.validate_plan(space.plan)
    task = EvaluationTask(vessel=vessel, plan=space.plan, worst_dist=space.max_distance,
                          classifier=classifier, unstable_denominator=unstable_denominator,
                          classify=bool(classify_cases))

    evaluator, owned = make_evaluator(workers)
    recorder = _Recorder(task, evaluator, budget, progress)
    try:
        if seeding is None:
            final = _run_random(space, budget, pop_size, seed, recorder)
        else:
            final = _run_nsga2(space, seeding, budget, pop_size, seed, recorder)
        backend = getattr(evaluator, "backend", type(evaluator).__name__)
        n_workers = getattr(evaluator, "n_workers", None)
    finally:
        if owned:
            evaluator.close()
    wall = time.perf_counter() - recorder.start

    return SearchResult(
        vessel=vessel.name,
        strategy=strategy,
        budget=budget,
        pop_size=pop_size,
        seed=seed,
        plan=space.plan,
        cases=tuple(recorder.cases),
        final_population=final,
        settings=_settings(vessel, space, strategy, classifier, unstable_denominator, profile, modified,
                           bool(classify_cases)),
        timing={"wall": wall, "evaluate": recorder.evaluate_seconds, "search": wall - recorder.evaluate_seconds,
                "backend": backend, "workers": n_workers},
    )


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating,)):
        return float(value)
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)


def _settings(vessel: Vessel, space: SearchSpace, strategy: str, classifier: ClassifierSettings,
              unstable_denominator: str, profile: Any, modified: list[str], classified: bool) -> dict[str, Any]:
    import pymoo

    from .. import __version__

    navigation = vessel.navigation
    return _jsonable({
        "algorithm": "random search" if strategy == "random" else "NSGA-II (pymoo)",
        "delta": space.delta,
        "min_wp_distance": space.min_wp_distance,
        "max_depth": space.max_depth,
        "depth_bounds": space.depth_bounds,
        "profile": {**profile.to_dict(), "modified": modified},
        "classified": "every case" if classified else "front members only (re-simulated after the search)",
        "n_var": space.n_var,
        "encoding": "waypoint-major [x2, y2, (z2), ..., xN, yN, (zN)]; waypoint 1 fixed",
        "operators": None if strategy == "random" else {
            "crossover": "waypoint-wise SBX (one beta per waypoint)",
            "sbx_prob": SBX_PROB, "sbx_eta": SBX_ETA, "sbx_prob_waypoint": 0.5,
            "mutation": "polynomial, infeasible mutations not applied",
            "pm_eta": PM_ETA, "pm_prob_var": 1.0 / space.n_var,
            "selection": "binary tournament (rank, crowding)",
            "eliminate_duplicates": True,
        },
        "classifier": classifier.to_dict(),
        "unstable_denominator": unstable_denominator,
        "vessel_h": vessel.h,
        "vessel_t_final": vessel.t_final,
        "navigation": dataclasses.asdict(navigation) if dataclasses.is_dataclass(navigation) else repr(navigation),
        "versions": {"pytest_wpgen": __version__, "pymoo": pymoo.__version__, "numpy": np.__version__},
    })
