"""An evaluation campaign: every (vessel, approach, run) search, resumable, on processes or Dask.

A campaign is a :class:`CampaignSpec` (vessels x approaches x runs, one budget
and population size, a base seed).  It expands into :class:`CampaignTask`\\ s,
one search each, with a seed derived deterministically from the base seed, the
vessel, the approach and the run index (:func:`derive_seed`).  Layout of the
output folder::

    <out>/manifest.json                                    the spec, every task and seed, sessions, versions
    <out>/runs/<profile>/<vessel>/<approach>/run-000.json  one result per finished task

A campaign runs under one or more profiles (:mod:`pytest_wpgen.profiles`; the
same seeds under each).  Result files are compact by default
(:mod:`~wpgen_experiments.compact`: the fronts, their classes under every
profile, the convergence history; small enough to commit, so a campaign can be
resumed from the repository); ``result_form="full"`` keeps every case.  The
search itself classifies nothing: the front members are re-simulated and
classified afterwards, under every profile.

Each result file is written atomically by the coordinating process when its
task finishes, so an interrupted campaign (Ctrl-C, ``kill``, a lost machine)
never leaves a half-written result, loses only the tasks that were running,
and :func:`run_campaign` with the same spec skips every task whose file is
already there and valid.  The result files are the truth; the manifest's
per-task status is a convenience for people.

Backends (:class:`LocalBackend`, :class:`DaskBackend`) parallelise *tasks*, each
running one serial search (a population of 10 gives little parallelism inside
a search, a campaign has hundreds of independent searches).  With ``share=k``
a unit of work is a group of up to k searches on one vessel run in lockstep
in one process, their populations simulated as one batch (the vessels'
lockstep loops run more lanes at once); the results are the same.

>>> spec = CampaignSpec(vessels=("remus100",), approaches=("comb", "random"), runs=2, budget=20)
>>> [t.key for t in spec.tasks()]
['paper/remus100/comb/run-000', 'paper/remus100/random/run-000', 'paper/remus100/comb/run-001', 'paper/remus100/random/run-001']
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import time
import zlib
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pytest_wpgen.engine import approaches
from pytest_wpgen.profiles import DEFAULT as _DEFAULT_PROFILE
from pytest_wpgen.files import atomic_write_json, read_json
from pytest_wpgen.validation import integer
from pytest_wpgen.engine.workers import parse_workers
from .progress import CampaignProgress

__all__ = [
    "CAMPAIGN_FORMAT", "MANIFEST_NAME", "RUNS_DIR",
    "CampaignSpec", "CampaignTask", "CampaignOutcome", "TaskGroup", "derive_seed", "execute_task", "execute_tasks",
    "group_tasks",
    "LocalBackend", "DaskBackend", "make_backend", "run_campaign", "finished_result", "load_manifest",
]

#: The ``format`` tag of a campaign manifest.
CAMPAIGN_FORMAT = "pytest-wpgen/campaign/1"
#: File name of the manifest inside a campaign folder.
MANIFEST_NAME = "manifest.json"
#: Sub-folder of the result files.
RUNS_DIR = "runs"

_SEED_RULE = ("seed = numpy.random.SeedSequence([base_seed, crc32(vessel), crc32(approach), run])"
              ".generate_state(1, uint32)[0]  (crc32 of the UTF-8 name, zlib)")


def derive_seed(base_seed: int, vessel: str, approach: str, run: int) -> int:
    """The search seed of one task (an int in [0, 2**32)), the same on every machine and Python.

    Uses :class:`numpy.random.SeedSequence` over ``(base_seed, crc32(vessel),
    crc32(approach), run)``; unlike ``hash()`` this does not change between
    processes.
    """
    words = [int(base_seed), zlib.crc32(vessel.encode("utf-8")), zlib.crc32(approach.encode("utf-8")), int(run)]
    return int(np.random.SeedSequence(words).generate_state(1, dtype=np.uint32)[0])


@dataclass(frozen=True)
class CampaignTask:
    """One search of a campaign.

    run : the run index (0-based) within (vessel, approach).
    seed : the search seed (:func:`derive_seed`; the same under every profile).
    budget : simulations; pop_size : NSGA-II population / random-search batch.
    profile : the profile the search runs under; result_form : ``"compact"`` or ``"full"``.
    """

    vessel: str
    approach: str
    run: int
    seed: int
    budget: int
    pop_size: int
    profile: str = _DEFAULT_PROFILE
    result_form: str = "compact"

    def request(self) -> Any:
        """The task's search (a :class:`~pytest_wpgen.engine.request.SearchRequest`); it classifies
        nothing: the objectives do not need it, and the fronts are classified afterwards, under every
        profile, by re-simulation (:mod:`.compact`)."""
        from pytest_wpgen.engine import SearchRequest

        return SearchRequest.resolve(self.vessel, self.approach, self.budget, self.pop_size, self.seed,
                                     profile=self.profile, classify_cases=False)

    @property
    def key(self) -> str:
        """``"<profile>/<vessel>/<approach>/run-<run:03d>"``."""
        return f"{self.profile}/{self.vessel}/{self.approach}/run-{self.run:03d}"

    @property
    def relpath(self) -> str:
        """The result file, relative to the campaign folder (POSIX separators)."""
        return f"{RUNS_DIR}/{self.key}.json"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields plus ``key`` and ``file``."""
        return {"key": self.key, "profile": self.profile, "vessel": self.vessel, "approach": self.approach,
                "run": self.run, "seed": self.seed, "budget": self.budget, "pop_size": self.pop_size,
                "result_form": self.result_form, "file": self.relpath}


