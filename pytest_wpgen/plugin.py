"""pytest glue for pytest-wpgen: options, the ``wpgen_search`` marker, fixtures, reporting.

Everything of substance lives in the core (:mod:`pytest_wpgen.checking`,
:mod:`~pytest_wpgen.database`, :mod:`~pytest_wpgen.recording`, :mod:`~pytest_wpgen.gating`,
:mod:`~pytest_wpgen.search`); this module only connects it to pytest.  Plugin state is
kept in ``config.stash``, never in module globals.
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from . import vessels
from .case import CaseUnderTest
from .checking import check_cases, closest_failure, failure_note, select_cases
from .database import ExampleDatabase, StoredExample
from .gating import (SearchStatistics, compare_statistics, load_statistics, parse_fail_criteria,
                     save_statistics)
from .marker import MARK_NAME, STRATEGIES, SearchSpec
from .recording import RecordingError, safe_file_stem, write_recording

# ---- options (name, ini name, help) -------------------------------------------------
OPT_BUDGET = "--wpgen-budget"
OPT_SEED = "--wpgen-seed"
OPT_STRATEGY = "--wpgen-strategy"
OPT_WORKERS = "--wpgen-workers"
OPT_RECORD = "--wpgen-record"
OPT_RECORD_DIR = "--wpgen-record-dir"
OPT_DB = "--wpgen-db"
OPT_STATISTICS = "--wpgen-show-statistics"
OPT_SAVE = "--wpgen-save"
OPT_COMPARE = "--wpgen-compare"
OPT_COMPARE_FAIL = "--wpgen-compare-fail"
OPT_NO_SHRINK = "--wpgen-no-shrink"
OPT_SHRINK_BUDGET = "--wpgen-shrink-budget"
OPT_PROFILE = "--wpgen-profile"

DEFAULT_BUDGET = 200
DEFAULT_SEED = 0
DEFAULT_STRATEGY = "comb"
DEFAULT_POP_SIZE = 10
DEFAULT_SHRINK_BUDGET = 30
RECORD_CHOICES = ("failures", "all", "none")

_OPTIONS = (
    (OPT_BUDGET, "evaluations per search (overrides the marker's budget); default 200"),
    (OPT_SEED, "base seed of every search (overrides the marker's seed); default 0"),
    (OPT_STRATEGY, f"search strategy ({', '.join(STRATEGIES)}; overrides the marker)"),
    (OPT_WORKERS, "simulation processes per search: an integer or 'auto' (cores // xdist workers)"),
    (OPT_RECORD, "write Rerun .rrd recordings of 'failures' (default), 'all' checked cases, or 'none'"),
    (OPT_RECORD_DIR, "folder for recordings (default .wpgen/recordings)"),
    (OPT_DB, "folder of the failing-example database (default .wpgen/examples); 'none' disables it"),
    (OPT_STATISTICS, "show per-test search statistics in the terminal summary"),
    (OPT_SAVE, "save per-test search statistics as .wpgen/stats/NAME.json"),
    (OPT_COMPARE, "compare per-test search statistics with the saved NAME"),
    (OPT_COMPARE_FAIL, "fail the session when navigation got worse, e.g. hv:5%,failures:0"),
    (OPT_NO_SHRINK, "do not shrink the closest failing case toward the plan"),
    (OPT_SHRINK_BUDGET, f"simulations spent shrinking a failing case (default {DEFAULT_SHRINK_BUDGET})"),
    (OPT_PROFILE, "the reading of the method: 'paper' (default) or 'authors-code' (see pytest_wpgen.profiles)"),
)
_FLAGS = (OPT_STATISTICS, OPT_NO_SHRINK)
_METAVARS = {OPT_BUDGET: "N", OPT_SEED: "N", OPT_STRATEGY: "NAME", OPT_WORKERS: "N|auto",
             OPT_RECORD: "WHICH", OPT_RECORD_DIR: "DIR", OPT_DB: "DIR|none", OPT_SAVE: "NAME",
             OPT_COMPARE: "NAME", OPT_COMPARE_FAIL: "GATES", OPT_SHRINK_BUDGET: "N",
             OPT_PROFILE: "NAME"}


def _ini_name(option: str) -> str:
    return option.lstrip("-").replace("-", "_")


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("wpgen", "pytest-wpgen: search for waypoint changes that break navigation")
    for option, help_text in _OPTIONS:
        if option in _FLAGS:
            group.addoption(option, action="store_true", default=None, help=help_text)
            parser.addini(_ini_name(option), help_text, type="bool", default=False)
        else:
            group.addoption(option, action="store", default=None, metavar=_METAVARS.get(option, "VALUE"),
                            help=help_text.replace("%", "%%"))
            parser.addini(_ini_name(option), help_text, default=None)


# ---- settings: parsed once, each by a small function --------------------------------
@dataclass(frozen=True)
class Settings:
    """The plugin's options after parsing (None: not given on the command line/ini)."""

    budget: int | None
    budget_from_cli: bool
    seed: int | None
    seed_from_cli: bool
    strategy: str | None
    strategy_from_cli: bool
    workers: int | str
    record: str
    record_dir: Path
    db_dir: Path | None
    show_statistics: bool
    shrink_budget: int
    save: str | None
    compare: str | None
    compare_fail: tuple
    rootdir: Path
    profile: str = "paper"


