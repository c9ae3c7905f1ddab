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
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import approaches
from .evaluate import EvaluationTask, make_evaluator
from ..vessels import Vessel
from .classify import ClassifierSettings, missed_waypoint
from .request import REQUEST_ARGUMENTS, SearchRequest, resolve_vessel, task_from_settings
from .operators import PM_ETA, SBX_ETA, SBX_PROB, WaypointPM, WaypointSBX
from .problem import WPgenProblem
from .result import Case, SearchResult, non_dominated
from .seeding import WaypointSampling
from .space import SearchSpace

__all__ = ["SearchProgress", "classify_all", "run_search", "run_searches", "run_requests"]

#: ``settings["classified"]`` of each ``classify_cases`` (``"none"``'s is what a campaign's
#: compact result then does: it classifies its front members by re-simulation).
_CLASSIFIED = {"all": "every case",
               "front": "the front and the final population (re-simulated after the search)",
               "none": "front members only (re-simulated after the search)"}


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
    """Every case of one search, its running front and its progress reports (state local to the run)."""

    def __init__(self, budget: int, progress: Callable[[SearchProgress], Any] | None, start: float):
        self.budget = budget
        self.progress = progress
        self.start = start
        self.cases: list[Case] = []
        self.front: list[int] = []
        self.n_diverged = 0
        self.evaluate_seconds = 0.0

    @property
    def remaining(self) -> int:
        return self.budget - len(self.cases)

    def record(self, cases: Sequence[Case]) -> None:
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
            missed = None if most_unstable is None else (missed_waypoint(most_unstable.leg_classes)
                                                         if most_unstable.leg_classes
                                                         else _unreached_waypoint(most_unstable))
            self.progress(SearchProgress(
                n_evaluations=len(self.cases),
                budget=self.budget,
                front_size=len(front),
                best_dist=min((c.dist for c in front), default=float("nan")),
                best_unstable=max((c.unstable for c in front), default=float("nan")),
                n_diverged=self.n_diverged,
                elapsed=time.perf_counter() - self.start,
                best_missed_waypoint=missed,
            ))

    def classified(self, indices: Sequence[int], cases: Sequence[Case]) -> None:
        """Give the cases at ``indices`` the leg classes of ``cases`` (see :func:`_with_classes`)."""
        for i, again in zip(indices, cases):
            self.cases[i] = _with_classes(self.cases[i], again, i)


def _with_classes(case: Case, again: Case, index: int, error: type[Exception] = RuntimeError,
                  hint: str = "internal error") -> Case:
    """``case`` with the leg classes of ``again``, its waypoint set evaluated again with the
    classification; checked: the same legs and objectives, else ``error`` (``hint`` first)."""
    if (again.leg_counts, again.dist, again.unstable) != (case.leg_counts, case.dist, case.unstable):
        raise error(f"{hint}: case {index} simulated again for its classes gave leg counts {list(again.leg_counts)}, "
                    f"fit_distWPs {again.dist!r} m and fit_unstable {again.unstable!r}; the search had "
                    f"{list(case.leg_counts)}, {case.dist!r} m and {case.unstable!r}"
                    + (f" ({again.error})" if again.error else ""))
    return dataclasses.replace(case, leg_classes=again.leg_classes)


def _unreached_waypoint(case: Case) -> int | None:
    """The first waypoint (1-based) the guidance of an unclassified case never switched past, or None:
    what :func:`~pytest_wpgen.testing.describe.missed_waypoint` says of its classes under the guidance's leg split."""
    n_legs = len(case.leg_counts)
    completed = min(len(case.switch_times), n_legs)
    return None if completed == n_legs else completed + 2


