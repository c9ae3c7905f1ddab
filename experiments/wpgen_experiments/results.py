"""Reading a campaign folder: which result files are usable, and why the others are not.

:func:`load_campaign` walks every file under the folder (except the manifest
and the report's own output folder) and keeps a :class:`RunSummary` for each
usable search result.  Everything else becomes a :class:`Skipped` entry with a
reason a person understands:

* partial writes (``*.tmp`` left by an interrupted save) and files the runner
  set aside (``*.bad``);
* foreign files: not JSON, not a pytest-wpgen search result, malformed;
* incomplete runs (fewer evaluations than their budget);
* runs whose settings differ from the campaign's: budget or population size
  other than the manifest's, or search settings (Δ, minWPdist, classifier,
  fitness variant, navigation, plan, ...) other than those of the majority of
  the vessel's runs; operator settings are compared within an approach;
* duplicates (same vessel, approach and seed as a file already kept);
* with ``by_definition``, runs whose recorded profile definition is no registered profile's
  (a run under an earlier definition of a name that no profile has now);
* runs with no feasible case (every simulation diverged: no front, no hypervolume).
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
from collections import Counter, defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pytest_wpgen.engine import approaches
from pytest_wpgen.files import TMP_SUFFIX, read_json
from pytest_wpgen.validation import file_name_part
from .campaign import MANIFEST_NAME, load_manifest

__all__ = ["RunSummary", "Skipped", "CampaignData", "load_campaign", "reading_of", "summarise_result",
           "summarise_result_json", "read_result_json"]

#: Settings keys that legitimately differ between approaches (compared within an approach only).
_PER_APPROACH_KEYS = ("algorithm", "operators")
#: Settings keys not compared at all (software versions).
_IGNORED_KEYS = ("versions",)

_RUN_INDEX = re.compile(r"run-(\d+)\.json$")


@dataclass(frozen=True)
class RunSummary:
    """What the report needs of one search result.

    file : path relative to the campaign folder.
    run : run index parsed from ``run-NNN.json`` (None for other names).
    profile : the profile the search ran under.
    front : the archive front: the non-dominated, non-diverged cases of all
        evaluations (by increasing fit_distWPs).
    final_front : PlatEMO's front: the non-dominated members of the final population.
    classes : ``(front kind, classifier)`` -> the path types of that front's cases, the
        classifier being a profile name or ``"run"`` (the run's own); a compact
        result has every registered profile's, a full one at least the run's.
    n_waypoints : N of the plan.
    n_cases / n_diverged : evaluations / of which diverged.
    wall : seconds the search took (nan when not recorded); with ``searches`` > 1 the wall
        time of the searches that ran together, in one batch per generation.
    searches : how many searches ran together (``run_searches``, a campaign's ``share``).
    plan : the original waypoints; settings : the search settings as saved.
    """

    file: str
    vessel: str
    approach: str
    seed: int
    budget: int
    pop_size: int
    run: int | None
    n_waypoints: int
    front: tuple[Any, ...]
    n_cases: int
    n_diverged: int
    wall: float
    searches: int = 1
    plan: Any = field(repr=False, default=None)
    settings: Mapping[str, Any] = field(repr=False, default_factory=dict)
    shared_settings: str = field(repr=False, default="")
    approach_settings: str = field(repr=False, default="")
    profile: str = "paper"          # runs saved before profiles were recorded ran the paper's reading
    final_front: tuple[Any, ...] = field(repr=False, default=())
    classes: Mapping[tuple[str, str], tuple[tuple[str, ...], ...]] = field(repr=False, default_factory=dict)
    history: Mapping[str, Any] = field(repr=False, default_factory=dict)
    result_form: str = "full"
    saved_parents_front: tuple[Any, ...] | None = field(repr=False, default=None)
    extremes: Mapping[str, tuple[float, float]] | None = field(repr=False, default=None)

    def front_of(self, kind: str) -> tuple[Any, ...]:
        """The ``"archive"``, ``"final-population"`` or ``"saved-parents"`` front (``ValueError`` for
        the last in a file made before it was kept)."""
        if kind == "archive":
            return self.front
        if kind == "final-population":
            return self.final_front
        if kind == "saved-parents":
            if self.saved_parents_front is None:
                raise ValueError(f"{self.file}: made before the saved parent populations were recorded: "
                                 f"its saved-parents front is unknown")
            return self.saved_parents_front
        raise ValueError(f"unknown front {kind!r}; known: final-population, archive, saved-parents")

    def points_of(self, kind: str) -> np.ndarray:
        """(k, 2) minimisation-form objectives of the ``kind`` front."""
        from pytest_wpgen.engine.hypervolume import minimisation_form

        front = self.front_of(kind)
        return minimisation_form([c.dist for c in front], [c.unstable for c in front])

    def path_types(self, kind: str, classifier: str = "run") -> tuple[tuple[str, ...], ...] | None:
        """The path types of the ``kind`` front under ``classifier`` (None when not stored)."""
        if classifier == self.profile and (kind, classifier) not in self.classes:
            classifier = "run"
        return self.classes.get((kind, classifier))

    @property
    def classifiers(self) -> tuple[str, ...]:
        """The classifiers whose classes are stored (profile names, ``"run"``)."""
        return tuple(sorted({c for _, c in self.classes}))

    @property
    def front_points(self) -> np.ndarray:
        """(k, 2) minimisation-form objectives ``(fit_distWPs m, -fit_unstable)`` of the front."""
        from pytest_wpgen.engine.hypervolume import minimisation_form

        return minimisation_form([c.dist for c in self.front], [c.unstable for c in self.front])

    @property
    def front_path_types(self) -> tuple[tuple[str, ...], ...]:
        """The leg classes of every front solution."""
        return tuple(tuple(c.leg_classes) for c in self.front)


@dataclass(frozen=True)
class Skipped:
    """A file (relative to the campaign folder) the report did not use, and why."""

    file: str
    reason: str


@dataclass(frozen=True)
class CampaignData:
    """The usable runs of a campaign folder, what was skipped, and the manifest (if any)."""

    folder: Path
    runs: tuple[RunSummary, ...]
    skipped: tuple[Skipped, ...]
    manifest: Mapping[str, Any] | None = None
    #: file -> why its run is read as another profile than the one its file names (``by_definition``)
    relabelled: Mapping[str, str] = field(default_factory=dict)

    @property
    def vessels(self) -> tuple[str, ...]:
        """Vessels with usable runs (manifest order first, then alphabetical)."""
        return _ordered({r.vessel for r in self.runs}, (self.manifest or {}).get("spec", {}).get("vessels", ()))

    @property
    def profiles(self) -> tuple[str, ...]:
        """Profiles with usable runs (the registry's order first)."""
        from pytest_wpgen import profiles as _profiles

        return _ordered({r.profile for r in self.runs}, _profiles.names())

    def approaches(self, vessel: str | None = None, profile: str | None = None) -> tuple[str, ...]:
        """Approaches with usable runs (of ``vessel``), in the paper's order seed, comb, rnd, random."""
        present = {r.approach for r in self.runs if (vessel is None or r.vessel == vessel)
                   and (profile is None or r.profile == profile)}
        return _ordered(present, approaches.names())

    def runs_of(self, vessel: str, approach: str, profile: str | None = None) -> tuple[RunSummary, ...]:
        """The usable runs of one vessel and approach (under ``profile``), by run index then file."""
        runs = [r for r in self.runs if r.vessel == vessel and r.approach == approach
                and (profile is None or r.profile == profile)]
        return tuple(sorted(runs, key=lambda r: (r.run if r.run is not None else 1 << 30, r.file)))

    def only(self, profile: str) -> "CampaignData":
        """The same campaign restricted to the runs made under ``profile``."""
        return CampaignData(folder=self.folder, runs=tuple(r for r in self.runs if r.profile == profile),
                            skipped=self.skipped, manifest=self.manifest, relabelled=self.relabelled)


def _ordered(present, preferred) -> tuple[str, ...]:
    present = set(present)
    head = [p for p in preferred if p in present]
    return tuple(head + sorted(present - set(head)))


def _signature(settings: Mapping[str, Any], keys_in: Sequence[str] | None, keys_out: Sequence[str]) -> str:
    items = {k: v for k, v in settings.items()
             if k not in keys_out and (keys_in is None or k in keys_in)}
    return json.dumps(items, sort_keys=True, default=repr)


def _summary(file: str, *, vessel: str, approach: str, seed: int, budget: int, pop_size: int, plan: Any,
             front: tuple[Any, ...], n_cases: int, n_diverged: int, settings: Mapping[str, Any],
             timing: Mapping[str, Any], final_front: tuple[Any, ...] = (),
             classes: Mapping[tuple[str, str], tuple] | None = None, history: Mapping[str, Any] | None = None,
             result_form: str = "full", saved_parents_front: tuple[Any, ...] | None = None,
             extremes: Mapping[str, tuple[float, float]] | None = None) -> RunSummary:
    vessel, approach = file_name_part("vessel", vessel), file_name_part("strategy", approach)   # they name files
    settings = dict(settings)
    profile = str((settings.get("profile") or {}).get("name", "paper"))
    if classes is None:
        classes = {}
    own = {("archive", "run"): front, ("final-population", "run"): final_front,
           **({} if saved_parents_front is None else {("saved-parents", "run"): saved_parents_front})}
    classes = {**{k: tuple(tuple(c.leg_classes) for c in cases) for k, cases in own.items()}, **classes}
    classes = {k: v for k, v in classes.items() if all(len(t) for t in v)}       # unclassified cases: not stored
    shared = _signature({**settings, "budget": budget, "pop_size": pop_size, "plan": plan.tolist()},
                        None, _PER_APPROACH_KEYS + _IGNORED_KEYS)
    per_approach = _signature(settings, _PER_APPROACH_KEYS, ())
    match = _RUN_INDEX.search(file)
    wall = (timing or {}).get("wall", float("nan"))
    searches = (timing or {}).get("searches", 1)
    return RunSummary(
        file=file, vessel=vessel, approach=approach, seed=seed, budget=budget, pop_size=pop_size,
        run=int(match.group(1)) if match else None, n_waypoints=plan.n, front=front, n_cases=n_cases,
        n_diverged=n_diverged, wall=float(wall) if isinstance(wall, (int, float)) else float("nan"),
        searches=int(searches) if isinstance(searches, int) and searches >= 1 else 1, plan=plan, settings=settings, shared_settings=shared, approach_settings=per_approach,
        profile=profile, final_front=tuple(final_front), classes=classes, history=dict(history or {}),
        result_form=result_form,
        saved_parents_front=None if saved_parents_front is None else tuple(saved_parents_front), extremes=extremes,
    )


def summarise_result(result: Any, file: str) -> RunSummary:
    """A :class:`RunSummary` of a loaded :class:`~pytest_wpgen.SearchResult`."""
    if hasattr(result, "members"):                                   # a CompactResult
        return _compact_summary(result, file)
    return _summary(file, vessel=result.vessel, approach=result.strategy, seed=result.seed, budget=result.budget,
                    pop_size=result.pop_size, plan=result.plan, front=tuple(result.archive_front),
                    n_cases=result.n_evaluations, n_diverged=sum(bool(c.diverged) for c in result.cases),
                    settings=result.settings, timing=result.timing, final_front=tuple(result.final_front),
                    saved_parents_front=result.front_of("saved-parents") if result.saved_parents else None)


def _compact_summary(result: Any, file: str) -> RunSummary:
    kinds = ("archive", "final-population") + (() if result.saved_parents_front is None else ("saved-parents",))
    classes = {(kind, name): result.classes_of(kind, name) for kind in kinds for name in result.classes}
    return _summary(file, vessel=result.vessel, approach=result.strategy, seed=result.seed, budget=result.budget,
                    pop_size=result.pop_size, plan=result.plan, front=result.front_of("archive"),
                    n_cases=result.n_evaluations, n_diverged=result.n_diverged, settings=result.settings,
                    timing=result.timing, final_front=result.front_of("final-population"), classes=classes,
                    history=result.history, result_form="compact",
                    saved_parents_front=None if result.saved_parents_front is None else result.front_of("saved-parents"),
                    extremes=result.extremes)


def summarise_result_json(data: Mapping[str, Any], file: str) -> RunSummary:
    """A :class:`RunSummary` straight from a saved result's JSON (``SearchResult.to_dict`` layout).

    Only the front's cases are built (a 10,000-case result would otherwise take
    seconds); the front is recomputed from every case's objectives, as
    ``SearchResult.archive_front`` does.  Raises KeyError/TypeError/ValueError when malformed.
    """
    from pytest_wpgen.engine.result import Case, non_dominated
    from pytest_wpgen.waypoints import Waypoints

    from .compact import COMPACT_FORMAT, CompactResult

    if data.get("format") == COMPACT_FORMAT:
        return _compact_summary(CompactResult.from_dict(data), file)
    cases = data["cases"]
    if not isinstance(cases, list):
        raise TypeError("cases is not a list")
    dist = np.array([float(c["dist"]) for c in cases], dtype=float)
    unstable = np.array([float(c["unstable"]) for c in cases], dtype=float)
    diverged = np.array([bool(c["diverged"]) for c in cases], dtype=bool)
    archive = [int(i) for i in non_dominated(dist, unstable, ~diverged)]
    final_pop = np.array([int(i) for i in data.get("final_population", []) if 0 <= int(i) < len(cases)],
                         dtype=np.int64)                   # an incomplete file is reported as such later
    final = [int(final_pop[k]) for k in non_dominated(dist[final_pop], unstable[final_pop], ~diverged[final_pop])] \
        if final_pop.size else []
    saved = np.array([int(i) for i in data.get("saved_parents", []) if 0 <= int(i) < len(cases)], dtype=np.int64)
    saved_front = [int(saved[k]) for k in non_dominated(dist[saved], unstable[saved], ~diverged[saved])] \
        if saved.size else None
    classes: dict[tuple[str, str], tuple] = {}
    stored = data.get("member_classes")
    if isinstance(stored, dict):                        # written by a campaign: the members under every profile
        letters = {"S": "stable", "U": "unstable", "M": "missing"}
        where = {int(i): k for k, i in enumerate(data["member_index"])}
        for name, types in stored.items():
            for kind, indices in (("archive", archive), ("final-population", final), ("saved-parents", saved_front)):
                if indices is not None and all(i in where for i in indices):
                    classes[(kind, name)] = tuple(tuple(letters[ch] for ch in types[where[i]]) for i in indices)
    return _summary(file, vessel=str(data["vessel"]), approach=str(data["strategy"]), seed=int(data["seed"]),
                    budget=int(data["budget"]), pop_size=int(data["pop_size"]), plan=Waypoints(data["plan"]),
                    front=tuple(Case.from_dict(cases[i]) for i in archive), n_cases=len(cases),
                    n_diverged=int(diverged.sum()), settings=dict(data["settings"]),
                    timing=dict(data.get("timing") or {}), final_front=tuple(Case.from_dict(cases[i]) for i in final),
                    classes=classes,
                    saved_parents_front=None if saved_front is None else tuple(Case.from_dict(cases[i])
                                                                               for i in saved_front))


def read_result_json(data: Mapping[str, Any], file: str) -> RunSummary:
    """:func:`summarise_result_json`, any malformation a ``ValueError("malformed search result: ...")``.

    The one validity check of a result file: ``wpgen report`` skips what fails it, and
    ``wpgen experiment`` re-runs it on resume.
    """
    try:
        return summarise_result_json(data, file)
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
        what = f"missing field {exc}" if isinstance(exc, KeyError) else (str(exc).splitlines() or [""])[0]
        raise ValueError(f"malformed search result: {what}") from None


def _read(path: Path, rel: str) -> RunSummary | Skipped:
    from pytest_wpgen.engine.result import RESULT_FORMAT
    from .compact import COMPACT_FORMAT

    name = path.name
    if name.endswith(TMP_SUFFIX):
        return Skipped(rel, "partial file: the temporary file of an interrupted write")
    if name.endswith(".bad"):
        return Skipped(rel, "invalid result set aside by the campaign runner (the task was re-run)")
    if not name.endswith(".json"):
        return Skipped(rel, "foreign file: not a JSON search result")
    try:
        data = read_json(path)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        return Skipped(rel, f"not valid JSON (truncated or corrupt): {str(exc).splitlines()[0]}")
    except OSError as exc:
        return Skipped(rel, f"unreadable: {exc}")
    if not isinstance(data, dict) or data.get("format") not in (RESULT_FORMAT, COMPACT_FORMAT):
        fmt = data.get("format") if isinstance(data, dict) else None
        return Skipped(rel, f"foreign file: not a pytest-wpgen search result (format {fmt!r}, "
                            f"expected {RESULT_FORMAT!r} or {COMPACT_FORMAT!r})")
    try:
        summary = read_result_json(data, rel)
    except ValueError as exc:
        return Skipped(rel, str(exc))
    if summary.n_cases != summary.budget:
        return Skipped(rel, f"incomplete run: {summary.n_cases} of {summary.budget} evaluations")
    if not summary.front:
        return Skipped(rel, f"no feasible case: all {summary.n_cases} simulations diverged, so the run has no "
                            f"front and no hypervolume")
    return summary


def _diff(a: str, b: str) -> str:
    """The top-level keys in which two signatures differ, with both values (shortened)."""
    da, db = json.loads(a), json.loads(b)
    keys = sorted(k for k in set(da) | set(db) if da.get(k) != db.get(k))
    parts = []
    for k in keys[:3]:
        va, vb = json.dumps(da.get(k), sort_keys=True), json.dumps(db.get(k), sort_keys=True)
        parts.append(f"{k} {va[:60]} vs {vb[:60]}")
    return "; ".join(parts) + ("; ..." if len(keys) > 3 else "")


def _majority(values: Sequence[str]) -> str:
    counts = Counter(values)
    best = max(counts.values())
    return next(v for v in values if counts[v] == best)      # ties: the first file's


def _files(folder: Path, exclude: Sequence[Path]) -> list[Path]:
    excluded = [p.resolve() for p in exclude]
    out = []
    for root, dirs, files in os.walk(folder):
        root_path = Path(root)
        dirs[:] = sorted(d for d in dirs if (root_path / d).resolve() not in excluded)
        for f in sorted(files):
            path = root_path / f
            if root_path == folder and f == MANIFEST_NAME:
                continue
            out.append(path)
    return out


def _definition(saved: Mapping[str, Any]) -> dict[str, Any]:
    """A recorded profile's fields as a registered profile has them (a field the file predates at its
    default: the behaviour of the code that wrote it), without ``name``, ``description`` and ``modified``;
    ``ValueError`` when the record does not make a profile."""
    from pytest_wpgen import profiles

    data = {k: v for k, v in dict(saved).items() if k != "modified"}
    try:
        profile = profiles.Profile.from_dict({"name": "paper", **data})
    except (TypeError, ValueError) as exc:
        raise ValueError((str(exc).splitlines() or [type(exc).__name__])[0]) from None
    return {k: v for k, v in profile.to_dict().items() if k not in ("name", "description")}


def reading_of(run: RunSummary) -> tuple[str, str]:
    """``(reading, why)``: the registered profile whose definition the run's recorded profile has.

    The reading is the recorded name when that profile's definition is still the recorded one
    (``why`` is then ""), else the registered profile whose definition it matches, with ``why``
    saying which fields of the recorded name's profile differ.  Every field counts, those that
    only say how results are read (front, hypervolume) too: a report reads a run on its
    profile's front.  ``ValueError`` (the reason a report gives for refusing the run) when the
    recorded definition is no registered profile's, or cannot be read.
    """
    from pytest_wpgen import profiles

    saved = run.settings.get("profile") or {}
    if not isinstance(saved, Mapping):
        raise ValueError(f"its recorded profile is not a profile record ({type(saved).__name__})")
    name = str(saved.get("name", profiles.DEFAULT))
    try:
        recorded = _definition(saved)
    except ValueError as exc:
        raise ValueError(f"its recorded profile {name!r} cannot be read ({exc})") from None
    registered = {p: _definition(profiles.get(p).to_dict()) for p in profiles.names()}
    if registered.get(name) == recorded:
        return name, ""
    changed = "" if name not in registered else \
        ", ".join(sorted(k for k in recorded if recorded[k] != registered[name].get(k)))
    earlier = (f"made under an earlier definition of {name!r} ({changed} differ from the registered one)"
               if changed else f"made under the unregistered profile {name!r}")
    match = next((p for p, fields in registered.items() if fields == recorded), None)
    if match is None:
        raise ValueError(f"{earlier}, and its definition is no registered profile's: not mixed with the "
                         f"runs of any reading")
    return match, f"{earlier}; its definition is that of {match!r}"


def _read_as(run: RunSummary, reading: str) -> RunSummary:
    """``run`` under ``reading`` (a registered profile with the run's definition): its settings'
    signature names the registered profile, so runs of one definition compare equal whatever name
    and description their files recorded."""
    from pytest_wpgen import profiles

    shared = json.loads(run.shared_settings)
    shared["profile"] = profiles.get(reading).to_dict()
    return dataclasses.replace(run, profile=reading, shared_settings=json.dumps(shared, sort_keys=True, default=repr))


def consistent_runs(runs: Sequence[RunSummary], skipped: list[Skipped], across: str = "") -> list[RunSummary]:
    """The runs whose settings agree with the majority of their profile and vessel, and whose operators
    agree within an approach, sorted by file; each other run is appended to ``skipped`` with what
    differs.  ``across`` qualifies the reason (e.g. ``" in the other folders"``)."""
    by_vessel: dict[tuple[str, str], list[RunSummary]] = defaultdict(list)
    for run in runs:
        by_vessel[(run.profile, run.vessel)].append(run)
    consistent: list[RunSummary] = []
    for (reading, vessel), group in by_vessel.items():
        under = f" under {reading}{across}" if across else ""
        ref = _majority([r.shared_settings for r in group])
        by_approach: dict[str, list[RunSummary]] = defaultdict(list)
        for r in group:
            if r.shared_settings == ref:
                by_approach[r.approach].append(r)
            else:
                skipped.append(Skipped(r.file, f"settings differ from the other {vessel} runs{under}: "
                                               f"{_diff(r.shared_settings, ref)}"))
        for approach, members in by_approach.items():
            ref_a = _majority([r.approach_settings for r in members])
            for r in members:
                if r.approach_settings == ref_a:
                    consistent.append(r)
                else:
                    skipped.append(Skipped(r.file, f"operator settings differ from the other {vessel} "
                                                   f"{approach} runs{under}: {_diff(r.approach_settings, ref_a)}"))
    return sorted(consistent, key=lambda r: r.file)


def load_campaign(folder: str | os.PathLike, exclude: Sequence[str | os.PathLike] = (),
                  by_definition: bool = False) -> CampaignData:
    """Read every file under ``folder`` (except ``manifest.json`` and the ``exclude`` folders).

    ``by_definition``: each run's profile is the registered profile whose definition its file
    records (:func:`reading_of`), not the name it records: a run made under an earlier
    definition of a name is read as the profile it matches (``relabelled`` says which), or
    skipped when it matches none.  Off (the default), a run's profile is the recorded name.

    Raises ``ValueError`` when the folder does not exist or its manifest is not
    a campaign manifest; everything wrong with single files is reported in
    ``skipped`` instead.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"{folder} is not a folder")
    manifest = load_manifest(folder)
    spec = (manifest or {}).get("spec", {})
    kept: list[RunSummary] = []
    skipped: list[Skipped] = []
    relabelled: dict[str, str] = {}
    for path in _files(folder, [Path(p) for p in exclude]):
        rel = path.relative_to(folder).as_posix()
        item = _read(path, rel)
        if isinstance(item, Skipped):
            skipped.append(item)
            continue
        wrong = [f"{k} {getattr(item, k)} (the manifest says {spec[k]})" for k in ("budget", "pop_size")
                 if k in spec and getattr(item, k) != spec[k]]
        if wrong:
            skipped.append(Skipped(rel, "settings differ from the campaign: " + ", ".join(wrong)))
            continue
        if by_definition:
            try:
                reading, why = reading_of(item)
            except ValueError as exc:
                skipped.append(Skipped(rel, str(exc)))
                continue
            item = _read_as(item, reading)
            if why:
                relabelled[rel] = why
        kept.append(item)

    # duplicates: the same (profile, vessel, approach, seed) twice
    seen: dict[tuple[str, str, str, int], str] = {}
    unique: list[RunSummary] = []
    for run in kept:
        key = (run.profile, run.vessel, run.approach, run.seed)
        if key in seen:
            skipped.append(Skipped(run.file, f"duplicate of {seen[key]} (same profile, vessel, approach and seed)"))
        else:
            seen[key] = run.file
            unique.append(run)

    consistent = consistent_runs(unique, skipped)
    skipped.sort(key=lambda s: s.file)
    used = {r.file for r in consistent}
    return CampaignData(folder=folder, runs=tuple(consistent), skipped=tuple(skipped), manifest=manifest,
                        relabelled={f: why for f, why in sorted(relabelled.items()) if f in used})