def _raw(config: pytest.Config, option: str) -> tuple[Any, bool]:
    """(value, came from the command line)."""
    value = config.getoption(option)
    if value is not None:
        return value, True
    return config.getini(_ini_name(option)), False


def _positive_int(option: str, value: Any, minimum: int = 1) -> int | None:
    if value in (None, ""):
        return None
    try:
        number = int(str(value))
    except ValueError:
        raise pytest.UsageError(f"{option} must be an integer; got {value!r}") from None
    if number < minimum:
        raise pytest.UsageError(f"{option} must be at least {minimum}; got {number}")
    return number


def _choice(option: str, value: Any, choices: tuple[str, ...]) -> str | None:
    if value in (None, ""):
        return None
    if value not in choices:
        raise pytest.UsageError(f"{option} must be one of {', '.join(choices)}; got {value!r}")
    return str(value)


def _workers(value: Any) -> int | str:
    if value in (None, ""):
        return 1
    if value == "auto":
        return "auto"
    return _positive_int(OPT_WORKERS, value)


def _writable_dir(option: str, value: Any, default: str, rootdir: Path) -> Path:
    path = Path(value or default)
    if not path.is_absolute():
        path = rootdir / path
    probe = path
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK):
        raise pytest.UsageError(f"{option}: cannot write to {str(path)!r} ({str(probe)!r} is not a writable folder)")
    return path


def parse_settings(config: pytest.Config) -> Settings:
    rootdir = Path(config.rootpath)
    budget, budget_cli = _raw(config, OPT_BUDGET)
    seed, seed_cli = _raw(config, OPT_SEED)
    strategy, strategy_cli = _raw(config, OPT_STRATEGY)
    record = _choice(OPT_RECORD, _raw(config, OPT_RECORD)[0], RECORD_CHOICES) or "failures"
    db_value = _raw(config, OPT_DB)[0]
    show = config.getoption(OPT_STATISTICS)
    if show is None:
        show = bool(config.getini(_ini_name(OPT_STATISTICS)))
    no_shrink = config.getoption(OPT_NO_SHRINK)
    if no_shrink is None:
        no_shrink = bool(config.getini(_ini_name(OPT_NO_SHRINK)))
    shrink_budget = _positive_int(OPT_SHRINK_BUDGET, _raw(config, OPT_SHRINK_BUDGET)[0], minimum=0)
    compare_fail_text = _raw(config, OPT_COMPARE_FAIL)[0]
    try:
        compare_fail = parse_fail_criteria(compare_fail_text) if compare_fail_text else ()
    except ValueError as exc:
        raise pytest.UsageError(f"{OPT_COMPARE_FAIL}: {exc}") from None
    compare = _raw(config, OPT_COMPARE)[0] or None
    if compare_fail and not compare:
        raise pytest.UsageError(f"{OPT_COMPARE_FAIL} needs {OPT_COMPARE}=NAME (the saved statistics to compare with)")
    save = _raw(config, OPT_SAVE)[0] or None
    from . import profiles
    profile = _choice(OPT_PROFILE, _raw(config, OPT_PROFILE)[0], profiles.names()) or profiles.DEFAULT
    for option, name in ((OPT_SAVE, save), (OPT_COMPARE, compare)):
        if name is not None and not all(ch.isalnum() or ch in "._-" for ch in name):
            raise pytest.UsageError(f"{option}: the name {name!r} may only contain letters, digits, '.', '_' and '-'")
    return Settings(
        budget=_positive_int(OPT_BUDGET, budget),
        budget_from_cli=budget_cli,
        seed=_positive_int(OPT_SEED, seed, minimum=0),
        seed_from_cli=seed_cli,
        strategy=_choice(OPT_STRATEGY, strategy, STRATEGIES),
        strategy_from_cli=strategy_cli,
        workers=_workers(_raw(config, OPT_WORKERS)[0]),
        record=record,
        record_dir=_writable_dir(OPT_RECORD_DIR, _raw(config, OPT_RECORD_DIR)[0], ".wpgen/recordings", rootdir),
        db_dir=None if db_value == "none" else _writable_dir(OPT_DB, db_value, ".wpgen/examples", rootdir),
        show_statistics=bool(show),
        shrink_budget=0 if no_shrink else (DEFAULT_SHRINK_BUDGET if shrink_budget is None else shrink_budget),
        save=save,
        compare=compare,
        compare_fail=compare_fail,
        rootdir=rootdir,
        profile=profile,
    )


