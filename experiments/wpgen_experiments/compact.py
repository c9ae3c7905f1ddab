"""The compact form of a search result: what a campaign keeps, small enough to commit.

A full :class:`~pytest_wpgen.SearchResult` keeps every evaluated case (~0.9 kB
each, ~9 MB per 10,000-evaluation run).  The report needs far less: the cases
on the run's two fronts (the archive's and PlatEMO's final population's) and
how the search converged.  :func:`compact_result` keeps

* ``members``: every case of the archive front, of the final population and of the
  front of the saved parent populations (with their index among the run's evaluations),
  summaries as in the full form;
* ``archive_front`` / ``final_population`` / ``final_front`` / ``saved_parents_front``:
  positions in ``members`` (``saved_parents_front`` is None in files made before it was kept);
* ``extremes``: the largest fit_distWPs and fit_unstable over every evaluation and over the
  saved parent populations (the authors' hypervolume divides by the largest of all saved
  individuals), None in older files;
* ``classes``: the members' leg classes under every registered profile's
  classifier (and the run's own), from re-simulating them — the objectives do
  not depend on the classifier, so one campaign answers RQ3 under every profile;
* ``history``: per generation (``pop_size`` evaluations), columns of the number
  of evaluations, the archive front's size and its hypervolume in a fixed frame
  (``dist / max_distance``, ``-unstable / unstable_bound``, reference (1, 0)),
  the diverged cases so far, the best fit_distWPs and fit_unstable;
* the run's identity (vessel, approach, budget, population, seed, plan), its
  settings (profile included) and timing.

Files carry ``format`` :data:`COMPACT_FORMAT`.  :func:`result_members` gives the
same members (and classes) for a full result, so the report reads both forms alike.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pytest_wpgen.engine.request import profile_from_settings, vessel_from_settings
from pytest_wpgen.files import atomic_write_text, read_json

__all__ = ["COMPACT_FORMAT", "RESULT_FORMS", "CompactResult", "FullResult", "compact_result", "full_result",
           "member_classes", "convergence_history", "history_frame"]

#: The ``format`` tag of a compact result file.
COMPACT_FORMAT = "pytest-wpgen/search-result-compact/1"
#: What a campaign writes per task: the compact form (default) or every case.
RESULT_FORMS = ("compact", "full")


# ---- classification of front members, under every profile ------------------------------------
def _simulated(vessel: Any, cases: Sequence[Any], stop_at_last_waypoint: bool, noise_seed: int | None = None,
               t_final: float | None = None):
    """``(index, full trajectory)`` of each non-diverged case, simulated in lockstep calls of
    :func:`~pytest_wpgen.engine.evaluate.lane_groups` (each lane is what ``simulate`` gives with that
    ``noise_seed`` and ``t_final``)."""
    from pytest_wpgen.engine.evaluate import lane_groups
    from pytest_wpgen.vessels import Vessel
    from pytest_wpgen.vessels.kernel import vector_width

    alive = [i for i, case in enumerate(cases) if not case.diverged]
    # only the options asked for: a vessel of one's own need not take them
    given = {k: v for k, v in (("noise_seed", noise_seed), ("t_final", t_final)) if v is not None}
    if not hasattr(vessel, "simulate_batch"):             # a vessel of one's own: one run at a time
        for i in alive:
            yield i, vessel.simulate(cases[i].waypoints, stop_at_last_waypoint=stop_at_last_waypoint, **given)
        return
    plans = [cases[i].waypoints for i in alive]
    for group in lane_groups(plans, vector_width(), getattr(vessel, "call_lanes", Vessel.call_lanes)):
        options = dict(given)
        if "noise_seed" in options:
            options["noise_seeds"] = [options.pop("noise_seed")] * len(group)
        runs = vessel.simulate_batch([plans[k] for k in group], stop_at_last_waypoint=stop_at_last_waypoint,
                                     **options)
        for k, trajectory in sorted(zip(group, runs), key=lambda pair: pair[0]):
            yield alive[k], trajectory


def member_classes(vessel: Any, cases: Sequence[Any], settings: Mapping[str, Any],
                   profile_names: Sequence[str] | None = None,
                   noise_seed: int | None = None, t_final: float | None = None) -> dict[str, list[tuple[str, ...]]]:
    """Leg classes of ``cases`` under each profile's classifier and the run's own (key ``"run"``).

    The cases are re-simulated once with ``vessel`` (as the run simulated them; in
    lockstep calls) and classified as one batch per classifier.  A diverged case (in
    the search) is missing on every leg.  With a ``noise_seed`` each case is simulated
    with the MSS script's noise on, every case with the same draws (the vessel's
    ``simulate(noise_seed=...)``); a case that diverges then is missing on every leg too.
    ``t_final`` (s) replaces the vessel's simulated time (the MSS script's by default).
    """
    from pytest_wpgen import profiles
    from pytest_wpgen.engine.classify import ClassifierSettings, LaneRecord, classify_lanes

    names = tuple(profiles.names() if profile_names is None else profile_names)
    classifiers = {name: profiles.get(name).classifier_for(vessel.name) for name in names}
    saved = settings.get("classifier")
    classifiers["run"] = ClassifierSettings.from_dict(saved) if isinstance(saved, Mapping) \
        else profile_from_settings(settings).classifier_for(vessel.name)
    wanted = sorted({s for c in classifiers.values() for s in c.signals})
    # the authors' leg split looks for the last waypoint within R_switch: run on past the switch
    run_on = any(c.leg_split == "r-switch" for c in classifiers.values())
    lanes, alive = [], []
    for i, trajectory in _simulated(vessel, cases, stop_at_last_waypoint=not run_on, noise_seed=noise_seed,
                                    t_final=t_final):
        if trajectory.diverged:
            continue
        lanes.append(LaneRecord.from_trajectory(trajectory, wanted))
        alive.append(i)
    out: dict[str, list[tuple[str, ...]]] = {}
    for name, classifier in classifiers.items():
        classes = [("missing",) * (c.waypoints.n - 1) for c in cases]
        for i, got in zip(alive, classify_lanes(lanes, classifier, vessel.r_switch)):
            classes[i] = got
        out[name] = classes
    return out


# ---- convergence ------------------------------------------------------------------------------
def history_frame(settings: Mapping[str, Any], plan: Any) -> dict[str, float]:
    """The fixed normalisation of a run's per-generation hypervolume (see the module doc).

    ``dist_scale``: the space's largest fit_distWPs (m); ``unstable_scale``: the
    largest fit_unstable a run of ``t_final / h`` samples can reach (all samples
    on the shortest plan leg, or on a 1 m span under the switch denominator).
    """
    from pytest_wpgen.engine.fitness import MIN_SPAN
    from pytest_wpgen.engine.space import SearchSpace
    from pytest_wpgen.waypoints import Waypoints

    plan = Waypoints(plan)
    space = SearchSpace(plan=plan, delta=settings["delta"], min_wp_distance=settings["min_wp_distance"],
                        max_depth=settings.get("max_depth"), depth_bounds=settings.get("depth_bounds", "plan-delta"))
    samples = float(settings["vessel_t_final"]) / float(settings["vessel_h"]) + 1.0
    span = MIN_SPAN if settings.get("unstable_denominator") == "switch" else float(np.min(plan.leg_lengths))
    return {"dist_scale": space.max_distance, "unstable_scale": samples / span, "reference": [1.0, 0.0]}


def convergence_history(cases: Sequence[Any], pop_size: int, frame: Mapping[str, Any]) -> dict[str, list]:
    """Per-generation columns of the archive front's growth (batches of ``pop_size`` cases, in order)."""
    from pytest_wpgen.engine.result import non_dominated
    from pytest_wpgen.engine.hypervolume import hypervolume_2d

    front: list[int] = []
    n_diverged = 0
    columns: dict[str, list] = {"evaluations": [], "front_size": [], "hv": [], "diverged": [],
                                "best_dist": [], "best_unstable": []}
    dist = np.array([c.dist for c in cases], dtype=float)
    unstable = np.array([c.unstable for c in cases], dtype=float)
    diverged = np.array([c.diverged for c in cases], dtype=bool)
    for start in range(0, len(cases), pop_size):
        stop = min(start + pop_size, len(cases))
        n_diverged += int(diverged[start:stop].sum())
        candidates = np.array(front + list(range(start, stop)), dtype=np.int64)
        keep = non_dominated(dist[candidates], unstable[candidates], ~diverged[candidates])
        front = [int(candidates[k]) for k in keep]
        points = np.column_stack((dist[front] / frame["dist_scale"], -unstable[front] / frame["unstable_scale"]))
        columns["evaluations"].append(stop)
        columns["front_size"].append(len(front))
        columns["hv"].append(float(f"{hypervolume_2d(points, frame['reference']):.6g}"))
        columns["diverged"].append(n_diverged)
        columns["best_dist"].append(float(f"{dist[front].min():.6g}") if front else None)
        columns["best_unstable"].append(float(f"{unstable[front].max():.6g}") if front else None)
    return columns


