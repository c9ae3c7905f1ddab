"""One ``@wpgen.search`` test's verdict, free of pytest: check, shrink, store, record, summarise.

:class:`OracleRun` is what the plugin hands a marked test to.  Given the user's
oracle (the test function applied to one case), the search's result and the
:class:`~pytest_wpgen.plugin.options.Settings`, :meth:`OracleRun.run`

1. replays the failing examples stored for the test (:mod:`~pytest_wpgen.testing.database`),
2. calls the oracle on them and on the search's selected cases,
3. shrinks the closest failing case toward the plan (:mod:`~pytest_wpgen.testing.shrinking`),
4. stores the failures and updates the replay history,
5. writes recordings (:mod:`~pytest_wpgen.evidence.recording`),
6. summarises the search (:class:`~pytest_wpgen.testing.gating.SearchStatistics`),

and returns a :class:`MarkedTestVerdict`.  Every waypoint set is evaluated with one
:class:`~pytest_wpgen.engine.evaluate.EvaluationTask` built once per test.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..engine import timelimit
from .case import CaseUnderTest, waypoints_literal
from .checking import CaseFailure, CaseSkip, check_case, closest_failure, failure_note, select_cases
from .database import ExampleDatabase, StoredExample
from .gating import SearchStatistics
from ..plugin.options import EffectiveSearch, Settings, flag
from .progress import TestProgress
from ..evidence.recording import (RecordingError, case_summary, recording_file_name, remove_recordings, test_file_stem,
                        write_recording)
from .describe import missed_approach, missed_waypoint, violation_of
from ..evidence.focus import recording_focus

__all__ = ["OracleRun", "MarkedTestVerdict", "evaluate_waypoints", "plan_unstable"]

Oracle = Callable[[CaseUnderTest], Any]

#: A shrunk case must be at least this much closer to the plan (m) to be reported as a minimal
#: failing change ("shrunk from 112.3 m to 112.3 m" is no change).
MIN_SHRINK = 0.05


def evaluate_waypoints(vessel: Any, waypoints: Any, profile: Any = None, simulation_timeout: float | None = None):
    """The search's summary (a :class:`~pytest_wpgen.engine.Case`) of one waypoint set on the plan,
    under ``profile`` (default the paper's), its simulation limited to ``simulation_timeout`` s."""
    from ..engine.evaluate import evaluate_case
    from ..engine.request import SearchRequest

    request = SearchRequest.resolve(vessel, profile=profile, simulation_timeout=simulation_timeout)
    request.vessel.validate_plan(waypoints)
    return evaluate_case(request.task(classify=True), waypoints)


def plan_unstable(vessel: Any, profile: Any = None, simulation_timeout: float | None = None) -> float:
    """fit_unstable of a vessel's own plan under its own navigation (the hypervolume's scale), under
    ``profile`` (default the paper's).

    ``vessel`` is a registered name (its registered navigation: MSS's for the MSS vessels)
    or a vessel instance, taken as given.
    """
    from .. import vessels

    if isinstance(vessel, str):
        vessel = vessels.get(vessel)
    return float(evaluate_waypoints(vessel, vessel.default_waypoints, profile, simulation_timeout).unstable)


@dataclass(frozen=True)
class MarkedTestVerdict:
    """What one marked test found.

    cases : the checked cases, replayed examples first.
    failures : the checked cases on which the oracle failed.
    skips : the checked cases on which the oracle skipped itself.
    shrunk : the minimal failing change found by shrinking (not a checked case), or None.
    statistics : the search's summary (saved and compared by the CI gates).
    recording / recording_problem : the closest failing case's ``.rrd`` path, or why none was written.
    problems : database and recording problems to show in the session summary.
    recordings : (path, what it shows) of the recordings written for the report, paths relative
        to the rootdir when inside it.
    shrinking : why no minimal failing change is reported (could not shrink, shrinking off), or None.
    approach : for a closest failing case that missed a waypoint, how close it came
        (:class:`~pytest_wpgen.oracles.Approach`), or None.
    """

    test_id: str
    search: EffectiveSearch
    cases: tuple[CaseUnderTest, ...]
    failures: tuple[CaseFailure, ...]
    statistics: SearchStatistics
    skips: tuple[CaseSkip, ...] = ()
    shrunk: CaseFailure | None = None
    recording: str | None = None
    recording_problem: str | None = None
    problems: tuple[str, ...] = ()
    recordings: tuple[tuple[str, str], ...] = ()
    shrinking: str | None = None
    approach: Any = None

    @property
    def failed(self) -> bool:
        return bool(self.failures)

    @property
    def skipped(self) -> bool:
        """The oracle skipped itself on every checked case (and there was one)."""
        return bool(self.cases) and len(self.skips) == len(self.cases)

    def empty_reason(self, selection: str) -> str:
        """Why nothing was checked, and what to do about it (for a test with no case)."""
        s = self.statistics
        pct = s.class_percentages()
        legs = ", ".join(f"{pct.get(k, 0):.0f}% {k}" for k in ("stable", "unstable", "missing") if pct.get(k, 0))
        wanted = {"unstable": "unstable case", "front": "front case", "all": "case"}.get(selection, "case")
        advice = (f"raise {flag('budget')}, or select cases='front'" if selection == "unstable"
                  else f"raise {flag('budget')}")
        return (f"wpgen: nothing was checked: the search found no {wanted} at budget {s.budget} "
                f"(front: {s.front_size} cases, legs {legs or 'none'}); {advice}")

    @property
    def skip_reason(self) -> str:
        reasons = sorted({s.reason for s in self.skips if s.reason})
        return "; ".join(reasons) or "skipped on every case"

    @property
    def _all_failures(self) -> tuple[CaseFailure, ...]:
        return (*self.failures, self.shrunk) if self.shrunk is not None else self.failures

    def report(self) -> str:
        """The wpgen report of a failed test: counts, the closest case as a literal, seed, recording."""
        return failure_note(self._all_failures, len(self.cases), test_id=self.test_id,
                            settings=self.search.describe(), recording=self.recording,
                            recording_problem=self.recording_problem, recordings=self.recordings,
                            shrinking=self.shrinking, n_skipped=len(self.skips), approach=self.approach)

    def headline(self) -> str:
        """What a CI's failure message shows first (JUnit XML keeps 500 characters of it under
        pytest >= 9.2): the counts, the closest failing case (or the minimal failing change) as
        a literal rounded to the millimetre, and its recording."""
        worst = closest_failure(self._all_failures).case
        what = "Minimal failing change" if worst.shrunk_from is not None else "Closest failing case"
        lines = [self.report().splitlines()[0], f"{what}: {waypoints_literal(worst.waypoints, decimals=3)}"]
        if self.recording:
            lines.append(f"Recording: {self.recording}")
        return "\n".join(lines)

    def error(self, notes: bool = True) -> BaseException:
        """The closest failing case's exception; with ``notes``, the case and the report are added
        as notes (the pytest plugin shows the report before the traceback instead)."""
        worst = closest_failure(self._all_failures)
        error = worst.error
        if notes:
            if worst.case.describe() not in str(error):
                error.add_note(worst.case.describe())
            error.add_note(self.report())
        return error


class OracleRun:
    """One marked test's oracle over its cases (see the module docstring).

    test_id : the test's id (a pytest node id): the key of its stored examples and recordings.
    request : the test's search (:class:`~pytest_wpgen.engine.request.SearchRequest`): the vessel under
        test (with the navigation under test, under the profile), its space and evaluation task.
    search : the search configuration the cases come from (as the options and the marker gave it).
    settings : recording, database and shrinking settings.
    failure_types : exceptions that fail a case besides ``Exception`` (``pytest.fail``'s).
    skip_types : exceptions that skip a case (``pytest.skip``'s).
    reference_unstable : fit_unstable of the plan under MSS navigation (:func:`plan_unstable`).
    progress : called with a :class:`~pytest_wpgen.testing.progress.TestProgress` after each case checked,
        simulation spent shrinking and recording written; ``started`` is when the test began
        (``time.perf_counter()``, its search included).
    """

    def __init__(self, test_id: str, request: Any, search: EffectiveSearch, settings: Settings, *,
                 failure_types: tuple[type[BaseException], ...] = (),
                 skip_types: tuple[type[BaseException], ...] = (), reference_unstable: float,
                 progress: Callable[[TestProgress], Any] | None = None, started: float | None = None):
        self.test_id = test_id
        self.progress = progress
        self.started = time.perf_counter() if started is None else started
        self._failures_so_far = 0
        self.request = request
        self.vessel = request.vessel
        self.search = search
        self.settings = settings
        self.failure_types = tuple(failure_types)
        self.skip_types = tuple(skip_types)
        self.reference_unstable = float(reference_unstable)
        self.space, self.task = request.space, request.task(classify=True)
        self.problems: list[str] = []
        self.shrinking: str | None = None        # why shrinking gave no minimal failing change

    # ---- cases --------------------------------------------------------------------------
    def evaluate(self, waypoints: Any):
        """The search's summary of one waypoint set (``ValueError`` if it is no plan for the vessel)."""
        from ..engine.evaluate import evaluate_case

        self.vessel.validate_plan(waypoints)
        return evaluate_case(self.task, waypoints)

    def _case(self, summary: Any, **context: Any) -> CaseUnderTest:
        return CaseUnderTest(summary, vessel=self.vessel, plan=self.vessel.default_waypoints, seed=self.search.seed,
                             **context)

    @property
    def _database(self) -> ExampleDatabase | None:
        return None if self.settings.db_dir is None else ExampleDatabase(self.settings.db_dir)

    @property
    def _configuration(self) -> dict[str, Any]:
        return {"vessel": self.vessel.name, "plan": self.vessel.default_waypoints.tolist(),
                "navigation": repr(self.vessel.navigation)}

    def replayed_cases(self) -> tuple[list[CaseUnderTest], list[StoredExample]]:
        """The stored failing examples of this test as cases, and the stored records they came from."""
        database = self._database
        if database is None:
            return [], []
        examples, problems = database.load(self.test_id, self._configuration)
        self.problems.extend(problems)
        cases, kept = [], []
        for number, example in enumerate(examples, start=1):
            try:
                self._check_size(example.waypoints)
                evaluated = self.evaluate(example.waypoints)
            except ValueError as exc:  # no longer a valid plan for this vessel (e.g. navigation changed R_switch)
                self.problems.append(f"{self.test_id}: dropped stored example {number}: {exc}")
                continue
            cases.append(self._case(evaluated, replayed=True, replay_number=number))
            kept.append(example)
        return cases, kept

    def _check_size(self, waypoints: Sequence[Sequence[float]]) -> None:
        plan = self.vessel.default_waypoints.array
        if len(waypoints) != plan.shape[0]:
            raise ValueError(f"it has {len(waypoints)} waypoints, the plan has {plan.shape[0]}")
        if len(waypoints[0]) != plan.shape[1]:
            raise ValueError(f"its waypoints have {len(waypoints[0])} coordinates, the plan's have {plan.shape[1]}")

    def search_cases(self, result: Any, selection: str, max_cases: int | None,
                     exclude: Sequence[CaseUnderTest] = ()) -> list[CaseUnderTest]:
        """The search's cases chosen by ``selection`` (not already among ``exclude``)."""
        known = {c.waypoints for c in exclude}
        return [self._case(c, index=i) for i, c in select_cases(result, selection, max_cases)
                if c.waypoints not in known]

    def _report(self, phase: str, done: int, total: int | None, detail: str = "") -> None:
        if self.progress is not None:
            self.progress(TestProgress(self.test_id, phase, done, total, self._failures_so_far,
                                       time.perf_counter() - self.started, detail))

    # ---- the oracle ---------------------------------------------------------------------
    def check_one(self, oracle: Oracle, case: CaseUnderTest) -> CaseFailure | CaseSkip | None:
        """The oracle on one case: None (passed), a failure or a skip (within the case time limit).

        A case whose simulation ran out of the time limit fails as such: the oracle, whose
        ``case.trajectory`` would simulate it again, is not called.
        """
        from ..engine.evaluate import timed_out

        if timed_out(case.case):
            return CaseFailure(case, timelimit.CaseTimeout(
                f"{case.case.error.removeprefix('CaseTimeout: ')} on this case ({flag('case_timeout')}); "
                f"the oracle was not called"))
        return check_case(oracle, case, failure_types=self.failure_types, skip_types=self.skip_types,
                          timeout=self.settings.case_timeout,
                          timeout_message=f"the oracle ran longer than {self.settings.case_timeout:g} s on this "
                                          f"case ({flag('case_timeout')})" if self.settings.case_timeout else "")

    def check(self, oracle: Oracle, cases: Sequence[CaseUnderTest],
              on_failure: Callable[[list[CaseFailure]], Any] | None = None) -> tuple[list[CaseFailure], list[CaseSkip]]:
        """The failures and skips of ``oracle`` on ``cases`` (reported as the ``checking`` phase);
        ``on_failure(failures so far)`` after each failure.

        An outer time limit (pytest-timeout's) that runs out inside a case stops the
        check: its exception is raised, never taken for that case's failure.
        """
        failures, skips = [], []
        outer_limit = timelimit.timer_armed()
        for i, case in enumerate(cases, start=1):
            outcome = self.check_one(oracle, case)
            if isinstance(outcome, CaseSkip):
                skips.append(outcome)
            elif isinstance(outcome, CaseFailure):
                if timelimit.outer_deadline_passed(outer_limit):
                    raise outcome.error
                failures.append(outcome)
                if on_failure is not None:
                    on_failure(failures)
            self._failures_so_far = len(failures)
            self._report("checking", i, len(cases))
        return failures, skips

    def shrink(self, oracle: Oracle, failures: Sequence[CaseFailure]) -> CaseFailure | None:
        """The closest failing case moved back toward the plan while the oracle still fails (or None)."""
        from .shrinking import shrink

        budget = self.settings.shrinking_budget
        if not failures:
            return None
        worst = closest_failure(failures)
        if budget == 0:
            self.shrinking = "Not shrunk (--wpgen-no-shrink or --wpgen-shrink-budget=0)."
            return None
        if worst.case.dist == 0.0:
            self.shrinking = "Nothing to shrink: the plan itself fails."
            return None
        error_type = type(worst.error)
        last_failure: dict[Any, CaseFailure] = {}

        spent = 0

        def still_fails(waypoints: Any) -> bool:
            nonlocal spent
            spent += 1
            self._report("shrinking", spent, budget, f"from {worst.case.label}, {worst.case.dist:.1f} m")
            candidate = self._case(self.evaluate(waypoints), shrunk_from=worst.case)
            found = self.check_one(oracle, candidate)
            if isinstance(found, CaseFailure) and isinstance(found.error, error_type):
                last_failure[waypoints] = found
                return True
            return False

        space = self.space
        result = shrink(worst.case.waypoints, space.plan, still_fails, budget=budget,
                        feasible=lambda w: bool(space.feasible(space.encode(w))[0]))
        if not result.improved or result.start_dist - result.dist < MIN_SHRINK:
            self.shrinking = (f"Could not shrink {worst.case.label} (fit_distWPs = {worst.case.dist:.1f} m): no "
                              f"waypoint moved toward the plan with the oracle still failing the same way "
                              f"({result.evaluations} simulations).")
            return None
        return last_failure[result.waypoints]

    # ---- what is kept -------------------------------------------------------------------
    def store(self, replayed: Sequence[CaseUnderTest], stored: Sequence[StoredExample],
              failures: Sequence[CaseFailure], *, final: bool = True) -> None:
        """Store the new failures; when ``final``, also update the replay history of the stored examples.

        Called after every failing case (``final=False``: the history is left as it was)
        and once at the end, so an interrupt loses no failure found before it.
        """
        database = self._database
        if database is None:
            return
        failed = {f.case.waypoints for f in failures}
        if final:
            examples = [example.failed_again() if case.waypoints in failed else example.passed()
                        for case, example in zip(replayed, stored)]
        else:
            examples = [example.failed_again() if case.waypoints in failed else example
                        for case, example in zip(replayed, stored)]
        known = {c.waypoints for c in replayed}
        for f in failures:
            if f.case.waypoints not in known:
                examples.append(StoredExample.new(f.case.waypoints.tolist()))
                known.add(f.case.waypoints)
        try:
            database.save(self.test_id, self._configuration, examples)
        except OSError as exc:
            problem = f"{self.test_id}: example database not updated: {exc}"
            if problem not in self.problems:
                self.problems.append(problem)

    def to_record(self, cases: Sequence[CaseUnderTest], failures: Sequence[CaseFailure]) -> list[CaseUnderTest]:
        """The cases ``--wpgen-record`` asks for: ``closest`` (default) the closest failing checked
        case and its minimal failing change; ``failures`` every failing case; ``all`` every case."""
        which = self.settings.record
        failed = {id(f.case) for f in failures}
        shrunk = [f.case for f in failures if f.case.shrunk_from is not None]
        if which == "none":
            return []
        if which == "all":
            return [*cases, *shrunk]
        if which == "failures":
            return [c for c in cases if id(c) in failed] + shrunk
        checked = [f for f in failures if f.case.shrunk_from is None]
        return ([closest_failure(checked).case] if checked else []) + shrunk

    def record(self, cases: Sequence[CaseUnderTest], failures: Sequence[CaseFailure]):
        """Replace the test's previous recordings with those of :meth:`to_record`; return (path of
        the closest failing case's recording, problem, (path, what it shows) of each recording)."""
        from ..engine.evaluate import timed_out

        chosen = self.to_record(cases, failures)
        if self.settings.record == "none":
            return None, None, ()
        error_of = {id(f.case): f.error for f in failures}
        closest = closest_failure(failures).case if failures else None
        folder = Path(self.settings.record_dir)
        stem = test_file_stem(self.test_id)
        closest_path, problem, written = None, None, []
        try:
            remove_recordings(folder, stem)
        except OSError as exc:
            self.problems.append(f"{self.test_id}: previous recordings not removed: {exc}")
        limit = self.settings.case_timeout
        for number, case in enumerate(chosen, start=1):
            self._report("recording", number - 1, len(chosen), case.label)
            too_long = (f"simulating {case.label} for its recording took longer than {limit:g} s "
                        f"({flag('case_timeout')})" if limit is not None else "")
            error = error_of.get(id(case))
            where = violation_of(error)
            try:
                if timed_out(case.case):
                    raise RecordingError(f"{case.label}: its simulation ran out of {flag('case_timeout')}")
                with timelimit.time_limit(self.settings.case_timeout, too_long):
                    trajectory = case.trajectory
                summary = case_summary(f"{self.test_id}: {case.label}", case, error=error,
                                       approach=missed_approach(case))
                path = write_recording(folder / recording_file_name(stem, case), trajectory, plan=case.plan,
                                       leg_classes=case.leg_classes, summary=summary,
                                       r_switch=self.vessel.r_switch, where=where)
            except (RecordingError, OSError, timelimit.CaseTimeout) as exc:
                problem = str(exc)
                self.problems.append(f"{self.test_id}: {exc}")
                break
            shown = self._shown_path(path)
            focus = recording_focus(trajectory.t, trajectory.leg, case.leg_classes, where)
            opens = f"; opens on {focus.describe()}" if focus.leg is not None or focus.time is not None else ""
            written.append((shown, case.label + ("" if error is not None else ", passed") + opens))
            if case is closest:
                closest_path = shown
        if chosen:
            self._report("recording", len(written), len(chosen))
        return closest_path, problem, tuple(written)

    def _shown_path(self, path: Path) -> str:
        """``path`` relative to the rootdir when it lies inside it (as the report prints it)."""
        try:
            return str(Path(path).resolve().relative_to(Path(self.settings.rootdir).resolve()))
        except ValueError:
            return str(path)

    def summarise(self, result: Any, wall: float, n_checked: int, n_failed: int, n_replayed: int,
                  n_skipped: int = 0) -> SearchStatistics:
        """The search's statistics (hypervolume on the fixed scale of :mod:`~pytest_wpgen.testing.gating`).

        ``n_failed`` counts checked cases only (never the shrunk case): the number the
        failure message reports and the ``failures:`` gate compares.
        """
        from ..engine.hypervolume import hypervolume_2d, normalised_objectives

        front = list(result.front)
        objectives = normalised_objectives([c.dist for c in front], [c.unstable for c in front],
                                           self.space.max_distance, self.reference_unstable)
        counts = {"stable": 0, "unstable": 0, "missing": 0}
        for c in front:
            for cls in c.leg_classes:
                counts[cls] = counts.get(cls, 0) + 1
        run = self.search
        return SearchStatistics(
            test_id=self.test_id, vessel=self.vessel.name, strategy=run.strategy, budget=run.budget, seed=run.seed,
            evaluations=result.n_evaluations, wall_time=round(wall, 3), front_size=len(front),
            hypervolume=hypervolume_2d(objectives, (1.0, 0.0)), cases_checked=n_checked,
            failing_cases=n_failed, replayed_cases=n_replayed, skipped_cases=n_skipped, class_counts=counts,
            front=self.request.profile.front)

    # ---- all of it ----------------------------------------------------------------------
    def run(self, oracle: Oracle, result: Any, *, wall: float, selection: str = "front",
            max_cases: int | None = None) -> MarkedTestVerdict:
        """Check ``oracle`` on the stored examples and on ``result``'s selected cases; see the module docstring."""
        replayed, stored = self.replayed_cases()
        cases = replayed + self.search_cases(result, selection, max_cases, exclude=replayed)
        failures, skips = self.check(oracle, cases,
                                     on_failure=lambda found: self.store(replayed, stored, found, final=False))
        shrunk = self.shrink(oracle, failures)
        kept = [*failures, shrunk] if shrunk is not None else failures
        self.store(replayed, stored, kept)
        recording, problem, recordings = self.record(cases, kept)
        statistics = self.summarise(result, wall, len(cases), len(failures), len(replayed), len(skips))
        return MarkedTestVerdict(test_id=self.test_id, search=self.search, cases=tuple(cases), failures=tuple(failures),
                       statistics=statistics, skips=tuple(skips), shrunk=shrunk, recording=recording,
                       recording_problem=problem, problems=tuple(self.problems),
                       recordings=recordings if kept else (), shrinking=self.shrinking,
                       approach=self.approach_of(closest_failure(kept).case) if kept else None)

    def approach_of(self, case: CaseUnderTest):
        """How close ``case`` came to the waypoint it missed (None if it reached them all, or if its
        simulation ran out of the case time limit)."""
        from ..engine.evaluate import timed_out

        if missed_waypoint(case.leg_classes) is None or timed_out(case.case):
            return None
        try:
            with timelimit.time_limit(self.settings.case_timeout, "simulating for the report"):
                return missed_approach(case)
        except timelimit.CaseTimeout:
            return None