# ---- the two algorithms, as proposers -----------------------------------------------------
# A proposer is driven from outside: ``propose(n)`` gives the decision vectors (<= n rows) it
# wants evaluated next, ``tell(cases, first)`` hands back their cases (``first``: the index of
# the first one in the search's evaluation order).  Evaluation happens between the two calls,
# so several searches can have their populations evaluated as one batch.
class _NSGA2Proposer:
    """pymoo's NSGA-II through ask/tell, so that exactly ``budget`` evaluations run.

    It also keeps the union of the parent populations the authors' ``WPgen.m`` saves
    (:meth:`saved_parents`): the initial population and the population before every later
    selection -- all of them but the final one.
    """

    def __init__(self, space: SearchSpace, seeding: str, pop_size: int, seed: int, profile: Any):
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.core.termination import NoTermination

        self.space = space
        self.pop_size = pop_size
        self._told: Sequence[Case] = ()
        self._infills = None
        self._saved: set[int] = set()
        self._problem = WPgenProblem(space, self._cases_told)
        self._algorithm = NSGA2(
            pop_size=pop_size,
            sampling=WaypointSampling(space, seeding, profile.seeding),
            crossover=WaypointSBX(space),
            mutation=WaypointPM(space),
            eliminate_duplicates=profile.eliminate_duplicates,
        )
        self._algorithm.setup(self._problem, termination=NoTermination(), seed=seed, verbose=False)

    def _cases_told(self, points: np.ndarray) -> Sequence[Case]:
        if len(self._told) != len(points):   # pragma: no cover - the driver's invariant
            raise RuntimeError(f"internal error: {len(self._told)} cases told for {len(points)} infills")
        return self._told

    def propose(self, n: int) -> np.ndarray:
        from pymoo.core.population import Population

        algorithm = self._algorithm
        infills = algorithm.ask()
        if infills is None or len(infills) == 0:
            # mating produced only duplicates (a collapsed population): inject fresh random individuals
            algorithm.termination.force_termination = False
            infills = Population.new("X", self.space.sample_uniform(algorithm.random_state, min(self.pop_size, n)))
        self._infills = infills[:n]
        return self._infills.get("X")

    def tell(self, cases: Sequence[Case], first: int) -> None:
        infills, self._infills = self._infills, None
        self._told = cases
        try:
            self._algorithm.evaluator.eval(self._problem, infills)    # F (and feasibility) from the cases told
        finally:
            self._told = ()
        infills.set("case", np.arange(first, first + len(infills)))
        parents = self._algorithm.pop
        initial = parents is None or len(parents) == 0
        if not initial:                             # saved before this selection (WPgen.m l.30)
            self._saved.update(int(i) for i in parents.get("case"))
        self._algorithm.tell(infills=infills)
        if initial:                                 # the initial population (WPgen.m l.23)
            self._saved.update(int(i) for i in self._algorithm.pop.get("case"))

    def final_population(self, recorder: _Recorder) -> tuple[int, ...]:
        return tuple(int(i) for i in self._algorithm.pop.get("case"))

    def saved_parents(self, recorder: _Recorder) -> tuple[int, ...]:
        return tuple(sorted(self._saved))


class _RandomProposer:
    """The random-search baseline: a fresh uniform population of ``pop_size`` every generation."""

    def __init__(self, space: SearchSpace, pop_size: int, seed: int):
        self.space = space
        self.pop_size = pop_size
        self._rng = np.random.default_rng(seed)

    def propose(self, n: int) -> np.ndarray:
        return self.space.sample_uniform(self._rng, min(self.pop_size, n))

    def tell(self, cases: Sequence[Case], first: int) -> None:
        pass

    def final_population(self, recorder: _Recorder) -> tuple[int, ...]:
        return tuple(recorder.front)

    def saved_parents(self, recorder: _Recorder) -> tuple[int, ...]:
        return tuple(range(len(recorder.cases)))        # every batch is saved (RandomSearchPopulation.m)


