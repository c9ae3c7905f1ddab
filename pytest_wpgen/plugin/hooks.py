"""pytest glue for pytest-wpgen: options, the ``wpgen_search`` marker, fixtures, reporting.

Everything of substance lives in the core: the options and their parsing in
:mod:`pytest_wpgen.plugin.options`, a marked test's checking, shrinking, storing, recording
and statistics in :class:`pytest_wpgen.testing.verdict.OracleRun`, the search in
:mod:`pytest_wpgen.engine`.  This module only connects them to pytest: it registers
the options, provides the fixtures, runs the search once per configuration per
session, hands each marked test to an ``OracleRun`` and reports.  Plugin state is
kept in ``config.stash``, never in module globals.
"""

from __future__ import annotations

import contextlib
import dataclasses
import inspect
import os
import sys
import time
import types
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import pytest

from .marker import MARK_NAME, SearchSpec, oracle_of
from .options import EffectiveSearch, Settings, effective_search, flag, options
from .options import parse_settings as _parse_settings

# Nothing heavy at import: pytest loads this module in every session of an environment
# where pytest-wpgen is installed.  The vessels (numba), the search (pymoo) and the
# core's checking are imported when a test uses a vessel fixture or the marker.
from ..testing.progress import TestProgress          # both light: pytest's own modules and the stdlib
from .terminal import PROGRESS_WHEN, ProgressWriter, failure_representation


# ---- options: one table, pytest_wpgen.plugin.options.Settings --------------------------------
def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("wpgen", "pytest-wpgen: search for waypoint changes that break navigation")
    for opt in options():
        if opt.is_flag:
            group.addoption(opt.flag, action="store_true", default=None, help=opt.help)
            parser.addini(opt.ini, opt.help, type="bool", default=False)
        else:
            group.addoption(opt.flag, action="store", default=None, metavar=opt.metavar,
                            help=opt.help.replace("%", "%%"))
            parser.addini(opt.ini, opt.help, default=None)


def parse_settings(config: pytest.Config) -> Settings:
    """The plugin's :class:`~pytest_wpgen.plugin.options.Settings` (a bad value is a ``pytest.UsageError``)."""
    ini_of = {opt.flag: opt.ini for opt in options()}

    def lookup(flag: str) -> tuple[Any, bool]:
        value = config.getoption(flag)
        if value is not None:
            return value, True
        return config.getini(ini_of[flag]), False

    try:
        return _parse_settings(lookup, config.rootpath)
    except ValueError as exc:
        raise pytest.UsageError(str(exc)) from None


# ---- session state ------------------------------------------------------------------
@dataclass
class SessionState:
    """Mutable per-session state (kept in ``config.stash``)."""

    searches: dict = field(default_factory=dict)        # search key -> (SearchResult, wall s)
    statistics: dict = field(default_factory=dict)      # test id -> SearchStatistics
    problems: list = field(default_factory=list)        # database/recording problems to report
    reference_unstable: dict = field(default_factory=dict)  # repr(vessel) -> fit_unstable of its own plan
    dask_client: Any = None                             # the session's distributed.Client (--wpgen-workers=ADDRESS)
    pool: Any = None                                    # the session's ProcessEvaluator (--wpgen-workers > 1)
    scheduler: Any = None                               # the session's SearchScheduler on that pool
    tickets: dict = field(default_factory=dict)         # search key -> SearchTicket (submitted, not yet taken)
    workers_ended: str | None = None                    # why worker processes cannot run here (under auto)
    gate_failed: bool = False