# ---- session state ------------------------------------------------------------------
@dataclass
class SessionState:
    """Mutable per-session state (kept in ``config.stash``)."""

    searches: dict = field(default_factory=dict)        # search key -> (SearchResult, wall s)
    statistics: dict = field(default_factory=dict)      # test id -> SearchStatistics
    problems: list = field(default_factory=list)        # database/recording problems to report
    gate_failed: bool = False


SETTINGS_KEY = pytest.StashKey[Settings]()
STATE_KEY = pytest.StashKey[SessionState]()


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers",
        f"{MARK_NAME}(spec): run a WPgen search and call the test once per case (use @wpgen.search(...))",
    )
    config.stash[SETTINGS_KEY] = parse_settings(config)
    config.stash[STATE_KEY] = SessionState()
    config.pluginmanager.register(_SessionReporter(config), "wpgen-session-reporter")
    settings = config.stash[SETTINGS_KEY]
    if settings.compare:
        try:
            load_statistics(settings.rootdir, settings.compare)
        except ValueError as exc:
            raise pytest.UsageError(f"{OPT_COMPARE}: {exc}") from None


# ---- fixtures -------------------------------------------------------------------------
@pytest.fixture
def wpgen_navigation():
    """The navigation under test; override it in ``conftest.py``.

    Return None (each vessel's MSS navigation), a navigation dataclass of one vessel
    (e.g. ``MarinerNavigation(delta_h=800.0)``), or a mapping from vessel name to a
    navigation dataclass or to a dict of parameter changes.
    """
    return None


def apply_navigation(vessel: vessels.Vessel, navigation: Any) -> vessels.Vessel:
    """``vessel`` with the navigation the ``wpgen_navigation`` fixture gives for it."""
    if navigation is None:
        return vessel
    if isinstance(navigation, Mapping):
        if vessel.name not in navigation:
            return vessel
        navigation = navigation[vessel.name]
        if isinstance(navigation, Mapping):
            return vessel.with_navigation(**navigation)
    if isinstance(navigation, type(vessel.navigation)):
        return dataclasses.replace(vessel, navigation=navigation)
    if any(isinstance(navigation, type(vessels.get(name).navigation)) for name in vessels.names()):
        return vessel          # the navigation of another vessel: not this one's business
    raise pytest.UsageError(
        f"wpgen_navigation returned {type(navigation).__name__}; expected None, a vessel navigation "
        f"dataclass or a mapping from vessel name to one")


def _vessel_fixture(name: str):
    def fixture(wpgen_navigation):
        return apply_navigation(vessels.get(name), wpgen_navigation)

    fixture.__name__ = name
    fixture.__doc__ = f"The {name} vessel (with the navigation of ``wpgen_navigation``)."
    return pytest.fixture(name=name)(fixture)


mariner = _vessel_fixture("mariner")
remus100 = _vessel_fixture("remus100")
npsauv = _vessel_fixture("npsauv")


@dataclass(frozen=True)
class _CaseSlot:
    """What the ``case`` fixture provides before the plugin hands in each real case."""

    navigation: Any


