"""What a search returns: one :class:`Case` per evaluation and the :class:`SearchResult`.

A case is a *summary* of one simulation (objectives, per-leg sample counts,
leg classes, switch times and positions), never the trajectory: simulations
are deterministic, so re-simulating ``case.waypoints`` gives the trajectory back
exactly.  Both types are frozen and round-trip through JSON
(``SearchResult.save`` / ``SearchResult.load``).
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..files import atomic_write_text, parse_json
from ..waypoints import Waypoints

__all__ = ["Case", "SearchResult", "non_dominated", "RESULT_FORMAT"]

#: The ``format`` tag of a saved result; the integer after the slash is its version.
RESULT_FORMAT = "pytest-wpgen/search-result/1"


@dataclass(frozen=True)
class Case:
    """One evaluated waypoint set.

    waypoints : the modified set W_m (m, NED; first waypoint = the plan's).
    dist : fit_distWPs (m), minimised.
    unstable : fit_unstable (samples / m with the paper's denominator), maximised.
    leg_counts : samples on each of the N-1 legs (the paper's |sp_i|).
    leg_classes : ``"stable" | "unstable" | "missing"`` per leg; the path type.
        Empty for a case the search did not classify (``run_search(classify_cases=...)``
        ``"front"``: cases off the front and out of the final population; ``"none"``).
    switch_times : times (s) at which the guidance switched to the next waypoint.
    switch_positions : vessel positions (m, same D as the waypoints) at those switches.
    reached_all : the last waypoint became active.
    diverged : the simulation blew up (or raised); the case then has the worst
        objectives (``dist`` = the space's largest distance, ``unstable`` = 0)
        and every leg ``"missing"``; counts and switches are those logged before
        the blow-up.
    error : the exception message when the simulator raised, else "".
    """

    waypoints: Waypoints
    dist: float
    unstable: float
    leg_counts: tuple[int, ...]
    leg_classes: tuple[str, ...]
    switch_times: tuple[float, ...]
    switch_positions: tuple[tuple[float, ...], ...]
    reached_all: bool
    diverged: bool
    error: str = ""

    @property
    def path_type(self) -> tuple[str, ...]:
        """The tuple of leg classes."""
        return self.leg_classes

    @property
    def objectives(self) -> tuple[float, float]:
        """``(dist, unstable)``."""
        return (self.dist, self.unstable)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {
            "waypoints": self.waypoints.tolist(),
            "dist": self.dist,
            "unstable": self.unstable,
            "leg_counts": list(self.leg_counts),
            "leg_classes": list(self.leg_classes),
            "switch_times": list(self.switch_times),
            "switch_positions": [list(p) for p in self.switch_positions],
            "reached_all": self.reached_all,
            "diverged": self.diverged,
            "error": self.error,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Case":
        """Inverse of :meth:`to_dict`."""
        return cls(
            waypoints=Waypoints(data["waypoints"]),
            dist=float(data["dist"]),
            unstable=float(data["unstable"]),
            leg_counts=tuple(int(c) for c in data["leg_counts"]),
            leg_classes=tuple(str(c) for c in data["leg_classes"]),
            switch_times=tuple(float(t) for t in data["switch_times"]),
            switch_positions=tuple(tuple(float(v) for v in p) for p in data["switch_positions"]),
            reached_all=bool(data["reached_all"]),
            diverged=bool(data["diverged"]),
            error=str(data.get("error", "")),
        )


def non_dominated(dist: Sequence[float], unstable: Sequence[float],
                  valid: Sequence[bool] | None = None) -> np.ndarray:
    """Indices of the non-dominated points (minimise dist, maximise unstable), by increasing dist.

    Of several points with identical objectives only the first (lowest index)
    is kept; points with ``valid`` False (diverged cases) are ignored.  O(n log n).
    """
    d = np.asarray(dist, dtype=np.float64)
    u = np.asarray(unstable, dtype=np.float64)
    idx = np.arange(d.size)
    if valid is not None:
        keep = np.asarray(valid, dtype=bool)
        d, u, idx = d[keep], u[keep], idx[keep]
    order = np.lexsort((idx, -u, d))          # dist asc, then unstable desc, then index asc
    best = -np.inf
    out = []
    for k in order:
        if u[k] > best:
            out.append(idx[k])
            best = u[k]
    return np.asarray(out, dtype=np.int64)


@dataclass(frozen=True)
class SearchResult:
    """The outcome of :func:`pytest_wpgen.run_search`.

    cases : every evaluated case, in evaluation order (batches of ``pop_size``).
    final_population : indices into ``cases`` of the last NSGA-II population
        (random search: of the front).
    saved_parents : indices into ``cases`` of the union of the parent populations the
        authors' ``WPgen.m`` saves: the initial population and the population before every
        later selection, the final one excluded (random search: every case); empty in
        results saved before it was recorded.
    settings : everything else needed to repeat the run (Δ, minWPdist, operator
        parameters, classifier, fitness variant, vessel navigation, versions).
    timing : wall-clock seconds (``wall``, ``evaluate``: waiting for simulations,
        ``search``: the rest) and the backend; not compared by ``==``.
    """

    vessel: str
    strategy: str
    budget: int
    pop_size: int
    seed: int
    plan: Waypoints
    cases: tuple[Case, ...]
    final_population: tuple[int, ...]
    settings: Mapping[str, Any]
    timing: Mapping[str, Any] = field(default_factory=dict, compare=False)
    saved_parents: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        for name in ("final_population", "saved_parents"):
            outside = [i for i in getattr(self, name) if not 0 <= i < len(self.cases)]
            if outside:
                raise ValueError(f"{name} index {outside[0]} is not one of the {len(self.cases)} cases")

    @property
    def n_evaluations(self) -> int:
        """Number of evaluated cases (== budget)."""
        return len(self.cases)

    @property
    def front_kind(self) -> str:
        """Which front :attr:`front` is: the profile's (``settings["profile"]["front"]``), one of
        :data:`pytest_wpgen.profiles.FRONTS`; ``"archive"`` for results saved before profiles."""
        return (self.settings.get("profile") or {}).get("front", "archive")

    @property
    def front_indices(self) -> tuple[int, ...]:
        """Indices into ``cases`` of :attr:`front`, by increasing dist."""
        return self.front_indices_of(self.front_kind)

    def front_indices_of(self, kind: str) -> tuple[int, ...]:
        """Indices into ``cases`` of the front of ``kind`` (:data:`pytest_wpgen.profiles.FRONTS`), by
        increasing dist; ``ValueError`` for an unknown kind, or ``"saved-parents"`` of a result that
        did not record its saved parent populations."""
        if kind == "archive":
            return self.archive_front_indices
        if kind == "final-population":
            return self.final_front_indices
        if kind == "saved-parents":
            if not self.saved_parents:
                raise ValueError("this result does not record the parent populations a search saved (made before "
                                 "they were recorded): its saved-parents front is unknown")
            return self._front_among(self.saved_parents)
        raise ValueError(f"unknown front {kind!r}; known: final-population, archive, saved-parents")

    @property
    def front(self) -> tuple[Case, ...]:
        """The search's Pareto front as its profile reads it (:attr:`front_kind`): PlatEMO's final-population
        front under both of the method's profiles.  :attr:`archive_front` is the front of every evaluation."""
        return tuple(self.cases[i] for i in self.front_indices)

    @property
    def archive_front_indices(self) -> tuple[int, ...]:
        """Indices into ``cases`` of the non-dominated, non-diverged cases of every evaluation, by increasing dist."""
        return tuple(int(i) for i in non_dominated(
            [c.dist for c in self.cases], [c.unstable for c in self.cases],
            [not c.diverged for c in self.cases]))

    @property
    def archive_front(self) -> tuple[Case, ...]:
        """The non-dominated cases over the whole run (by increasing dist): the archive front."""
        return tuple(self.cases[i] for i in self.archive_front_indices)

    @property
    def final_front_indices(self) -> tuple[int, ...]:
        """Indices into ``cases`` of the non-dominated, non-diverged members of the final population
        (PlatEMO's front, which the paper's NSGA-II runs reported), by increasing dist."""
        return self._front_among(self.final_population)

    def _front_among(self, indices: Sequence[int]) -> tuple[int, ...]:
        """The non-dominated, non-diverged cases among ``indices``, by increasing dist."""
        members = list(indices)
        keep = non_dominated([self.cases[i].dist for i in members], [self.cases[i].unstable for i in members],
                             [not self.cases[i].diverged for i in members])
        return tuple(int(members[k]) for k in keep)

    @property
    def final_front(self) -> tuple[Case, ...]:
        """PlatEMO's front: the non-dominated members of the final population (random search: the archive's)."""
        return tuple(self.cases[i] for i in self.final_front_indices)

    def front_of(self, kind: str | None = None) -> tuple[Case, ...]:
        """The front of ``kind`` — ``"final-population"``, ``"archive"`` or ``"saved-parents"``
        (None: the profile's choice)."""
        return tuple(self.cases[i] for i in self.front_indices_of(self.front_kind if kind is None else kind))

    # ---- JSON ------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready content (see :meth:`save`)."""
        return {
            "format": RESULT_FORMAT,
            "vessel": self.vessel,
            "strategy": self.strategy,
            "budget": self.budget,
            "pop_size": self.pop_size,
            "seed": self.seed,
            "plan": self.plan.tolist(),
            "settings": dict(self.settings),
            "timing": dict(self.timing),
            "final_population": list(self.final_population),
            "saved_parents": list(self.saved_parents),
            "front": list(self.front_indices),                 # the profile's (front_kind)
            "archive_front": list(self.archive_front_indices),
            "cases": [c.to_dict() for c in self.cases],
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "SearchResult":
        """Inverse of :meth:`to_dict`; raises ``ValueError`` for another format."""
        fmt = data.get("format")
        if fmt != RESULT_FORMAT:
            raise ValueError(f"not a pytest-wpgen search result (format {fmt!r}, expected {RESULT_FORMAT!r})")
        return cls(
            vessel=str(data["vessel"]),
            strategy=str(data["strategy"]),
            budget=int(data["budget"]),
            pop_size=int(data["pop_size"]),
            seed=int(data["seed"]),
            plan=Waypoints(data["plan"]),
            cases=tuple(Case.from_dict(c) for c in data["cases"]),
            final_population=tuple(int(i) for i in data["final_population"]),
            settings=dict(data["settings"]),
            timing=dict(data.get("timing", {})),
            saved_parents=tuple(int(i) for i in data.get("saved_parents", ())),
        )

    def save(self, path: str | os.PathLike) -> Path:
        """Write the result as JSON (atomically: a temporary file, then a rename); returns the path."""
        return atomic_write_text(path, json.dumps(self.to_dict(), allow_nan=False))

    @classmethod
    def load(cls, path: str | os.PathLike) -> "SearchResult":
        """Read a result written by :meth:`save`."""
        with open(path, encoding="utf-8") as f:
            try:
                data = parse_json(f.read())
            except json.JSONDecodeError as exc:
                raise ValueError(f"{path} is not a JSON search result: {exc}") from None
        return cls.from_dict(data)