SETTINGS_KEY = pytest.StashKey[Settings]()
_REPORTER = "wpgen-session-reporter"
STATE_KEY = pytest.StashKey[SessionState]()
VERDICT_KEY = pytest.StashKey[Any]()         # on an item: the MarkedTestVerdict of its failed search


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers",
        f"{MARK_NAME}(spec): run a WPgen search and call the test once per case (use @wpgen.search(...))",
    )
    config.stash[SETTINGS_KEY] = parse_settings(config)
    config.stash[STATE_KEY] = SessionState()
    config.pluginmanager.register(_SessionReporter(config), _REPORTER)
    if _vessels_imported() or config.option.showfixtures or config.option.show_fixtures_per_test:
        _register_vessel_fixtures(config.pluginmanager)     # else at collection, when a test may use them
    settings = config.stash[SETTINGS_KEY]
    if settings.compare:
        try:
            from ..testing.gating import load_statistics

            load_statistics(settings.rootdir, settings.compare)
        except ValueError as exc:
            raise pytest.UsageError(f"{flag('compare')}: {exc}") from None


# ---- fixtures -------------------------------------------------------------------------
@pytest.fixture
def wpgen_navigation():
    """The navigation under test; override it in ``conftest.py``.

    Return None (each vessel's MSS navigation), a navigation dataclass of one vessel
    (e.g. ``MarinerNavigation(delta_h=800.0)``), or a mapping from vessel name to a
    navigation dataclass or to a dict of parameter changes.
    """
    return None


def apply_navigation(vessel: Any, navigation: Any) -> Any:
    """``vessel`` with the navigation the ``wpgen_navigation`` fixture gives for it."""
    from .. import vessels

    if navigation is None:
        return vessel
    if isinstance(navigation, Mapping):
        if vessel.name not in navigation:
            return vessel
        navigation = navigation[vessel.name]
        if isinstance(navigation, Mapping):
            return vessel.with_navigation(**navigation)
    if isinstance(navigation, type(vessel.navigation)):
        if isinstance(vessel, vessels.SimulatedVessel):
            return vessel.replace_navigation(navigation)
        return dataclasses.replace(vessel, navigation=navigation)
    if any(isinstance(navigation, type(vessels.get(name).navigation)) for name in vessels.names()):
        return vessel          # the navigation of another vessel: not this one's business
    raise pytest.UsageError(
        f"wpgen_navigation returned {type(navigation).__name__}; expected None, a vessel navigation "
        f"dataclass or a mapping from vessel name to one")


def _vessel_fixture(name: str):
    def fixture(wpgen_navigation):
        from .. import vessels

        return apply_navigation(vessels.get(name), wpgen_navigation)

    fixture.__name__ = name
    fixture.__doc__ = f"The {name} vessel (with the navigation of ``wpgen_navigation``)."
    return pytest.fixture(name=name)(fixture)


def _register_vessel_fixtures(manager: pytest.PytestPluginManager) -> None:
    """One fixture per registered vessel (``mariner``, ``remus100``, ..., your own), each a small
    plugin module named ``wpgen-vessel-<name>``; names that are no Python identifiers get none.

    A plugin module registered after collection still serves its fixtures: pytest looks up a
    fixture it did not know at collection when the test is set up.
    """
    from .. import vessels

    for name in vessels.names():
        plugin_name = f"wpgen-vessel-{name}"
        if name.isidentifier() and not manager.has_plugin(plugin_name):
            module = types.ModuleType(f"pytest_wpgen.vessel_fixtures.{name}", f"The {name} vessel fixture.")
            setattr(module, name, _vessel_fixture(name))
            manager.register(module, plugin_name)


def _vessels_imported() -> bool:
    return "pytest_wpgen.vessels" in sys.modules


def _needs_vessel_fixtures(items: list) -> bool:
    """Whether a collected test uses the marker or asks for a fixture pytest does not know (a vessel?)."""
    for item in items:
        if not isinstance(item, pytest.Function):
            continue
        if item.get_closest_marker(MARK_NAME) is not None:
            return True
        known = item._fixtureinfo.name2fixturedefs
        if any(name not in known and name != "request" for name in item.fixturenames):
            return True
    return False