def _names(kind: str, values: Iterable[str], known: Sequence[str]) -> tuple[str, ...]:
    values = tuple(values)
    if not values:
        raise ValueError(f"no {kind} given; known: {', '.join(known)}")
    bad = [v for v in values if v not in known]
    if bad:
        raise ValueError(f"unknown {kind} {', '.join(map(repr, bad))}; known: {', '.join(known)}")
    dup = sorted({v for v in values if values.count(v) > 1})
    if dup:
        raise ValueError(f"{kind} listed twice: {', '.join(dup)}")
    return values


@dataclass(frozen=True)
class CampaignSpec:
    """What a campaign runs: ``vessels x approaches x range(runs)`` searches of ``budget`` simulations.

    approaches : run_search strategies (``"seed"``, ``"comb"``, ``"rnd"``, ``"random"``).
    seed : the base seed all task seeds derive from (:func:`derive_seed`).
    profiles : the profiles every search runs under (registered names; default the paper's).
    result_form : ``"compact"`` (default) or ``"full"`` result files.
    Raises ``ValueError`` naming the bad value.
    """

    vessels: tuple[str, ...]
    approaches: tuple[str, ...]
    runs: int
    budget: int
    pop_size: int = approaches.POP_SIZE
    seed: int = 0
    profiles: tuple[str, ...] = (_DEFAULT_PROFILE,)
    result_form: str = "compact"

    def __post_init__(self) -> None:
        from pytest_wpgen import profiles as _profiles
        from pytest_wpgen import vessels as _vessels
        from .compact import RESULT_FORMS

        object.__setattr__(self, "profiles", _names("profile", self.profiles, _profiles.names()))
        if self.result_form not in RESULT_FORMS:
            raise ValueError(f"unknown result form {self.result_form!r}; known: {', '.join(RESULT_FORMS)}")
        object.__setattr__(self, "vessels", _names("vessel", self.vessels, _vessels.names()))
        object.__setattr__(self, "approaches", _names("approach", self.approaches, approaches.names()))
        object.__setattr__(self, "runs", integer("runs", self.runs, 1))
        object.__setattr__(self, "pop_size", integer("pop_size", self.pop_size, 2))
        object.__setattr__(self, "budget", integer("budget", self.budget, 1))
        object.__setattr__(self, "seed", integer("seed", self.seed, 0))
        approaches.check_budget(self.budget, self.pop_size)

    def tasks(self) -> tuple[CampaignTask, ...]:
        """Every task, run-major (run 0 of every vessel and approach first, then run 1, ...).

        That order keeps an interrupted or partial campaign balanced: after any
        prefix, every (vessel, approach) has about the same number of runs.
        """
        return tuple(
            CampaignTask(vessel=v, approach=a, run=r, seed=derive_seed(self.seed, v, a, r),
                         budget=self.budget, pop_size=self.pop_size, profile=p, result_form=self.result_form)
            for r in range(self.runs) for p in self.profiles for v in self.vessels for a in self.approaches
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {"vessels": list(self.vessels), "approaches": list(self.approaches), "runs": self.runs,
                "budget": self.budget, "pop_size": self.pop_size, "seed": self.seed,
                "profiles": list(self.profiles), "result_form": self.result_form}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "CampaignSpec":
        """Inverse of :meth:`to_dict`."""
        return cls(vessels=tuple(data["vessels"]), approaches=tuple(data["approaches"]), runs=data["runs"],
                   budget=data["budget"], pop_size=data.get("pop_size", 10), seed=data.get("seed", 0),
                   profiles=tuple(data.get("profiles", ("paper",))),
                   result_form=data.get("result_form", "full"))


# ---- one task --------------------------------------------------------------------------
def execute_task(task: CampaignTask) -> Any:
    """Run the task's search serially; returns its compact or full result (``.to_dict()``, ``.timing``).

    The search classifies nothing (the objectives do not need it); the cases on
    its fronts are re-simulated and classified afterwards under every profile.
    The unit of work shipped to a process or a Dask worker (importable there).
    """
    (out,) = execute_tasks([task])
    return out


def execute_tasks(tasks: Sequence[CampaignTask]) -> list[Any]:
    """Run the tasks' searches together in this process; their results, in order.

    The searches advance in lockstep and the populations of those on the same
    vessel are simulated as one batch (:func:`~pytest_wpgen.run_searches`); each
    result equals :func:`execute_task`'s (but for its ``timing``).
    """
    from pytest_wpgen.engine import run_requests
    from .compact import compact_result, full_result

    requests = [task.request() for task in tasks]
    out = []
    for task, request, result in zip(tasks, requests, run_requests(requests, workers=1)):
        compact = compact_result(result, request.vessel)
        out.append(compact if task.result_form == "compact" else full_result(result, compact))
    return out


@dataclass(frozen=True)
class TaskGroup:
    """Tasks of one vessel run together in one process (:func:`execute_tasks`)."""

    tasks: tuple[CampaignTask, ...]

    @property
    def key(self) -> str:
        """The first task's key, and how many more there are."""
        first = self.tasks[0].key
        return first if len(self.tasks) == 1 else f"{first} (+{len(self.tasks) - 1})"


def group_tasks(tasks: Sequence[CampaignTask], share: int) -> list[TaskGroup]:
    """``tasks`` in groups of at most ``share`` tasks on the same vessel, in the order of their first tasks."""
    share = integer("share", share, 1)
    buckets: dict[str, list[CampaignTask]] = {}
    for task in tasks:
        buckets.setdefault(task.vessel, []).append(task)
    groups = [TaskGroup(tuple(bucket[i:i + share])) for bucket in buckets.values()
              for i in range(0, len(bucket), share)]
    position = {task.key: i for i, task in enumerate(tasks)}
    return sorted(groups, key=lambda g: position[g.tasks[0].key])


def _execute_group(group: TaskGroup) -> list[Any]:
    return execute_tasks(group.tasks)


def _ungrouped(stream: Iterable[tuple[TaskGroup, Any, str]]) -> Iterator[Completed]:
    """Per-task triples from a backend's per-group ones (a failed group fails each of its tasks)."""
    for group, results, error in stream:
        for i, task in enumerate(group.tasks):
            yield task, (None if error else results[i]), error


def finished_result(task: CampaignTask, path: str | os.PathLike) -> tuple[bool, str]:
    """Whether ``path`` holds the complete result of ``task``: ``(ok, reason if not)``.

    Complete means: a JSON search result (compact or full, as the task asks) of
    the same profile, vessel, approach, seed, budget and population size with
    ``budget`` evaluations, readable as ``wpgen report`` reads it (every objective a
    number; the same reader, so that a file the report would skip is re-run on
    resume).  Checked on the JSON fields (cheap: a resumed 10,000-evaluation
    campaign checks hundreds of files).
    """
    from pytest_wpgen.engine.result import RESULT_FORMAT
    from .compact import COMPACT_FORMAT

    path = Path(path)
    if not path.exists():
        return False, "missing"
    try:
        data = read_json(path)
    except (json.JSONDecodeError, UnicodeDecodeError, OSError) as exc:
        return False, f"unreadable ({str(exc).splitlines()[0] if str(exc) else type(exc).__name__})"
    wanted = COMPACT_FORMAT if task.result_form == "compact" else RESULT_FORMAT
    if not isinstance(data, dict) or data.get("format") not in (RESULT_FORMAT, COMPACT_FORMAT):
        return False, "not a pytest-wpgen search result"
    if data.get("format") != wanted:
        return False, f"a {data.get('format')} file where the campaign writes {wanted}"
    expected = {"vessel": task.vessel, "strategy": task.approach, "seed": task.seed, "budget": task.budget,
                "pop_size": task.pop_size}
    wrong = [f"{k} {data.get(k)!r} (expected {v!r})" for k, v in expected.items() if data.get(k) != v]
    saved_profile = (data.get("settings") or {}).get("profile") or {}
    profile = saved_profile.get("name", "paper") if isinstance(saved_profile, dict) else None
    if profile != task.profile:
        wrong.append(f"profile {profile!r} (expected {task.profile!r})")
    else:
        changed = _changed_profile_fields(saved_profile, task.profile)
        if changed:
            return False, (f"made under an earlier reading of profile {task.profile!r} "
                           f"({', '.join(changed)} differ from the profile's now)")
    if wrong:
        return False, "belongs to another task: " + ", ".join(wrong)
    cases = data.get("cases")
    n = data.get("n_evaluations") if data.get("format") == COMPACT_FORMAT else \
        (len(cases) if isinstance(cases, list) else 0)
    if n != task.budget:
        return False, f"incomplete: {n} of {task.budget} evaluations"
    from .results import read_result_json

    try:
        read_result_json(data, str(path))
    except ValueError as exc:
        return False, str(exc)
    return True, ""


def _changed_profile_fields(saved: Mapping[str, Any], name: str) -> list[str]:
    """The fields of the registered profile ``name`` that a run file's saved profile does not have
    (a field the file predates counts at its default): a profile's definition may change between
    sessions of a campaign, and a run made under the earlier one is not a run of the profile now.
    The fields that only say how results are read (:data:`~pytest_wpgen.profiles.READING_FIELDS`)
    do not count."""
    from pytest_wpgen import profiles
    from pytest_wpgen.engine.request import profile_from_settings

    if name not in profiles.names():
        return []
    now = profiles.get(name).to_dict()
    then = profile_from_settings({"profile": dict(saved)}).to_dict()
    ignored = ("name", "description", *profiles.READING_FIELDS)
    return sorted(k for k in now if k not in ignored and then.get(k) != now[k])


# ---- backends --------------------------------------------------------------------------
#: What a backend yields per task: (task, result, error message or "").
Completed = tuple[CampaignTask, Any, str]


def _error_text(exc: BaseException) -> str:
    text = str(exc).splitlines()[0] if str(exc) else ""
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _guarded(fn: Callable[[CampaignTask], Any], task: CampaignTask) -> Completed:
    """``fn(task)`` as a :data:`Completed` triple, an exception becoming its message."""
    try:
        return task, fn(task), ""
    except Exception as exc:  # noqa: BLE001 -- one failing task must not stop the campaign
        return task, None, _error_text(exc)


def _ignore_sigint() -> None:
    """Pool-worker initialiser: Ctrl-C is the coordinator's to handle (it terminates the pool); a
    coordinator killed outright takes its workers with it (:func:`~pytest_wpgen.engine.workers.end_with_parent`)."""
    import signal

    from pytest_wpgen.engine.workers import end_with_parent

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    end_with_parent()


class LocalBackend:
    """Tasks on this machine: in this process (``workers=1``) or in ``workers`` spawned processes.

    Results come back as tasks finish (not in submission order).  Each worker process
    runs one task at a time in a lane of its own, so a worker that dies (``kill -9``,
    the out-of-memory killer) takes down only its own task: that task is started
    again in a fresh process, up to :attr:`attempts` times, and then reported failed
    with a message saying so - never a hang.  Leaving the iteration early (an
    interrupt) terminates the workers at once: the running tasks are lost (their
    files were never written), the finished ones are kept.
    """

    #: How many times a task is started before its dying worker counts as its failure.
    attempts = 3

    def __init__(self, workers: int = 1):
        self.workers = integer("workers", workers, 1)

    @property
    def description(self) -> str:
        """Human-readable backend name, recorded in the manifest."""
        return "in-process" if self.workers == 1 else f"local processes ({self.workers})"

    def run(self, fn: Callable[[CampaignTask], Any], tasks: Sequence[CampaignTask]) -> Iterator[Completed]:
        """Yield ``(task, result, "")`` or ``(task, None, error)`` for every task, as they finish."""
        if self.workers == 1 or len(tasks) <= 1:
            for task in tasks:
                yield _guarded(fn, task)
            return
        import collections
        import multiprocessing
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
        from concurrent.futures.process import BrokenProcessPool

        context = multiprocessing.get_context("spawn")
        lanes: list[Any] = [None] * min(self.workers, len(tasks))     # one single-process pool per lane
        running: dict[Any, tuple[CampaignTask, int]] = {}              # future -> (task, lane)
        queue = collections.deque(tasks)
        starts: dict[str, int] = {}
        try:
            while queue or running:
                busy = {lane for _, lane in running.values()}
                for lane in (i for i in range(len(lanes)) if i not in busy):
                    if not queue:
                        break
                    if lanes[lane] is None:
                        lanes[lane] = ProcessPoolExecutor(1, mp_context=context, initializer=_ignore_sigint)
                    task = queue.popleft()
                    starts[task.key] = starts.get(task.key, 0) + 1
                    running[lanes[lane].submit(_guarded, fn, task)] = (task, lane)
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    task, lane = running.pop(future)
                    try:
                        completed = future.result()
                    except BrokenProcessPool:           # this lane's worker died running this task
                        _terminate(lanes[lane])
                        lanes[lane] = None
                        if starts[task.key] < self.attempts:
                            queue.append(task)
                            continue
                        completed = (task, None, f"a worker process died while running this task, "
                                                 f"{starts[task.key]} times (killed, e.g. by the out-of-memory "
                                                 f"killer?); not retried")
                    yield completed
        finally:
            for pool in lanes:
                if pool is not None:
                    _terminate(pool)


def _terminate(pool: Any) -> None:
    """Stop a process pool now: cancel what has not started, end the worker processes."""
    if hasattr(pool, "terminate_workers"):          # Python >= 3.14 (it shuts the pool down too)
        pool.terminate_workers()
        return
    # taken before shutdown(), which forgets them: the running tasks would then go on to
    # their end, and the interpreter's exit would wait for them
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(timeout=5)


class DaskBackend:
    """Tasks on a ``dask.distributed`` cluster: a scheduler address or a ``Client``.

    The workers must be able to import ``pytest_wpgen``; they need no shared
    file system (results travel back to this process, which writes the files).
    A client given by the caller is left open; one made from an address is closed.
    ``timeout`` : seconds to wait for the scheduler to answer.
    """

    def __init__(self, scheduler: Any, timeout: float = 10.0):
        self.scheduler = scheduler
        self.timeout = float(timeout)

    @property
    def description(self) -> str:
        """Human-readable backend name, recorded in the manifest."""
        address = self.scheduler if isinstance(self.scheduler, str) else getattr(self.scheduler, "scheduler_info",
                                                                                lambda: {})().get("address", "?")
        return f"dask.distributed ({address})"

    def run(self, fn: Callable[[CampaignTask], Any], tasks: Sequence[CampaignTask]) -> Iterator[Completed]:
        """Yield ``(task, result, "")`` or ``(task, None, error)`` for every task, as they finish."""
        try:
            from distributed import Client, as_completed
        except ImportError as exc:  # pragma: no cover - optional dependency
            raise ImportError("the Dask backend needs 'distributed' (pip install pytest-wpgen[dask])") from exc
        owned = isinstance(self.scheduler, str)
        if owned:
            try:
                client = Client(self.scheduler, timeout=self.timeout)
            except OSError as exc:
                raise OSError(f"cannot reach the Dask scheduler at {self.scheduler}: {_error_text(exc)}") from None
        else:
            client = self.scheduler
        futures = {}
        try:
            for task in tasks:
                future = client.submit(fn, task, pure=False, key=f"wpgen-{task.key}-{time.time_ns()}")
                futures[future] = task
            for future in as_completed(list(futures)):
                task = futures[future]
                try:
                    yield task, future.result(), ""
                except Exception as exc:  # noqa: BLE001
                    yield task, None, _error_text(exc)
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                client.cancel(pending)
            if owned:
                client.close()


def make_backend(workers: Any = "auto", scheduler: Any = None) -> LocalBackend | DaskBackend:
    """``DaskBackend(scheduler)`` when a scheduler (address or Client) is given, else ``LocalBackend``.

    ``workers``: a number of processes, or ``"auto"`` (one per available core).
    """
    if scheduler is not None:
        if isinstance(scheduler, str) and ":" not in scheduler:
            raise ValueError(f"scheduler must be an address like tcp://host:8786; got {scheduler!r}")
        return DaskBackend(scheduler)
    workers = parse_workers(workers)
    if workers == "auto":
        from pytest_wpgen.engine.workers import available_cores

        workers = available_cores()
    elif isinstance(workers, str):
        raise ValueError(f"{workers!r} is a scheduler address: give it as scheduler=, not workers=")
    return LocalBackend(workers)


# ---- the manifest ----------------------------------------------------------------------
def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def _versions() -> dict[str, str]:
    from pytest_wpgen.environment import versions

    return versions()


def load_manifest(folder: str | os.PathLike) -> dict[str, Any] | None:
    """The manifest of a campaign folder, None when there is none; ``ValueError`` when it is not one."""
    path = Path(folder) / MANIFEST_NAME
    if not path.exists():
        return None
    try:
        data = read_json(path)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path} is not valid JSON ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != CAMPAIGN_FORMAT:
        raise ValueError(f"{path} is not a pytest-wpgen campaign manifest (format {CAMPAIGN_FORMAT!r})")
    return data


