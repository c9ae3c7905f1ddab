"""One search, resolved once: :class:`SearchRequest`.

Every entry point that starts a search -- :func:`~pytest_wpgen.run_search`,
:func:`~pytest_wpgen.run_searches`, a ``@wpgen.search`` test, ``wpgen search``, a campaign --
turns its arguments into a request here, and everything after reads the request: the vessel
under its profile and navigation, the search space around the plan, the evaluation task every
simulation of the search shares, the budget and the seed.  Nothing builds a vessel, a space or
a task of a search a second time.

A result file records its request's settings (``SearchResult.settings``); evaluating its waypoint
sets again needs only those (:func:`task_from_settings`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .. import profiles
from ..validation import integer
from ..vessels import Vessel, is_vessel
from ..vessels import check_vessel
from ..vessels import get as get_vessel
from . import approaches
from .classify import ClassifierSettings
from .evaluate import EvaluationTask
from .fitness import UNSTABLE_DENOMINATORS
from .space import SearchSpace

__all__ = ["SearchRequest", "CLASSIFY_CASES", "REQUEST_ARGUMENTS", "task_from_settings", "profile_from_settings",
           "vessel_from_settings", "resolve_vessel"]

#: What ``classify_cases`` accepts (True is ``"all"``, False is ``"none"``).
CLASSIFY_CASES = ("all", "front", "none")

#: The keyword arguments of one search (:func:`~pytest_wpgen.run_search`'s, but ``workers``).
REQUEST_ARGUMENTS = ("vessel", "strategy", "budget", "pop_size", "seed", "progress", "plan", "delta", "classifier",
                     "unstable_denominator", "profile", "classify_cases", "simulation_timeout")


@dataclass(frozen=True)
class SearchRequest:
    """One search's validated settings (build it with :meth:`resolve`).

    vessel : the vessel under the request's profile (a depth rating lifted for the paper's reading),
        with its navigation.
    space : the ±Δ box around the plan (:class:`~pytest_wpgen.engine.SearchSpace`).
    strategy, budget, pop_size, seed : the approach and its budget (simulations) and population.
    classifier, unstable_denominator : how legs are classified and fit_unstable divided.
    profile : the :class:`~pytest_wpgen.profiles.Profile`; ``modified`` names its settings the
        arguments overrode.
    classify : one of :data:`CLASSIFY_CASES`: whose legs the search classifies.
    simulation_timeout : seconds one simulation may take (None: no limit).
    progress : called with a :class:`~pytest_wpgen.engine.SearchProgress` after every batch.
    """

    vessel: Vessel
    space: SearchSpace
    strategy: str
    budget: int
    pop_size: int
    seed: int
    classifier: ClassifierSettings
    unstable_denominator: str
    profile: profiles.Profile
    modified: tuple[str, ...] = ()
    classify: str = "all"
    simulation_timeout: float | None = None
    progress: Callable[[Any], Any] | None = field(default=None, compare=False)

    @classmethod
    def resolve(cls, vessel: Any, strategy: str = approaches.DEFAULT, budget: int = 10_000,
                pop_size: int = approaches.POP_SIZE, seed: int | None = 0,
                progress: Callable[[Any], Any] | None = None, *, plan: Any = None, delta: float | None = None,
                classifier: ClassifierSettings | None = None, unstable_denominator: str | None = None,
                profile: Any = None, classify_cases: bool | str = True,
                simulation_timeout: float | None = None) -> "SearchRequest":
        """Validate one search's arguments (:func:`~pytest_wpgen.run_search`'s, but ``workers``).

        Raises ``ValueError`` naming the value (unknown strategy or vessel, budget <= 0 or <
        pop_size, pop_size < 2, Δ <= 0, an infeasible plan, ...).
        """
        approaches.get(strategy)                         # ValueError listing the known strategies
        classify = _classification(classify_cases)
        pop_size = integer("pop_size", pop_size, 2)
        budget = integer("budget", budget, 1)
        approaches.check_budget(budget, pop_size)
        seed = _resolve_seed(seed)
        if progress is not None and not callable(progress):
            raise ValueError(f"progress must be a callable or None; got {progress!r}")
        profile = profiles.get(profile)
        modified = tuple(name for name, value in (("classifier", classifier),
                                                  ("unstable_denominator", unstable_denominator))
                         if value is not None)
        if unstable_denominator is None:
            unstable_denominator = profile.unstable_denominator
        if unstable_denominator not in UNSTABLE_DENOMINATORS:
            raise ValueError(f"unknown unstable_denominator {unstable_denominator!r}; "
                             f"known: {', '.join(UNSTABLE_DENOMINATORS)}")
        if classifier is not None and not isinstance(classifier, ClassifierSettings):
            raise ValueError(f"classifier must be a ClassifierSettings; got {classifier!r}")
        vessel = profile.vessel_for(resolve_vessel(vessel))
        if classifier is None:
            classifier = profile.classifier_for(vessel.name)
        space = SearchSpace.for_vessel(vessel, plan=plan, delta=delta, depth_bounds=profile.depth_bounds)
        vessel.validate_plan(space.plan)
        if simulation_timeout is not None and not (isinstance(simulation_timeout, (int, float))
                                                   and not isinstance(simulation_timeout, bool)
                                                   and 0 < simulation_timeout < float("inf")):
            raise ValueError(f"simulation_timeout must be a positive number of seconds or None; "
                             f"got {simulation_timeout!r}")
        return cls(vessel, space, strategy, budget, pop_size, seed, classifier, unstable_denominator, profile,
                   modified, classify, simulation_timeout, progress)

    def task(self, classify: bool | None = None) -> EvaluationTask:
        """What every evaluation of the search shares; it classifies the legs as ``classify`` says
        (default: only a search that classifies ``"all"`` cases does, as it evaluates them)."""
        return EvaluationTask(vessel=self.vessel, plan=self.space.plan,
                              worst_dist=self.space.largest_distance(self.profile.distance),
                              classifier=self.classifier, unstable_denominator=self.unstable_denominator,
                              classify=self.classify == "all" if classify is None else classify,
                              simulation_timeout=self.simulation_timeout, distance=self.profile.distance,
                              min_span=self.profile.min_span)

    def with_progress(self, progress: Callable[[Any], Any] | None) -> "SearchRequest":
        """The same search reporting to ``progress``."""
        return replace(self, progress=progress)


def task_from_settings(vessel: Vessel, plan: Any, settings: Mapping[str, Any], classify: bool) -> EvaluationTask:
    """The evaluation task of a search on ``plan`` with ``vessel``, as its saved ``settings`` say
    (Δ, minWPdist and depth bounds for the worst distance, the classifier, the fit_unstable
    denominator and its span floor, fit_distWPs' form): what evaluating its waypoint sets again
    needs.  Results saved before a profile named the form and the floor used eq. 1 and 1 m."""
    space = SearchSpace.for_vessel(vessel, plan=plan, delta=settings["delta"],
                                   min_wp_distance=settings["min_wp_distance"],
                                   depth_bounds=settings.get("depth_bounds") or "plan-delta")
    profile = profile_from_settings(settings)
    return EvaluationTask(vessel=vessel, plan=space.plan, worst_dist=space.largest_distance(profile.distance),
                          classifier=ClassifierSettings.from_dict(settings["classifier"]),
                          unstable_denominator=settings["unstable_denominator"], classify=classify,
                          distance=profile.distance, min_span=profile.min_span)


def profile_from_settings(settings: Mapping[str, Any]) -> profiles.Profile:
    """The profile a saved search ran under (``settings["profile"]``); the default one for results saved
    before profiles were recorded, and the registered one of that name when the saved fields no longer
    make a profile (a field since removed)."""
    data = dict(settings.get("profile") or {})
    data.pop("modified", None)
    if not data:
        return profiles.get(None)
    try:
        return profiles.Profile.from_dict(data)
    except (TypeError, ValueError):
        return profiles.get(data.get("name")) if data.get("name") in profiles.names() else profiles.get(None)


def vessel_from_settings(name: str, settings: Mapping[str, Any]) -> Vessel:
    """The registered vessel ``name`` as a saved search with ``settings`` simulated it: under its profile
    (its navigation is the registered one; compare ``settings["navigation"]`` where it matters)."""
    return profile_from_settings(settings).vessel_for(get_vessel(name))


def resolve_vessel(vessel: Any) -> Vessel:
    """A registered name's vessel, or the vessel given (checked against the vessel contract)."""
    if isinstance(vessel, str):
        return get_vessel(vessel)
    if is_vessel(vessel):
        return check_vessel(vessel)
    raise ValueError(f"vessel must be a registered vessel name or a vessel (a Vessel or SimulatedVessel "
                     f"instance); got {vessel!r}")


def _classification(value: Any) -> str:
    """``classify_cases`` as one of :data:`CLASSIFY_CASES`."""
    if value is True or value is False:
        return "all" if value else "none"
    if isinstance(value, str) and value in CLASSIFY_CASES:
        return value
    raise ValueError(f"classify_cases must be True, False or one of {', '.join(map(repr, CLASSIFY_CASES))}; "
                     f"got {value!r}")


def _resolve_seed(seed: Any) -> int:
    if seed is None:
        return int(np.random.SeedSequence().entropy % (2 ** 32))
    return integer("seed", seed, 0)