def pytest_plugin_registered(plugin: Any, manager: pytest.PytestPluginManager) -> None:
    """A ``conftest.py`` may register vessels (``vessels.register``): give them fixtures too.

    Only after ``pytest_configure``, and only when the conftest imported the vessels
    (registering one does): no import on our side.
    """
    configured = manager.has_plugin(_REPORTER)
    if configured and _vessels_imported() \
            and str(getattr(plugin, "__file__", "") or "").endswith("conftest.py"):
        _register_vessel_fixtures(manager)


@dataclass(frozen=True)
class _CaseSlot:
    """What the ``case`` fixture provides before the plugin hands in each real case."""

    navigation: Any
    spec: SearchSpec | None = None       # the marker of this item when several are stacked


@pytest.fixture
def case(request: pytest.FixtureRequest, wpgen_navigation) -> Any:
    """The generated case under test (only in tests marked with ``@wpgen.search``)."""
    if request.node.get_closest_marker(MARK_NAME) is None:
        raise pytest.UsageError(
            f"{request.node.nodeid}: the 'case' fixture is only available in tests decorated with @wpgen.search(...)")
    return _CaseSlot(wpgen_navigation, getattr(request, "param", None))


# ---- collection: stacked markers, usage errors ----------------------------------------------
def _specs(item: Any) -> list[SearchSpec]:
    return [mark.args[0] for mark in item.iter_markers(MARK_NAME)]


def _spec_ids(specs: list[SearchSpec]) -> list[str]:
    names = [spec.vessel for spec in specs]
    return [name if names.count(name) == 1 else f"{name}-{i}" for i, name in enumerate(names)]


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    """Stacked ``@wpgen.search`` markers: one set of cases per marker, like stacked parametrize."""
    specs = _specs(metafunc.definition)
    if len(specs) > 1 and "case" in metafunc.fixturenames:
        metafunc.parametrize("case", specs, indirect=True, ids=_spec_ids(specs))


def _item_spec(item: pytest.Function) -> SearchSpec:
    callspec = getattr(item, "callspec", None)
    if callspec is not None and isinstance(callspec.params.get("case"), SearchSpec):
        return callspec.params["case"]
    return item.get_closest_marker(MARK_NAME).args[0]


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(session: pytest.Session, config: pytest.Config, items: list) -> None:
    """Vessel fixtures when some test may use them; marked tests that cannot run are usage errors."""
    if _needs_vessel_fixtures(items):
        _register_vessel_fixtures(config.pluginmanager)
    settings = config.stash[SETTINGS_KEY]
    problems = []
    for item in items:
        if not isinstance(item, pytest.Function) or item.get_closest_marker(MARK_NAME) is None:
            continue
        if "case" not in item.fixturenames:
            problems.append(f"{item.nodeid}: a test decorated with @wpgen.search must take a 'case' argument")
            continue
        if oracle_of(item.function) is None:
            problems.append(f"{item.nodeid}: marked with pytest.mark.{MARK_NAME} directly; decorate it with "
                            f"@wpgen.search(...) (the mark alone would run the test once, on no case)")
            continue
        try:
            effective_search(_item_spec(item), settings)
        except ValueError as exc:
            problems.append(f"{item.nodeid}: {exc}")
    if problems:
        raise pytest.UsageError("\n".join(problems))
    if not config.option.collectonly and any(isinstance(i, pytest.Function) and i.get_closest_marker(MARK_NAME)
                                             for i in items):
        workers = settings.workers
        if isinstance(workers, str) and workers != "auto":
            _dask_client(config, workers)        # an unreachable Dask scheduler: a usage error before any test


# ---- running a marked test ----------------------------------------------------------------
#: Seconds to wait for the Dask scheduler of ``--wpgen-workers=ADDRESS``.
DASK_CONNECT_TIMEOUT = 10.0