def _check_compatible(folder: Path, manifest: Mapping[str, Any] | None, spec: CampaignSpec) -> None:
    if manifest is None:
        if folder.exists() and any(p.name != RUNS_DIR for p in folder.iterdir()):
            raise ValueError(f"{folder} is not empty and has no {MANIFEST_NAME}; use a new or empty folder")
        return
    old = manifest.get("spec", {})
    old = {"result_form": "full", **old}
    fixed = [(k, old.get(k), getattr(spec, k)) for k in ("budget", "pop_size", "seed", "result_form")
             if old.get(k) != getattr(spec, k)]
    if fixed:
        diffs = ", ".join(f"{k} {new} (the campaign has {was})" for k, was, new in fixed)
        raise ValueError(f"{folder} holds a campaign with other settings: {diffs}; use another folder "
                         f"(vessels, approaches, profiles and runs may change, budget, pop size, seed and "
                         f"result form may not)")


@dataclass(frozen=True)
class CampaignOutcome:
    """What one call of :func:`run_campaign` did.

    ran : keys of the tasks finished in this session.
    skipped : keys whose result file was already complete.
    failed : key -> error message of the tasks that raised.
    replaced : key -> why an existing file was not a valid result (renamed to ``*.bad``).
    interrupted : the session stopped early (KeyboardInterrupt); re-run to resume.
    wall : seconds.
    """

    folder: Path
    ran: tuple[str, ...]
    skipped: tuple[str, ...]
    failed: Mapping[str, str] = field(default_factory=dict)
    replaced: Mapping[str, str] = field(default_factory=dict)
    interrupted: bool = False
    wall: float = 0.0

    @property
    def complete(self) -> bool:
        """Every task of the spec has its result file."""
        return not self.failed and not self.interrupted