# ---- the compact result ------------------------------------------------------------------------
@dataclass(frozen=True)
class CompactResult:
    """A search result reduced to its fronts, their classes under every profile, and its convergence."""

    vessel: str
    strategy: str
    budget: int
    pop_size: int
    seed: int
    plan: Any
    members: tuple[Any, ...]
    member_index: tuple[int, ...]
    archive_front: tuple[int, ...]
    final_population: tuple[int, ...]
    final_front: tuple[int, ...]
    classes: Mapping[str, tuple[tuple[str, ...], ...]]
    history: Mapping[str, list]
    history_frame: Mapping[str, Any]
    n_evaluations: int
    n_diverged: int
    settings: Mapping[str, Any]
    timing: Mapping[str, Any] = field(default_factory=dict, compare=False)
    saved_parents_front: tuple[int, ...] | None = None
    extremes: Mapping[str, tuple[float, float]] | None = None

    def front_of(self, kind: str) -> tuple[Any, ...]:
        """The cases of the ``"archive"``, ``"final-population"`` or ``"saved-parents"`` front
        (by increasing dist)."""
        return tuple(self.members[i] for i in self._positions(kind))

    def classes_of(self, kind: str, profile: str) -> tuple[tuple[str, ...], ...]:
        """The leg classes of that front's cases under ``profile``'s classifier (``"run"``: the run's own)."""
        if profile not in self.classes:
            raise KeyError(f"no classes under profile {profile!r}; stored: {', '.join(self.classes)}")
        return tuple(self.classes[profile][i] for i in self._positions(kind))

    def _positions(self, kind: str) -> tuple[int, ...]:
        if kind == "archive":
            return self.archive_front
        if kind == "final-population":
            return self.final_front
        if kind == "saved-parents":
            if self.saved_parents_front is None:
                raise ValueError("this compact result was made before the saved parent populations' front was "
                                 "kept: its saved-parents front is unknown")
            return self.saved_parents_front
        raise ValueError(f"unknown front {kind!r}; known: final-population, archive, saved-parents")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready content."""
        return {
            "format": COMPACT_FORMAT, "vessel": self.vessel, "strategy": self.strategy, "budget": self.budget,
            "pop_size": self.pop_size, "seed": self.seed, "plan": self.plan.tolist(),
            "n_evaluations": self.n_evaluations, "n_diverged": self.n_diverged,
            "settings": dict(self.settings), "timing": dict(self.timing),
            "members": [_lean_case(c) for c in self.members], "member_index": list(self.member_index),
            "archive_front": list(self.archive_front), "final_population": list(self.final_population),
            "final_front": list(self.final_front),
            **({} if self.saved_parents_front is None else {"saved_parents_front": list(self.saved_parents_front)}),
            **({} if self.extremes is None else {"extremes": {k: list(v) for k, v in self.extremes.items()}}),
            "classes": {k: ["".join(x[0].upper() for x in t) for t in v] for k, v in self.classes.items()},
            "history_frame": dict(self.history_frame), "history": dict(self.history),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "CompactResult":
        """Inverse of :meth:`to_dict`; ``ValueError`` for another format."""
        from pytest_wpgen.engine.result import Case
        from pytest_wpgen.waypoints import Waypoints

        if data.get("format") != COMPACT_FORMAT:
            raise ValueError(f"not a compact pytest-wpgen result (format {data.get('format')!r}, "
                             f"expected {COMPACT_FORMAT!r})")
        names = {"S": "stable", "U": "unstable", "M": "missing"}
        run = data["classes"]["run"]
        return cls(
            vessel=str(data["vessel"]), strategy=str(data["strategy"]), budget=int(data["budget"]),
            pop_size=int(data["pop_size"]), seed=int(data["seed"]), plan=Waypoints(data["plan"]),
            members=tuple(Case.from_dict({"switch_times": [], "switch_positions": [], **c,
                                          "leg_classes": [names[ch] for ch in run[k]]})
                          for k, c in enumerate(data["members"])),
            member_index=tuple(int(i) for i in data["member_index"]),
            archive_front=tuple(int(i) for i in data["archive_front"]),
            final_population=tuple(int(i) for i in data["final_population"]),
            final_front=tuple(int(i) for i in data["final_front"]),
            classes={k: tuple(tuple(names[ch] for ch in t) for t in v) for k, v in data["classes"].items()},
            history=dict(data["history"]), history_frame=dict(data["history_frame"]),
            n_evaluations=int(data["n_evaluations"]), n_diverged=int(data["n_diverged"]),
            settings=dict(data["settings"]), timing=dict(data.get("timing") or {}),
            saved_parents_front=None if data.get("saved_parents_front") is None
            else tuple(int(i) for i in data["saved_parents_front"]),
            extremes=None if data.get("extremes") is None
            else {str(k): (float(v[0]), float(v[1])) for k, v in data["extremes"].items()},
        )

    def save(self, path: str | os.PathLike) -> Path:
        """Write the result as JSON, atomically."""
        return atomic_write_text(path, json.dumps(self.to_dict(), allow_nan=False, separators=(",", ":")))

    @classmethod
    def load(cls, path: str | os.PathLike) -> "CompactResult":
        """Read a file written by :meth:`save`."""
        return cls.from_dict(read_json(path))


def _lean_case(case: Any) -> dict[str, Any]:
    """A case's summary without its switch times and positions (re-simulation gives them back) and
    without its leg classes (they are the ``"run"`` entry of ``classes``).

    Coordinates keep every bit (JSON writes a float's shortest exact repr): a plan that just
    grazes a switching circle near T_final switches or not on a change in the 11th digit, so a
    rounded waypoint need not give back the stored legs and objectives (``wpgen verify``)."""
    d = case.to_dict()
    for key in ("switch_times", "switch_positions", "leg_classes"):
        d.pop(key)
    d["waypoints"] = [[float(v) for v in p] for p in d["waypoints"]]
    if not d["error"]:
        d.pop("error")
    return d


def compact_result(result: Any, vessel: Any = None, profile_names: Sequence[str] | None = None) -> CompactResult:
    """The :class:`CompactResult` of a full :class:`~pytest_wpgen.SearchResult`.

    ``vessel``: the vessel the run simulated (default: rebuilt from the result:
    the registry's vessel with the run's profile applied).  The members are
    re-simulated to classify them under every profile (``profile_names``,
    default all registered); their ``leg_classes`` are the run's own classes.
    """
    import dataclasses

    if vessel is None:
        vessel = vessel_from_settings(result.vessel, result.settings)
    archive = list(result.archive_front_indices)
    final_pop = list(result.final_population)
    final_front = list(result.final_front_indices)
    saved_front = list(result.front_indices_of("saved-parents")) if result.saved_parents else None
    index = sorted(set(archive) | set(final_pop) | set(saved_front or ()))
    where = {case_index: k for k, case_index in enumerate(index)}
    cases = [result.cases[i] for i in index]
    classes = member_classes(vessel, cases, result.settings, profile_names)
    members = tuple(dataclasses.replace(c, leg_classes=tuple(classes["run"][k])) for k, c in enumerate(cases))
    frame = history_frame(result.settings, result.plan)
    return CompactResult(
        vessel=result.vessel, strategy=result.strategy, budget=result.budget, pop_size=result.pop_size,
        seed=result.seed, plan=result.plan, members=members, member_index=tuple(index),
        archive_front=tuple(where[i] for i in archive), final_population=tuple(where[i] for i in final_pop),
        final_front=tuple(where[i] for i in final_front),
        classes={k: tuple(tuple(t) for t in v) for k, v in classes.items()},
        history=convergence_history(result.cases, result.pop_size, frame), history_frame=frame,
        n_evaluations=result.n_evaluations, n_diverged=sum(bool(c.diverged) for c in result.cases),
        settings=dict(result.settings), timing=dict(result.timing),
        saved_parents_front=None if saved_front is None else tuple(where[i] for i in saved_front),
        extremes=_extremes(result),
    )


def _extremes(result: Any) -> dict[str, tuple[float, float]]:
    """(largest fit_distWPs, largest fit_unstable) over the non-diverged cases of every evaluation
    (``"all"``) and of the saved parent populations (``"saved-parents"``, when recorded)."""
    def largest(indices: Sequence[int]) -> tuple[float, float]:
        alive = [result.cases[i] for i in indices if not result.cases[i].diverged]
        return (max((c.dist for c in alive), default=0.0), max((c.unstable for c in alive), default=0.0))

    out = {"all": largest(range(len(result.cases)))}
    if result.saved_parents:
        out["saved-parents"] = largest(result.saved_parents)
    return out


@dataclass(frozen=True)
class FullResult:
    """A full search result (every case) with its front members' classes under every profile.

    Written as the :class:`~pytest_wpgen.SearchResult` JSON plus ``member_index``
    (indices of the front members among ``cases``) and ``member_classes``
    (profile -> their path types as letters, S/U/M); cases off the fronts keep
    the classes the search gave them (none when it classified nothing).
    """

    result: Any
    member_index: tuple[int, ...]
    classes: Mapping[str, tuple[tuple[str, ...], ...]]

    @property
    def timing(self) -> Mapping[str, Any]:
        return self.result.timing

    def to_dict(self) -> dict[str, Any]:
        d = self.result.to_dict()
        d["member_index"] = list(self.member_index)
        d["member_classes"] = {k: ["".join(x[0].upper() for x in t) for t in v] for k, v in self.classes.items()}
        return d


def full_result(result: Any, compact: CompactResult) -> FullResult:
    """The full form of ``result``, its front members' classes taken from ``compact``."""
    import dataclasses

    cases = list(result.cases)
    for k, i in enumerate(compact.member_index):
        cases[i] = dataclasses.replace(cases[i], leg_classes=compact.members[k].leg_classes)
    return FullResult(result=dataclasses.replace(result, cases=tuple(cases)), member_index=compact.member_index,
                      classes=compact.classes)