def _inner_workers(workers: int | str) -> int:
    """Simulation processes per search, so that xdist workers x processes <= cores.

    'auto' takes the cores' share of one xdist worker; an explicit number is capped
    by that share (a warning-free, oversubscription-free default under ``-n``).
    """
    from ..engine.workers import available_cores

    xdist = max(1, int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1") or 1))
    share = max(1, available_cores() // xdist)       # the cores this process may use, as "auto" reads everywhere
    return share if workers == "auto" else min(int(workers), share)


def _dask_client(config: pytest.Config, address: str) -> Any:
    """The session's client of the Dask cluster at ``address`` (connected once; a usage error if unreachable)."""
    state = config.stash[STATE_KEY]
    if state.dask_client is None:
        try:
            from distributed import Client
        except ImportError:
            raise pytest.UsageError(f"{flag('workers')}={address} needs dask.distributed: "
                                    f"pip install 'pytest-wpgen[dask]'") from None
        try:
            state.dask_client = Client(address, timeout=DASK_CONNECT_TIMEOUT, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise pytest.UsageError(f"{flag('workers')}: cannot reach the Dask scheduler at {address} "
                                    f"within {DASK_CONNECT_TIMEOUT:g} s: {reason}") from None
    return state.dask_client


def _workers_for(config: pytest.Config, search_request: Any) -> Any:
    """:func:`_search_workers` for one search: under ``auto`` a vessel that cannot be
    sent to worker processes is simulated in this one (``auto`` takes what the session can use;
    a number of workers asked for keeps its usage error naming the field that does not pickle)."""
    if config.stash[SETTINGS_KEY].workers == "auto":
        from ..engine.evaluate import check_picklable

        try:
            check_picklable(search_request.task())
        except ValueError:
            return 1
    return _search_workers(config)


def _workers_ended(config: pytest.Config, exc: BaseException) -> bool:
    """Under ``auto``, the first pool that lost a worker makes the session serial: ``auto`` takes what the
    session can use, and a machine on which worker processes die cannot use them.  Records why (reported
    among the problems) and says whether the search is to be run again in this process; a number of
    workers asked for keeps the error."""
    from ..engine.evaluate import WorkerProcessesEnded

    state = config.stash[STATE_KEY]
    if not isinstance(exc, WorkerProcessesEnded) or config.stash[SETTINGS_KEY].workers != "auto" \
            or state.workers_ended is not None:
        return False
    _discard_pool(config)
    state.workers_ended = str(exc).split("; ")[0]
    state.problems.append(f"wpgen: {state.workers_ended}; under {flag('workers')}=auto the session's searches "
                          f"run in this process from here on (the same results, serially; "
                          f"{flag('workers')}=N keeps it an error)")
    return True


def _search_workers(config: pytest.Config) -> Any:
    """What ``run_search`` gets as ``workers``: 1 (serial), the session's process pool, or the
    session's Dask client.

    The pool is started when a search first needs it and serves every later search of the
    session (a pool's start, a few seconds of spawning and importing per worker, is paid once);
    :func:`_discard_pool` ends it after a search that did not finish, and
    :func:`pytest_unconfigure` at the session's end.
    """
    workers = config.stash[SETTINGS_KEY].workers
    if isinstance(workers, str) and workers != "auto":
        return _dask_client(config, workers)
    state = config.stash[STATE_KEY]
    n = 1 if state.workers_ended is not None else _inner_workers(workers)
    if n == 1:
        return 1
    if state.pool is None:
        from ..engine.evaluate import ProcessEvaluator

        state.pool = ProcessEvaluator(n)
    return state.pool


@contextlib.contextmanager
def _session_workers(config: pytest.Config, search_request: Any):
    """The workers of one search (:func:`_workers_for`); a search that does not finish (a timeout,
    Ctrl-C, an error) ends the session's pool, whose workers may still be busy with it."""
    try:
        yield _workers_for(config, search_request)
    except BaseException:
        _discard_pool(config)
        raise


def _discard_pool(config: pytest.Config) -> None:
    """End the session's searches under way and its process pool (its workers may still be
    simulating: a timeout, Ctrl-C or an error stopped a search); the next search starts a new one,
    and a test whose search was under way runs it again."""
    state = config.stash.get(STATE_KEY, None)
    if state is None:
        return
    if state.scheduler is not None:
        scheduler, state.scheduler = state.scheduler, None
        state.tickets.clear()
        scheduler.close()
    if state.pool is not None:
        pool, state.pool = state.pool, None
        pool.close()


def pytest_unconfigure(config: pytest.Config) -> None:
    _discard_pool(config)
    state = config.stash.get(STATE_KEY, None)
    if state is not None and state.dask_client is not None:
        state.dask_client.close()
        state.dask_client = None


def _search_progress(writer: ProgressWriter, test_id: str, started: float):
    """A ``run_search`` progress callback feeding the ``search`` phase to ``writer``."""
    def progress(p: Any) -> None:
        missed = getattr(p, "best_missed_waypoint", None)
        detail = (f"front {p.front_size}, best unstable {p.best_unstable:.4g}"
                  + (f" (missed WP {missed})" if missed else ""))
        writer(TestProgress(test_id, "search", p.n_evaluations, p.budget, 0, time.perf_counter() - started, detail))

    return progress


def _search_key(run: EffectiveSearch, search_request: Any) -> tuple:
    """What makes two tests' searches one: the configuration, the vessel with its parameters and
    navigation, the profile."""
    return (run, repr(search_request.vessel), search_request.profile.name)


def _search_result(config: pytest.Config, run: EffectiveSearch, search_request: Any, item: pytest.Function,
                   navigation: Any, writer: ProgressWriter | None = None, started: float | None = None):
    """The search of ``search_request`` (a :class:`~pytest_wpgen.engine.request.SearchRequest`), shared
    by every test with the same configuration (``run``, the vessel and its navigation, the profile)
    in this session; and its wall time (s).

    On the session's process pool the search runs on the session's
    :class:`~pytest_wpgen.engine.scheduler.SearchScheduler`, and the searches of the later tests
    that this one already determines (:func:`_anticipate`) start with it: the workers compute
    whole populations of several searches at once, and those tests find their results waiting.

    A test that checks the front (``cases="front"``, the default) reads only the
    front's leg classes, so a search first needed by one classifies just those
    (``classify_cases="front"``): that saves the classification's share of every
    evaluation (a fifth to a third).  A later test of the same search that selects from every case gets
    the rest classified then (:func:`~pytest_wpgen.engine.classify_all`).
    """
    from ..engine import classify_all

    state = config.stash[STATE_KEY]
    key = _search_key(run, search_request)
    if key not in state.searches:
        if writer is not None and writer.enabled:
            from ..vessels import compile_notice

            notice = compile_notice(search_request.vessel, (search_request.pop_size, "lean"), (1, "full"))
            if notice:
                writer(TestProgress(item.nodeid, "compiling", 0, None, 0, 0.0, notice))
        began = time.perf_counter()
        progress = None if writer is None else _search_progress(writer, item.nodeid,
                                                                began if started is None else started)
        try:
            try:
                state.searches[key] = _run_search(config, key, search_request, item, navigation, progress, began)
            except Exception as exc:
                if not _workers_ended(config, exc):
                    raise
                state.searches[key] = _run_search(config, key, search_request, item, navigation, progress, began)
        finally:
            if writer is not None:
                writer.close()
    elif search_request.classify == "all":
        result, wall = state.searches[key]
        try:
            with _session_workers(config, search_request) as workers:
                classified = classify_all(result, search_request.vessel, workers=workers)
        except Exception as exc:
            if not _workers_ended(config, exc):
                raise
            classified = classify_all(result, search_request.vessel, workers=1)
        state.searches[key] = (classified, wall)
    return state.searches[key]


def _run_search(config: pytest.Config, key: tuple, search_request: Any, item: pytest.Function, navigation: Any,
                progress: Any, began: float) -> tuple[Any, float]:
    """The search and its wall time: on the session's scheduler (with the pool), else as it comes."""
    from ..engine import run_requests

    scheduler = _scheduler(config, _workers_for(config, search_request))
    if scheduler is not None:
        return _scheduled_search(config, scheduler, key, search_request, item, navigation, progress)
    with _session_workers(config, search_request) as workers:
        (result,) = run_requests([search_request.with_progress(progress)], workers=workers)
    return result, time.perf_counter() - began


def _scheduler(config: pytest.Config, workers: Any) -> Any:
    """The session's :class:`~pytest_wpgen.engine.scheduler.SearchScheduler` when ``workers`` is the
    session's process pool (None for one worker or a Dask cluster: their searches run as they come)."""
    state = config.stash[STATE_KEY]
    if state.pool is None or workers is not state.pool:
        return None
    if state.scheduler is None:
        from ..engine.scheduler import SearchScheduler

        state.scheduler = SearchScheduler(state.pool)
    return state.scheduler


def _scheduled_search(config: pytest.Config, scheduler: Any, key: tuple, search_request: Any,
                      item: pytest.Function, navigation: Any, progress: Any) -> tuple[Any, float]:
    """This test's search on the scheduler (submitted by an earlier test, or now, with the later
    tests' searches it determines); its result and wall time once it is done."""
    from ..engine.evaluate import WorkerProcessesEnded

    state = config.stash[STATE_KEY]
    ticket = state.tickets.pop(key, None)
    try:
        if ticket is None:
            ticket = scheduler.submit(search_request)      # a vessel workers cannot get: ValueError, as before
            _anticipate(config, scheduler, item, navigation)
        result = scheduler.wait(ticket, progress)
    except BaseException as exc:
        # a search's own error (a vessel that broke its contract) leaves the others running; a test
        # stopped while it waited (a time limit, Ctrl-C) or a pool that lost a worker ends them all
        if ticket is None or exc is not ticket.error or isinstance(exc, WorkerProcessesEnded):
            _discard_pool(config)
        raise
    return result, ticket.wall


def _anticipate(config: pytest.Config, scheduler: Any, item: pytest.Function, navigation: Any) -> None:
    """Submit the searches of the session's later marked tests that ``item`` already determines.

    A later test's search is known once its navigation is: a test whose ``wpgen_navigation`` is
    the same fixture definition as ``item``'s, not parametrized, gets ``navigation``, the value
    ``item`` got.  That is a guess for a fixture whose value depends on the test asking (it reads
    ``request.node``): the guess is then a search no test takes, never a wrong result, since a
    test takes a search only under its own request's key.  Not anticipated: tests with a
    ``skip``/``skipif`` mark, searches already done or submitted, a search whose request fails
    (its own test reports why), and everything in an xdist worker (it knows only the tests it is sent).
    """
    if hasattr(config, "workerinput"):
        return
    state, settings = config.stash[STATE_KEY], config.stash[SETTINGS_KEY]
    items = item.session.items
    if item not in items:
        return
    mine = _navigation_definition(item)
    if mine is None:
        return
    for later in items[items.index(item) + 1:]:
        if not isinstance(later, pytest.Function) or later.get_closest_marker(MARK_NAME) is None \
                or oracle_of(later.function) is None or _navigation_definition(later) is not mine \
                or any(later.get_closest_marker(name) is not None for name in ("skip", "skipif")):
            continue
        try:
            spec = _item_spec(later)
            search = effective_search(spec, settings)
            request = _search_request(spec, search, settings, apply_navigation(spec.resolve_vessel(), navigation))
            key = _search_key(search, request)
            if key in state.searches or key in state.tickets:
                continue
            state.tickets[key] = scheduler.submit(request)
        except Exception:  # noqa: BLE001 - a usage error, a bad navigation...: that test's own run says so
            continue


def _navigation_definition(item: pytest.Function) -> Any:
    """The ``wpgen_navigation`` fixture definition ``item`` gets its navigation from, or None when
    its value may differ from test to test of that definition (parametrized)."""
    definitions = item._fixtureinfo.name2fixturedefs.get("wpgen_navigation") or ()
    if not definitions:
        return None
    definition = definitions[-1]
    callspec = getattr(item, "callspec", None)
    if definition.params is not None or (callspec is not None and "wpgen_navigation" in callspec.params):
        return None
    return definition


def _search_request(spec: SearchSpec, search: EffectiveSearch, settings: Settings, vessel: Any) -> Any:
    """The one :class:`~pytest_wpgen.engine.request.SearchRequest` of a marked test: ``vessel`` (with
    the navigation under test) under the profile, with the marker's and the options' search."""
    from ..engine.request import SearchRequest

    # the paper's reading searches, and so simulates, beyond a depth rating: the profile decides the vessel
    return SearchRequest.resolve(
        vessel, search.strategy, search.budget, search.pop_size, search.seed, profile=settings.profile,
        classify_cases="front" if spec.cases == "front" else "all", simulation_timeout=settings.case_timeout)


def _reference_unstable(config: pytest.Config, reference: Any) -> float:
    """fit_unstable of the plan under the vessel as registered or given (before ``wpgen_navigation``),
    simulated once per session."""
    from ..testing.verdict import plan_unstable

    cache = config.stash[STATE_KEY].reference_unstable
    profile = config.stash[SETTINGS_KEY].profile
    key = (repr(reference), profile)
    if key not in cache:
        cache[key] = plan_unstable(reference, profile, config.stash[SETTINGS_KEY].case_timeout)
    return cache[key]


def run_marked_test(item: pytest.Function, oracle: Any, args: tuple, kwargs: dict) -> None:
    """Run a ``@wpgen.search`` test: its search, then ``oracle(*args, **kwargs)`` once per case.

    Called by the test that the decorator made (:mod:`pytest_wpgen.plugin.marker`), which pytest
    runs as any other test; ``kwargs`` are the test's fixtures (``case`` among them).
    Returns None when every checked case passed; raises the closest failing case's
    error, ``pytest.skip`` when the oracle skipped itself on every case, and fails a test
    that checked no case unless ``wpgen_empty = skip`` (:data:`EMPTY_CHOICES`).
    """
    __tracebackhide__ = True                  # pytest shows the oracle's frames, not ours
    if inspect.iscoroutinefunction(oracle) or inspect.isasyncgenfunction(oracle):
        pytest.fail(f"{item.nodeid}: async def functions are not supported by @wpgen.search (nothing would "
                    f"be awaited, nothing checked); write a synchronous test and run your coroutine inside it "
                    f"with asyncio.run(...)", pytrace=False)
    config = item.config
    settings = config.stash[SETTINGS_KEY]
    spec = _item_spec(item)
    search = effective_search(spec, settings)        # its ValueError is a usage error at collection
    from ..testing.verdict import OracleRun

    slot: _CaseSlot = kwargs["case"]
    _check_writable_folders(settings)
    reference = spec.resolve_vessel()          # a registered name's vessel, or the instance given
    started = time.perf_counter()
    writer = ProgressWriter(config, item, enabled=not settings.no_progress)
    try:
        # the one request of this test: the vessel with the navigation under test, its space, task, budget
        search_request = _search_request(spec, search, settings, apply_navigation(reference, slot.navigation))
        run = OracleRun(item.nodeid, search_request, search, settings, failure_types=(pytest.fail.Exception,),
                        skip_types=(pytest.skip.Exception,),
                        reference_unstable=_reference_unstable(config, reference), progress=writer, started=started)
        result, wall = _search_result(config, search, search_request, item, slot.navigation, writer, started)
    except ValueError as exc:               # what a search refuses (a vessel workers cannot get, ...)
        pytest.fail(f"wpgen: {exc}", pytrace=False)

    def check(case: Any) -> Any:
        __tracebackhide__ = True
        return oracle(*args, **{**kwargs, "case": case})

    try:
        verdict = run.run(check, result, wall=wall, selection=spec.cases, max_cases=spec.max_cases)
    finally:
        writer.close()
    config.stash[STATE_KEY].problems.extend(verdict.problems)
    item.user_properties.append(("wpgen", verdict.statistics.to_dict()))
    if verdict.failed:
        item.stash[VERDICT_KEY] = verdict
        raise verdict.error(notes=False)       # the report comes first, see pytest_runtest_makereport
    if not verdict.cases:
        reason = verdict.empty_reason(spec.cases)
        if settings.empty == "skip":
            pytest.skip(reason)
        pytest.fail(f"{reason}; or set wpgen_empty = skip to skip such a test instead", pytrace=False)
    if verdict.skipped:
        pytest.skip(verdict.skip_reason)


def _check_writable_folders(settings: Settings) -> None:
    """The folders a marked test writes, checked before its search (a failure naming the option)."""
    from ..files import check_writable_folder

    wanted = [("record_dir", settings.record_dir)] if settings.record != "none" else []
    if settings.db_dir is not None:
        wanted.append(("db_dir", settings.db_dir))
    for name, folder in wanted:
        try:
            check_writable_folder(folder)
        except ValueError as exc:
            pytest.fail(f"wpgen {flag(name)}: {exc} (failing cases and recordings would be lost: choose a "
                        f"writable folder, or {flag('db_dir')}=none / {flag('record')}=none)", pytrace=False)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    """A failed marked test's report: wpgen's report first, then the oracle's traceback."""
    report = yield
    verdict = item.stash.get(VERDICT_KEY, None)
    if verdict is not None and report.when == "call" and report.failed:
        report.longrepr = failure_representation(verdict.report(), report.longrepr, verdict.headline())
    return report


@pytest.hookimpl(tryfirst=True)
def pytest_report_teststatus(report: pytest.TestReport):
    """Progress reports from xdist workers are not test outcomes."""
    if report.when == PROGRESS_WHEN:
        return "", "", ""
    return None


# ---- the controller side: statistics (they travel in user_properties under xdist) ------
class _SessionReporter:
    """Collects per-test statistics, saves/compares them and writes the summary."""

    def __init__(self, config: pytest.Config):
        self.config = config
        self.progress = ProgressWriter(config)

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        if report.when == PROGRESS_WHEN:          # an xdist worker's progress, shown by the controller
            for name, value in report.user_properties:
                if name == PROGRESS_WHEN:
                    self.progress.show(TestProgress.from_dict(value))
            return
        if report.when != "call":
            return
        for name, value in report.user_properties:
            if name == "wpgen":
                from ..testing.gating import SearchStatistics

                self.config.stash[STATE_KEY].statistics[report.nodeid] = SearchStatistics.from_dict(value)

    def _comparison(self):
        settings = self.config.stash[SETTINGS_KEY]
        from ..testing.gating import compare_statistics, load_statistics

        return compare_statistics(load_statistics(settings.rootdir, settings.compare),
                                  self.config.stash[STATE_KEY].statistics, settings.compare_fail)

    @pytest.hookimpl(trylast=True)
    def pytest_sessionfinish(self, session: pytest.Session, exitstatus: int) -> None:
        if hasattr(self.config, "workerinput"):
            return
        settings = self.config.stash[SETTINGS_KEY]
        state = self.config.stash[STATE_KEY]
        if settings.save and state.statistics:
            from ..testing.gating import save_statistics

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
                      f"{s.replayed_cases} replayed" + (f"; {s.skipped_cases} skipped" if s.skipped_cases else ""))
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
                write(f"wpgen: navigation got worse than {settings.compare!r} ({flag('compare_fail')})",
                      red=True, bold=True)