class _Run:
    """One search being driven: its request, its evaluation task, its proposer and its cases."""

    def __init__(self, request: SearchRequest, start: float):
        self.request = request
        self.vessel, self.space, self.strategy = request.vessel, request.space, request.strategy
        self.budget, self.pop_size, self.seed = request.budget, request.pop_size, request.seed
        self.task = request.task()
        self.classify = request.classify
        self.recorder = _Recorder(self.budget, request.progress, start)
        seeding = approaches.get(self.strategy).seeding          # None: the random-search baseline
        self.proposer = (_RandomProposer(self.space, self.pop_size, self.seed) if seeding is None
                         else _NSGA2Proposer(self.space, seeding, self.pop_size, self.seed, request.profile))
        self._pending: np.ndarray | None = None

    @property
    def done(self) -> bool:
        return self.recorder.remaining <= 0

    def propose(self) -> np.ndarray:
        """The (P, N, D) waypoint sets of this search's next batch."""
        X = np.atleast_2d(self.proposer.propose(self.recorder.remaining))
        bad = np.flatnonzero(~self.space.feasible(X))
        if bad.size:
            raise RuntimeError(f"internal error: infeasible individual {X[bad[0]].tolist()} reached evaluation")
        self._pending = X
        return self.space.points(X)

    def tell(self, cases: Sequence[Case], seconds: float) -> None:
        if len(cases) != len(self._pending):
            raise RuntimeError(f"the evaluator returned {len(cases)} cases for {len(self._pending)} waypoint sets")
        self._pending = None
        first = len(self.recorder.cases)
        self.recorder.evaluate_seconds += seconds
        self.recorder.record(cases)
        self.proposer.tell(cases, first)

    def unclassified_members(self) -> list[int]:
        """Indices of the cases ``classify_cases="front"`` classifies after the search: the
        (non-diverged) cases on the front of every evaluation, in the final population and, for a
        profile that reads it, on the front of the saved parent populations."""
        if self.classify != "front":
            return []
        members = set(self.recorder.front) | set(self.proposer.final_population(self.recorder))
        if self.request.profile.front == "saved-parents":
            saved = list(self.proposer.saved_parents(self.recorder))
            cases = self.recorder.cases
            members |= {saved[k] for k in non_dominated([cases[i].dist for i in saved],
                                                         [cases[i].unstable for i in saved],
                                                         [not cases[i].diverged for i in saved])}
        return sorted(i for i in members if not self.recorder.cases[i].diverged)

    def timing(self, wall: float, classify_seconds: float, backend: Mapping[str, Any],
               searches: int) -> dict[str, Any]:
        """The result's ``timing``: ``wall`` s in all, of which simulating its populations, classifying its
        front again (``classify_seconds``) and the search's own work; the evaluator that did it
        (``backend``, :func:`evaluator_facts`, read while it was open)."""
        evaluate = self.recorder.evaluate_seconds
        timing = {"wall": wall, "evaluate": evaluate, "search": wall - evaluate - classify_seconds,
                  **backend, "searches": searches}
        if self.classify == "front":
            timing["classify_front"] = classify_seconds
        return timing

    def result(self, timing: Mapping[str, Any]) -> SearchResult:
        request, recorder = self.request, self.recorder
        return SearchResult(
            vessel=self.vessel.name,
            strategy=self.strategy,
            budget=self.budget,
            pop_size=self.pop_size,
            seed=self.seed,
            plan=self.space.plan,
            cases=tuple(recorder.cases),
            final_population=self.proposer.final_population(recorder),
            saved_parents=self.proposer.saved_parents(recorder),
            settings=_settings(self.vessel, self.space, self.strategy, request.classifier,
                               request.unstable_denominator, request.profile, list(request.modified),
                               request.classify),
            timing=timing,
        )


def _drive(runs: Sequence[_Run], evaluator: Any) -> None:
    """Run ``runs`` to their budgets in lockstep.

    Every round, each unfinished search proposes its next population; the
    populations of searches with equal evaluation tasks (same vessel and
    navigation, plan, classifier and fitness variant) go to the evaluator as one
    batch, in the searches' order, and each search gets its own slice back.
    A case depends only on its waypoints and its task, never on its neighbours
    in a batch, so each search is the one it would be alone.
    """
    active = [run for run in runs if not run.done]
    while active:
        for task, members in _by_task([(run, run.propose()) for run in active]):
            parts, seconds = _evaluate_shares(evaluator, task, [points for _, points in members])
            for (run, _), cases in zip(members, parts):
                run.tell(cases, seconds)
        active = [run for run in active if not run.done]


def _by_task(items: Sequence[tuple[_Run, Any]]) -> list[tuple[EvaluationTask, list[tuple[_Run, Any]]]]:
    """``(run, payload)`` pairs grouped by the runs' evaluation tasks, in order of first appearance."""
    groups: list[tuple[EvaluationTask, list[tuple[_Run, Any]]]] = []
    for run, payload in items:
        for task, members in groups:
            if task == run.task:
                members.append((run, payload))
                break
        else:
            groups.append((run.task, [(run, payload)]))
    return groups


def _evaluate_shares(evaluator: Any, task: EvaluationTask,
                     shares: Sequence[Sequence[Any]]) -> tuple[list[list[Case]], float]:
    """The cases of every share of waypoint sets, evaluated as one batch; and the seconds it took."""
    batch = [p for share in shares for p in share]
    t0 = time.perf_counter()
    cases = list(evaluator.evaluate(task, batch))
    seconds = time.perf_counter() - t0
    if len(cases) != len(batch):
        raise RuntimeError(f"the evaluator returned {len(cases)} cases for {len(batch)} waypoint sets")
    bounds = np.cumsum([0] + [len(share) for share in shares])
    return [cases[a:b] for a, b in zip(bounds[:-1], bounds[1:])], seconds