@pytest.fixture
def case(request: pytest.FixtureRequest, wpgen_navigation) -> Any:
    """The generated case under test (only in tests marked with ``@wpgen.search``)."""
    if request.node.get_closest_marker(MARK_NAME) is None:
        raise pytest.UsageError(
            f"{request.node.nodeid}: the 'case' fixture is only available in tests decorated with @wpgen.search(...)")
    return _CaseSlot(wpgen_navigation)


# ---- running a marked test ----------------------------------------------------------------
@dataclass(frozen=True)
class EffectiveSearch:
    """A marked test's search after options, marker, ini and defaults are combined."""

    vessel: str
    strategy: str
    budget: int
    pop_size: int
    seed: int

    def describe(self) -> str:
        return f"vessel {self.vessel}, strategy {self.strategy}, budget {self.budget}, seed {self.seed}"


def effective_search(spec: SearchSpec, settings: Settings) -> EffectiveSearch:
    """Command-line options override the marker, which overrides ini settings and defaults."""

    def pick(cli_value, from_cli, marker_value, default):
        if from_cli and cli_value is not None:
            return cli_value
        if marker_value is not None:
            return marker_value
        return cli_value if cli_value is not None else default

    budget = pick(settings.budget, settings.budget_from_cli, spec.budget, DEFAULT_BUDGET)
    pop_size = spec.pop_size or DEFAULT_POP_SIZE
    if budget < pop_size:
        raise pytest.UsageError(f"wpgen budget {budget} is smaller than the population size {pop_size}")
    return EffectiveSearch(
        vessel=spec.vessel,
        strategy=pick(settings.strategy, settings.strategy_from_cli, spec.strategy, DEFAULT_STRATEGY),
        budget=budget,
        pop_size=pop_size,
        seed=pick(settings.seed, settings.seed_from_cli, spec.seed, DEFAULT_SEED),
    )