def _write_manifest(path: Path, spec: CampaignSpec, tasks: Sequence[CampaignTask], status: Mapping[str, dict],
                    sessions: list[dict]) -> None:
    from pytest_wpgen import profiles

    atomic_write_json(path, {
        "format": CAMPAIGN_FORMAT,
        "spec": spec.to_dict(),
        "seed_rule": _SEED_RULE,
        "layout": f"{RUNS_DIR}/<profile>/<vessel>/<approach>/run-<run:03d>.json, one pytest-wpgen "
                  f"{spec.result_form} search result each",
        "profiles": {name: profiles.get(name).to_dict() for name in spec.profiles},
        "tasks": [{**t.to_dict(), **status.get(t.key, {"status": "pending"})} for t in tasks],
        "sessions": sessions,
        "versions": _versions(),
        "updated": _now(),
    })


def run_campaign(spec: CampaignSpec, folder: str | os.PathLike, backend: Any = None,
                 progress: Callable[[CampaignProgress], Any] | None = None,
                 command: Sequence[str] | None = None,
                 execute: Callable[[CampaignTask], Any] = execute_task, share: int = 1) -> CampaignOutcome:
    """Run every task of ``spec`` whose result is not yet in ``folder``; resumable.

    backend : a :class:`LocalBackend` / :class:`DaskBackend` (default: in-process).
    progress : called with a :class:`CampaignProgress` at the start and after every task.
    command : the command line, recorded in the manifest.
    execute : the task function (default :func:`execute_task`; must pickle for
        process and Dask backends).
    share : with more than 1, pending tasks of one vessel run in groups of up to
        ``share`` searches in one process (:func:`group_tasks`, :func:`execute_tasks`),
        their populations simulated together; the results are the same, a
        group's files are written when the group finishes, and an interrupt
        loses the groups that were running.  Needs the default ``execute``.

    A KeyboardInterrupt stops the session cleanly (finished results are kept,
    the manifest is updated) and is reported as ``interrupted``.  Raises
    ``ValueError`` when ``folder`` holds a campaign with another budget, pop
    size or seed, or is a non-empty folder without a manifest.
    """
    if not isinstance(spec, CampaignSpec):
        raise ValueError(f"spec must be a CampaignSpec; got {spec!r}")
    share = integer("share", share, 1)
    if share > 1 and execute is not execute_task:
        raise ValueError("share > 1 runs the default searches together (execute_tasks); "
                         "a custom execute runs one task at a time: use share=1")
    backend = LocalBackend(1) if backend is None else backend
    folder = Path(folder)
    manifest = load_manifest(folder)
    _check_compatible(folder, manifest, spec)
    folder.mkdir(parents=True, exist_ok=True)
    manifest_path = folder / MANIFEST_NAME
    sessions = list(manifest.get("sessions", [])) if manifest else []
    old_status = {t.get("key"): {k: t[k] for k in ("status", "wall", "finished", "error") if k in t}
                  for t in (manifest.get("tasks", []) if manifest else []) if isinstance(t, dict)}
    start = time.perf_counter()
    tasks = spec.tasks()

    status: dict[str, dict] = {}
    skipped, pending, replaced = [], [], {}
    for task in tasks:
        path = folder / task.relpath
        ok, why = finished_result(task, path)
        if ok:
            skipped.append(task.key)
            status[task.key] = old_status.get(task.key, {}) | {"status": "done"}
            continue
        if path.exists():
            replaced[task.key] = why
            os.replace(path, path.with_name(path.name + ".bad"))
        pending.append(task)
        status[task.key] = {"status": "pending"}

    session = {"started": _now(), "command": list(command) if command is not None else None,
               "backend": getattr(backend, "description", type(backend).__name__),
               "skipped": len(skipped), "ran": 0, "failed": 0, "interrupted": False, "versions": _versions()}
    sessions.append(session)
    _write_manifest(manifest_path, spec, tasks, status, sessions)

    ran, failed = [], {}
    interrupted = False

    def report(last: str = "", wall: float = math.nan) -> None:
        if progress is not None:
            progress(CampaignProgress(total=len(tasks), skipped=len(skipped), finished=len(ran) + len(failed),
                                      failed=len(failed), elapsed=time.perf_counter() - start, last=last,
                                      last_wall=wall))

    report()
    if not pending:
        stream = completed = iter(())
    elif share == 1:
        stream = completed = backend.run(execute, pending)
    else:
        stream = backend.run(_execute_group, group_tasks(pending, share))
        completed = _ungrouped(stream)
    try:
        for task, result, error in completed:
            if error:
                failed[task.key] = error
                status[task.key] = {"status": "failed", "error": error, "finished": _now()}
                wall = math.nan
            else:
                atomic_write_json(folder / task.relpath, result.to_dict(), indent=None)
                wall = float(result.timing.get("wall", math.nan)) if result.timing else math.nan
                ran.append(task.key)
                status[task.key] = {"status": "done", "wall": wall, "finished": _now()}
            session.update(ran=len(ran), failed=len(failed), updated=_now())
            _write_manifest(manifest_path, spec, tasks, status, sessions)
            report(task.key, wall)
    except KeyboardInterrupt:
        interrupted = True
    except BaseException as exc:
        session["error"] = _error_text(exc)
        raise
    finally:
        close = getattr(stream, "close", None)
        if close is not None:
            close()
        session.update(ran=len(ran), failed=len(failed), interrupted=interrupted, finished=_now(),
                       wall=time.perf_counter() - start)
        _write_manifest(manifest_path, spec, tasks, status, sessions)
    return CampaignOutcome(folder=folder, ran=tuple(ran), skipped=tuple(skipped), failed=failed,
                           replaced=replaced, interrupted=interrupted, wall=time.perf_counter() - start)