def _classify_members(runs: Sequence[_Run], evaluator: Any) -> None:
    """Classify the front members of the ``classify_cases="front"`` searches: their waypoint
    sets are simulated again, one batch per evaluation task (as :func:`_drive` groups them),
    this time with the classification; the searches' cases get those classes."""
    pending = [(run, run.unclassified_members()) for run in runs]
    for task, members in _by_task([(run, indices) for run, indices in pending if indices]):
        shares = [[run.recorder.cases[i].waypoints.array for i in indices] for run, indices in members]
        parts, _ = _evaluate_shares(evaluator, dataclasses.replace(task, classify=True), shares)
        for (run, indices), cases in zip(members, parts):
            run.recorder.classified(indices, cases)


def classify_all(result: SearchResult, vessel: Any, workers: Any = 1) -> SearchResult:
    """``result`` with every case classified: what ``classify_cases="all"`` would have given.

    For a result of ``classify_cases="front"`` or ``"none"``: the cases without leg
    classes are simulated again with ``vessel`` (the one the search ran, with its
    navigation: for the paper profile, the profile's vessel) and classified as the
    result's ``settings`` say; ``workers`` as :func:`run_search`'s.  Costs a
    simulation and a classification per such case.  A result whose cases are all
    classified is returned as it is.  Raises ``ValueError`` for a vessel of another
    name, or when a case simulated again gives other legs or objectives than in the
    search (the vessel is not the one the search ran).
    """
    missing = [i for i, c in enumerate(result.cases) if not c.leg_classes]
    if not missing:
        return result
    vessel = resolve_vessel(vessel)
    if vessel.name != result.vessel:
        raise ValueError(f"the result is a search on {result.vessel!r}; got the vessel {vessel.name!r}")
    task = task_from_settings(vessel, result.plan, result.settings, classify=True)
    evaluator, owned = make_evaluator(workers)
    try:
        again = list(evaluator.evaluate(task, [result.cases[i].waypoints.array for i in missing]))
    finally:
        if owned:
            evaluator.close()
    cases = list(result.cases)
    hint = (f"{vessel.name} is not the vessel this search ran (its navigation, or a depth rating the "
            f"search's profile lifted: pass profiles.get(...).vessel_for(vessel))")
    for i, case in zip(missing, again):
        cases[i] = _with_classes(cases[i], case, i, ValueError, hint)
    return dataclasses.replace(result, cases=tuple(cases),
                               settings={**result.settings, "classified": _CLASSIFIED["all"]})


def evaluator_facts(evaluator: Any) -> dict[str, Any]:
    """What a result's ``timing`` says of the evaluator: its ``backend`` and number of ``workers``.
    Read while the evaluator is open: a Dask client asks its scheduler, which a closed client cannot."""
    return {"backend": getattr(evaluator, "backend", type(evaluator).__name__),
            "workers": getattr(evaluator, "n_workers", None)}


def run_requests(requests: Sequence[SearchRequest], workers: Any = 1) -> list[SearchResult]:
    """The searches of ``requests`` (:class:`~pytest_wpgen.engine.request.SearchRequest`), driven in
    lockstep on one evaluator (``workers`` as :func:`run_search`'s); one result each, in order."""
    evaluator, owned = make_evaluator(workers)
    start = time.perf_counter()
    try:
        runs = [_Run(request, start) for request in requests]
        _drive(runs, evaluator)
        t0 = time.perf_counter()
        _classify_members(runs, evaluator)
        classify_seconds = time.perf_counter() - t0
        backend = evaluator_facts(evaluator)
    finally:
        if owned:
            evaluator.close()
    wall = time.perf_counter() - start
    return [run.result(run.timing(wall, classify_seconds, backend, len(runs))) for run in runs]