def _inner_workers(workers: int | str) -> int:
    """Simulation processes per search, so that xdist workers x processes <= cores.

    'auto' takes the cores' share of one xdist worker; an explicit number is capped
    by that share (a warning-free, oversubscription-free default under ``-n``).
    """
    xdist = max(1, int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1") or 1))
    share = max(1, (os.cpu_count() or 1) // xdist)
    return share if workers == "auto" else min(int(workers), share)


class _Progress:
    """Progress of a long search on the terminal (only on a terminal, never in xdist workers).

    Writes go around pytest's output capture (as live logging does), so they reach the
    terminal without mixing into the test's captured output.
    """

    def __init__(self, config: pytest.Config, test_id: str, budget: int):
        reporter = config.pluginmanager.get_plugin("terminalreporter")
        self.reporter = reporter if (reporter is not None and reporter.isatty
                                     and not hasattr(config, "workerinput")) else None
        self.capture = config.pluginmanager.get_plugin("capturemanager")
        self.test_id = test_id
        self.budget = budget
        self.started = time.perf_counter()
        self.last = 0.0
        self.shown = False

    def _write(self, write: Any, *args: Any, **kwargs: Any) -> None:
        if self.capture is None:
            write(*args, **kwargs)
            return
        with self.capture.global_and_fixture_disabled():
            write(*args, **kwargs)

    def __call__(self, progress: Any) -> None:
        if self.reporter is None:
            return
        done, front_size = progress.n_evaluations, progress.front_size
        now = time.perf_counter()
        elapsed = now - self.started
        if elapsed < 2.0 or (now - self.last < 0.5 and done < self.budget):
            return
        self.last = now
        eta = elapsed / max(done, 1) * (self.budget - done)
        line = (f"wpgen {self.test_id}: {done}/{self.budget} evaluations, front {front_size}, "
                f"{elapsed:.0f} s elapsed, ETA {eta:.0f} s")
        if not self.shown:
            self._write(self.reporter.write_line, "")
            self.shown = True
        self._write(self.reporter.rewrite, line, erase=True)

    def close(self) -> None:
        if self.reporter is not None and self.shown:
            self._write(self.reporter.write_line, "")


def _search_result(config: pytest.Config, run: EffectiveSearch, vessel: vessels.Vessel, test_id: str):
    """The search for ``run`` (shared by every test with the same configuration in this session)."""
    from .search import run_search

    state = config.stash[STATE_KEY]
    profile = config.stash[SETTINGS_KEY].profile
    key = (run, repr(vessel.navigation), profile)
    if key not in state.searches:
        progress = _Progress(config, test_id, run.budget)
        started = time.perf_counter()
        try:
            result = run_search(vessel, strategy=run.strategy, budget=run.budget, pop_size=run.pop_size,
                                seed=run.seed, workers=_inner_workers(config.stash[SETTINGS_KEY].workers),
                                progress=progress, profile=profile)
        finally:
            progress.close()
        state.searches[key] = (result, time.perf_counter() - started)
    return state.searches[key]


def _database_configuration(vessel: vessels.Vessel) -> dict[str, Any]:
    return {"vessel": vessel.name, "plan": vessel.default_waypoints.tolist(), "navigation": repr(vessel.navigation)}


def evaluate_waypoints(vessel: vessels.Vessel, waypoints: Any, profile: Any = None):
    """The search's summary (a :class:`~pytest_wpgen.search.Case`) of one waypoint set on the plan,
    under ``profile`` (a name; default the paper's)."""
    from . import profiles
    from .evaluate import EvaluationTask, evaluate_case
    from .search import SearchSpace

    profile = profiles.get(profile)
    vessel = profile.vessel_for(vessel)
    vessel.validate_plan(waypoints)
    space = SearchSpace.for_vessel(vessel, depth_bounds=profile.depth_bounds)
    task = EvaluationTask(vessel=vessel, plan=space.plan, worst_dist=space.max_distance,
                          classifier=profile.classifier_for(vessel.name),
                          unstable_denominator=profile.unstable_denominator)
    return evaluate_case(task, waypoints)


def _replayed_cases(config, item, vessel, run) -> tuple[list[CaseUnderTest], list[StoredExample]]:
    settings = config.stash[SETTINGS_KEY]
    if settings.db_dir is None:
        return [], []
    database = ExampleDatabase(settings.db_dir)
    examples, problems = database.load(item.nodeid, _database_configuration(vessel))
    config.stash[STATE_KEY].problems.extend(problems)
    cases, kept = [], []
    for example in examples:
        try:
            evaluated = evaluate_waypoints(vessel, example.waypoints, settings.profile)
        except ValueError as exc:  # no longer a valid plan for this vessel (e.g. navigation changed R_switch)
            config.stash[STATE_KEY].problems.append(f"{item.nodeid}: dropped stored example: {exc}")
            continue
        cases.append(CaseUnderTest(evaluated, vessel=vessel, plan=vessel.default_waypoints, seed=run.seed,
                                   replayed=True))
        kept.append(example)
    return cases, kept


def _update_database(config, item, vessel, replayed, stored, failures) -> None:
    settings = config.stash[SETTINGS_KEY]
    if settings.db_dir is None:
        return
    failed = {f.case.waypoints for f in failures}
    examples = []
    for case, example in zip(replayed, stored):
        examples.append(example.failed_again() if case.waypoints in failed else example.passed())
    known = {c.waypoints for c in replayed}
    for f in failures:
        if f.case.waypoints not in known:
            examples.append(StoredExample.new(f.case.waypoints.tolist()))
            known.add(f.case.waypoints)
    try:
        ExampleDatabase(settings.db_dir).save(item.nodeid, _database_configuration(vessel), examples)
    except OSError as exc:
        config.stash[STATE_KEY].problems.append(f"{item.nodeid}: example database not updated: {exc}")


def _record(config, item, cases_to_record, failures) -> tuple[str | None, str | None]:
    """Write recordings; return (path of the closest failing case's recording, problem)."""
    settings = config.stash[SETTINGS_KEY]
    if settings.record == "none":
        return None, None
    error_of = {id(f.case): f.error for f in failures}
    closest = closest_failure(failures).case if failures else None
    stem = safe_file_stem(item.nodeid)
    closest_path, problem = None, None
    for number, case in enumerate(cases_to_record):
        failed = id(case) in error_of
        if settings.record == "failures" and not failed:
            continue
        kind = "shrunk" if case.shrunk_from is not None else ("replay" if case.replayed else "case")
        name = f"{stem}__{kind}{number:03d}{'-failed' if failed else ''}.rrd"
        summary = f"# {item.nodeid}\n\n```\n{case.describe()}\n```\n"
        if failed:
            summary += f"\n**Failed:** `{type(error_of[id(case)]).__name__}: {error_of[id(case)]}`\n"
        try:
            path = write_recording(settings.record_dir / name, case.trajectory, plan=case.plan,
                                   leg_classes=case.leg_classes, summary=summary)
        except (RecordingError, OSError) as exc:
            problem = str(exc)
            config.stash[STATE_KEY].problems.append(f"{item.nodeid}: {exc}")
            break
        if case is closest:
            closest_path = str(path)
    return closest_path, problem


def _statistics(item, run, vessel, result, wall, checked, failures, replayed) -> SearchStatistics:
    from .analysis import hypervolume_2d, normalised_objectives
    from .search import SearchSpace

    space = SearchSpace.for_vessel(vessel)
    reference_unstable = evaluate_waypoints(vessels.get(vessel.name), vessel.default_waypoints).unstable
    front = list(result.front)
    objectives = normalised_objectives([c.dist for c in front], [c.unstable for c in front],
                                       space.max_distance, reference_unstable)
    counts = {"stable": 0, "unstable": 0, "missing": 0}
    for c in front:
        for cls in c.leg_classes:
            counts[cls] = counts.get(cls, 0) + 1
    return SearchStatistics(
        test_id=item.nodeid, vessel=vessel.name, strategy=run.strategy, budget=run.budget, seed=run.seed,
        evaluations=result.n_evaluations, wall_time=round(wall, 3), front_size=len(front),
        hypervolume=hypervolume_2d(objectives, (1.0, 0.0)), cases_checked=checked,
        failing_cases=len(failures), replayed_cases=replayed, class_counts=counts)


def _shrink(config, vessel, run, oracle, failures):
    """The closest failing case moved back toward the plan while the oracle still fails (or None)."""
    from . import profiles
    from .search import SearchSpace
    from .shrinking import shrink

    budget = config.stash[SETTINGS_KEY].shrink_budget
    if not failures or budget == 0:
        return None
    worst = closest_failure(failures)
    profile = config.stash[SETTINGS_KEY].profile
    space = SearchSpace.for_vessel(vessel, depth_bounds=profiles.get(profile).depth_bounds)
    error_type = type(worst.error)
    last_failure = {}

    def still_fails(waypoints):
        candidate = CaseUnderTest(evaluate_waypoints(vessel, waypoints, profile), vessel=vessel,
                                  plan=vessel.default_waypoints, seed=run.seed, shrunk_from=worst.case)
        found = check_cases(oracle, [candidate], failure_types=(pytest.fail.Exception,))
        if found and isinstance(found[0].error, error_type):
            last_failure[waypoints] = found[0]
            return True
        return False

    result = shrink(worst.case.waypoints, space.plan, still_fails, budget=budget,
                    feasible=lambda w: bool(space.feasible(space.encode(w))[0]))
    if not result.improved:
        return None
    return last_failure[result.waypoints]


@pytest.hookimpl(tryfirst=True)
def pytest_pyfunc_call(pyfuncitem: pytest.Function):
    marker = pyfuncitem.get_closest_marker(MARK_NAME)
    if marker is None:
        return None
    config = pyfuncitem.config
    if "case" not in pyfuncitem.fixturenames:
        raise pytest.UsageError(f"{pyfuncitem.nodeid}: a test decorated with @wpgen.search must take a 'case' argument")
    spec: SearchSpec = marker.args[0]
    run = effective_search(spec, config.stash[SETTINGS_KEY])
    slot: _CaseSlot = pyfuncitem.funcargs["case"]
    from . import profiles
    vessel = profiles.get(config.stash[SETTINGS_KEY].profile).vessel_for(
        apply_navigation(vessels.get(run.vessel), slot.navigation))

    replayed, stored = _replayed_cases(config, pyfuncitem, vessel, run)
    result, wall = _search_result(config, run, vessel, pyfuncitem.nodeid)
    replayed_sets = {c.waypoints for c in replayed}
    fresh = [CaseUnderTest(c, vessel=vessel, plan=vessel.default_waypoints, seed=run.seed, index=i)
             for i, c in select_cases(result, spec.cases, spec.max_cases) if c.waypoints not in replayed_sets]
    cases = replayed + fresh

    arguments = {name: pyfuncitem.funcargs[name] for name in pyfuncitem._fixtureinfo.argnames}

    def oracle(case: CaseUnderTest) -> None:
        pyfuncitem.obj(**{**arguments, "case": case})

    failures = check_cases(oracle, cases, failure_types=(pytest.fail.Exception,))
    shrunk = _shrink(config, vessel, run, oracle, failures)
    if shrunk is not None:
        failures = [*failures, shrunk]
    _update_database(config, pyfuncitem, vessel, replayed, stored, failures)
    recorded = cases + [shrunk.case] if shrunk is not None else cases
    recording, problem = _record(config, pyfuncitem, recorded, failures)
    stats = _statistics(pyfuncitem, run, vessel, result, wall, len(cases), failures, len(replayed))
    pyfuncitem.user_properties.append(("wpgen", stats.to_dict()))

    if failures:
        worst = closest_failure(failures)
        note = failure_note(failures, len(cases), test_id=pyfuncitem.nodeid, settings=run.describe(),
                            recording=recording, recording_problem=problem)
        error = worst.error
        if worst.case.describe() not in str(error):
            error.add_note(worst.case.describe())
        error.add_note(note)
        raise error
    return True


# ---- the controller side: statistics (they travel in user_properties under xdist) ------
class _SessionReporter:
    """Collects per-test statistics, saves/compares them and writes the summary."""

    def __init__(self, config: pytest.Config):
        self.config = config

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        if report.when != "call":
            return
        for name, value in report.user_properties:
            if name == "wpgen":
                self.config.stash[STATE_KEY].statistics[report.nodeid] = SearchStatistics.from_dict(value)

    def _comparison(self):
        settings = self.config.stash[SETTINGS_KEY]
        return compare_statistics(load_statistics(settings.rootdir, settings.compare),
                                  self.config.stash[STATE_KEY].statistics, settings.compare_fail)

    @pytest.hookimpl(trylast=True)
    def pytest_sessionfinish(self, session: pytest.Session, exitstatus: int) -> None:
        if hasattr(self.config, "workerinput"):
            return
        settings = self.config.stash[SETTINGS_KEY]
        state = self.config.stash[STATE_KEY]
        if settings.save and state.statistics:
            save_statistics(settings.rootdir, settings.save, state.statistics)
        if settings.compare and any(row.violations for row in self._comparison()):
            state.gate_failed = True
            if session.exitstatus == pytest.ExitCode.OK:
                session.exitstatus = pytest.ExitCode.TESTS_FAILED

    def pytest_terminal_summary(self, terminalreporter, exitstatus: int, config: pytest.Config) -> None:
        settings = config.stash[SETTINGS_KEY]
        state = config.stash[STATE_KEY]
        write = terminalreporter.write_line
        if state.problems:
            terminalreporter.section("wpgen problems")
            for problem in state.problems:
                write(problem)
        if settings.show_statistics and state.statistics:
            terminalreporter.section("wpgen statistics")
            for test_id, s in sorted(state.statistics.items()):
                pct = s.class_percentages()
                write(f"{test_id}:")
                write(f"  - {s.evaluations} evaluations ({s.vessel}, {s.strategy}, seed {s.seed}), "
                      f"search {s.wall_time:.1f} s")
                write(f"  - front of {s.front_size} cases, hypervolume {s.hypervolume:.4f}; front legs "
                      + ", ".join(f"{pct.get(k, 0):.0f}% {k}" for k in ("stable", "unstable", "missing")))
                write(f"  - {s.failing_cases} of {s.cases_checked} checked cases failed; "
                      f"{s.replayed_cases} replayed")
        if settings.save and state.statistics:
            write(f"wpgen: saved statistics of {len(state.statistics)} tests as {settings.save!r}")
        if settings.compare:
            terminalreporter.section(f"wpgen comparison with {settings.compare!r}")
            write(f"{'test':<60} {'HV before':>10} {'HV now':>10} {'change':>8} {'fail before':>12} {'fail now':>9}")
            for row in self._comparison():
                change = f"{row.hv_change_percent:+.1f}%" if row.hv_change_percent is not None else (
                    "new" if row.hv_before is None else "-")
                before = f"{row.hv_before:.4f}" if row.hv_before is not None else "-"
                fb = str(row.failures_before) if row.failures_before is not None else "-"
                write(f"{row.test_id[-60:]:<60} {before:>10} {row.hv_now:>10.4f} {change:>8} {fb:>12} "
                      f"{row.failures_now:>9}")
                for violation in row.violations:
                    write(f"    GATE FAILED: {violation}", red=True)
            if state.gate_failed:
                write(f"wpgen: navigation got worse than {settings.compare!r} ({OPT_COMPARE_FAIL})",
                      red=True, bold=True)