# ---- the public entry points -----------------------------------------------------------
def run_search(vessel: Any, strategy: str = approaches.DEFAULT, budget: int = 10_000,
               pop_size: int = approaches.POP_SIZE,
               seed: int | None = 0, workers: Any = 1,
               progress: Callable[[SearchProgress], Any] | None = None, *,
               plan: Any = None, delta: float | None = None,
               classifier: ClassifierSettings | None = None,
               unstable_denominator: str | None = None,
               profile: Any = None, classify_cases: bool | str = True,
               simulation_timeout: float | None = None) -> SearchResult:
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
        Dask scheduler address, or an :class:`~pytest_wpgen.engine.evaluate.Evaluator`.
        Each population is evaluated as one batch, split into one contiguous
        share per worker.  Results do not depend on it.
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
        :mod:`pytest_wpgen.engine.fitness` (default: the profile's).
    classify_cases : whose legs are classified: ``True`` / ``"all"`` (default) every
        case's, as it is evaluated; ``"front"`` only those of the cases a verdict
        reads, the front of all evaluations and the final population, simulated
        again after the search (the search itself is the same: its objectives do not
        need the classes; it saves the classification's share of an evaluation,
        a fifth to a third, less the front's second simulation); ``False`` / ``"none"`` nobody's (campaigns classify their
        fronts afterwards).  Unclassified cases have empty ``leg_classes``.
    simulation_timeout : seconds one simulation may take (None: no limit); a longer one
        is stopped and its case is diverged, with ``error`` saying it timed out
        (:func:`pytest_wpgen.engine.evaluate.timed_out`).

    Raises ``ValueError`` naming the value for bad arguments (unknown strategy or
    vessel, budget <= 0 or < pop_size, pop_size < 2, Δ <= 0, an infeasible plan).
    """
    request = SearchRequest.resolve(vessel, strategy, budget, pop_size, seed, progress, plan=plan, delta=delta,
                                    classifier=classifier, unstable_denominator=unstable_denominator,
                                    profile=profile, classify_cases=classify_cases,
                                    simulation_timeout=simulation_timeout)
    return run_requests([request], workers)[0]


def run_searches(searches: Sequence[Mapping[str, Any]], workers: Any = 1) -> list[SearchResult]:
    """Several searches at once, their populations evaluated together; one result each, in order.

    ``searches`` holds one mapping of :func:`run_search` keyword arguments per
    search (``vessel`` required; everything but ``workers``).  Every round, each
    search proposes its next population, and the populations of searches on the
    same vessel, plan and settings are simulated as one batch, so the vessel's
    lockstep loop runs more lanes at once and workers get larger shares.  Each
    result equals the ``run_search`` of its arguments (cases, fronts, final
    populations; only ``timing`` differs: its ``wall`` is the whole call's, and
    ``searches`` says how many searches ran together).

    Raises ``ValueError`` naming the search (``searches[i]``) and the value for bad arguments.
    """
    if isinstance(searches, Mapping) or not isinstance(searches, Sequence):
        raise ValueError(f"searches must be a sequence of run_search keyword mappings; got {searches!r}")
    requests = []
    for i, kwargs in enumerate(searches):
        if not isinstance(kwargs, Mapping):
            raise ValueError(f"searches[{i}] must be a mapping of run_search keyword arguments; got {kwargs!r}")
        if "vessel" not in kwargs:
            raise ValueError(f"searches[{i}] has no 'vessel'")
        if "workers" in kwargs:
            raise ValueError(f"searches[{i}]: workers are given to run_searches, not to each search")
        unknown = sorted(set(kwargs) - set(REQUEST_ARGUMENTS))
        if unknown:
            raise ValueError(f"searches[{i}]: unknown argument(s) {', '.join(map(repr, unknown))}; "
                             f"run_search takes {', '.join(REQUEST_ARGUMENTS)}")
        try:
            requests.append(SearchRequest.resolve(**kwargs))
        except ValueError as exc:
            raise ValueError(f"searches[{i}]: {exc}") from None
    return run_requests(requests, workers) if requests else []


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
              unstable_denominator: str, profile: Any, modified: list[str], classify: str) -> dict[str, Any]:
    from ..environment import versions

    navigation = vessel.navigation
    return _jsonable({
        "algorithm": "random search" if strategy == "random" else "NSGA-II (pymoo)",
        "delta": space.delta,
        "min_wp_distance": space.min_wp_distance,
        "max_depth": space.max_depth,
        "depth_bounds": space.depth_bounds,
        "profile": {**profile.to_dict(), "modified": modified},
        "classified": _CLASSIFIED[classify],
        "n_var": space.n_var,
        "encoding": "waypoint-major [x2, y2, (z2), ..., xN, yN, (zN)]; waypoint 1 fixed",
        "operators": None if strategy == "random" else {
            "crossover": "waypoint-wise SBX (one beta per waypoint)",
            "sbx_prob": SBX_PROB, "sbx_eta": SBX_ETA, "sbx_prob_waypoint": 0.5,
            "mutation": "polynomial, infeasible mutations not applied",
            "pm_eta": PM_ETA, "pm_prob_var": 1.0 / space.n_var,
            "selection": "binary tournament (rank, crowding)",
            "eliminate_duplicates": profile.eliminate_duplicates,
            "seeding": profile.seeding,
        },
        "classifier": classifier.to_dict(),
        "unstable_denominator": unstable_denominator,
        "vessel_h": vessel.h,
        "vessel_t_final": vessel.t_final,
        "navigation": dataclasses.asdict(navigation) if dataclasses.is_dataclass(navigation) else repr(navigation),
        # the vector path changes results in the last bits (vessels.kernel.vecmath): a run is reproducible on its own
        "versions": versions(),
    })
