"""Evaluating waypoint sets: a batch of simulations -> one :class:`~pytest_wpgen.engine.Case` each.

:func:`evaluate_batch` is the unit of work: the vessel simulates the whole
batch in lockstep (:meth:`~pytest_wpgen.vessels.Vessel.simulate_batch`, lean
log: only what the objectives and the classification read), then
:func:`summarise_lanes` turns the lanes into cases.  An :class:`Evaluator` runs
it on one of three backends:

* :class:`SerialEvaluator` — the whole batch in this process;
* :class:`ProcessEvaluator` — a ``spawn`` process pool, each worker one
  contiguous share of the batch (safe with numba and on every OS; scripts that
  use it need the usual ``if __name__ == "__main__":`` guard);
* :class:`DaskEvaluator` — a ``dask.distributed`` cluster, one share per worker
  thread (a ``Client``, or a scheduler address; the workers must be able to
  import ``pytest_wpgen``).

A lane's result depends only on its own waypoints (never on the batch size or
its neighbours) and results come back in submission order, so a search gives
identical results on every backend and worker count.  :func:`make_evaluator`
turns the ``workers=`` argument of :func:`~pytest_wpgen.run_search` into a backend.
"""

from __future__ import annotations

import multiprocessing
import threading
from collections.abc import Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .fitness import DISTANCE_FORMS, MIN_SPAN, UNSTABLE_DENOMINATORS, fit_dist_wps, fit_unstable
from .timelimit import time_limit
from .classify import SIGNALS, ClassifierSettings, LaneRecord, classify_lanes
from .result import Case
from ..vessels import LeanTrajectory, Vessel
from ..vessels import VesselContractError
from ..waypoints import Waypoints
from ..validation import integer
from .workers import AUTO, available_cores, end_with_parent, parse_workers

__all__ = [
    "EvaluationTask", "evaluate_case", "evaluate_batch", "timed_out", "SIMULATION_TIMED_OUT", "check_picklable", "simulate_lanes", "summarise", "summarise_lanes", "lane_groups", "shares", "vector_shares",
    "Evaluator", "SerialEvaluator", "ProcessEvaluator", "DaskEvaluator", "make_evaluator", "available_cores",
    "WorkerProcessesEnded",
]

#: Signals a lean log holds, by name (``LeanTrajectory`` fields); the others need the full log.
LEAN_SIGNALS = ("roll", "pitch", "yaw", "surge", "sway")


@dataclass(frozen=True)
class EvaluationTask:
    """What every evaluation of one search shares (pickled to workers).

    vessel : the :class:`~pytest_wpgen.vessels.Vessel` (with its navigation).
    plan : the original plan W_o.
    worst_dist : fit_distWPs given to a diverged case (m; the space's largest).
    classifier : how legs are classified.
    unstable_denominator : ``"plan"`` (paper) or ``"switch"`` (authors' code).
    distance : fit_distWPs' form, ``"euclidean"`` (paper, eq. 1) or ``"sum"`` (authors' code).
    min_span : the floor (m) of a leg's travelled span under the ``"switch"`` denominator.
    classify : classify every case's legs (False: ``leg_classes`` stays empty; a
        campaign classifies only the front members afterwards, by re-simulation).
    simulation_timeout : seconds one waypoint set's simulation may take (None: no limit);
        a simulation that runs longer is stopped (``SIGALRM``, in the process that runs
        it) and its case is a failed one whose ``error`` says so.  Compiled kernels are
        interrupted only when they return (the MSS vessels' always do); a Python
        ``simulate()`` that loops forever is stopped where it is.
    """

    vessel: Any
    plan: Waypoints
    worst_dist: float
    classifier: ClassifierSettings = field(default_factory=ClassifierSettings)
    unstable_denominator: str = "plan"
    classify: bool = True
    simulation_timeout: float | None = None
    distance: str = "euclidean"
    min_span: float = MIN_SPAN

    def __post_init__(self) -> None:
        if self.unstable_denominator not in UNSTABLE_DENOMINATORS:
            raise ValueError(
                f"unknown fit_unstable denominator {self.unstable_denominator!r}; "
                f"known: {', '.join(UNSTABLE_DENOMINATORS)}"
            )
        if self.distance not in DISTANCE_FORMS:
            raise ValueError(f"unknown fit_distWPs form {self.distance!r}; known: {', '.join(DISTANCE_FORMS)}")
        if not (isinstance(self.min_span, (int, float)) and 0.0 < self.min_span < float("inf")):
            raise ValueError(f"min_span must be a positive number of metres; got {self.min_span!r}")

    @property
    def log(self) -> str:
        """The simulation log the evaluation needs: ``"lean"`` unless the classifier reads a signal it lacks."""
        return "lean" if set(self.classifier.signals) <= set(LEAN_SIGNALS) else "full"


# ---- lanes -> cases -----------------------------------------------------------------------
def lane_signal(lane: Any, name: str) -> np.ndarray:
    """The classification signal ``name`` (:data:`~pytest_wpgen.engine.classify.SIGNALS`) of a lane, (K,).

    A lean lane holds it as a field of that name; a full
    :class:`~pytest_wpgen.vessels.Trajectory` in a column of ``attitude`` / ``velocity``.
    """
    if hasattr(lane, name):
        # contiguous: a lean lane's fields are strided views of the batch log, and the
        # classifier passes over each signal several times
        return np.ascontiguousarray(getattr(lane, name), dtype=np.float64)
    attribute, column, _ = SIGNALS[name]
    return np.ascontiguousarray(getattr(lane, attribute)[:, column], dtype=np.float64)


def _positions_at(lane: Any, rows: Any, dim: int) -> np.ndarray:
    """(len(rows), dim) NED positions (m) of a lane at the sample ``rows`` (a lean lane's
    (K, 3) ``position`` is a new array: only the rows asked for are read)."""
    rows = np.asarray(rows, dtype=np.int64)
    if isinstance(lane, LeanTrajectory):
        return np.stack([axis[rows] for axis in (lane.x, lane.y, lane.z)[:dim]], axis=1)
    return np.asarray(lane.position)[rows, :dim]


def _classify_lanes(lanes: Sequence[Any], settings: ClassifierSettings, r_switch: float) -> list[tuple[str, ...]]:
    """The leg classes of each (finished, non-diverged) lane: the search's one call into the
    classifier (:func:`~pytest_wpgen.engine.classify.classify_lanes`, batched over lanes and legs)."""
    by_position = settings.leg_split == "r-switch"        # the only split that reads the positions
    records = []
    for lane in lanes:
        n_legs = lane.waypoints.n - 1
        records.append(LaneRecord(leg=np.asarray(lane.leg), n_legs=n_legs,
                                  signals={name: lane_signal(lane, name) for name in settings.signals},
                                  n_completed=min(len(lane.switch_times), n_legs),
                                  position=np.asarray(lane.position) if by_position else None,
                                  waypoints=np.asarray(lane.waypoints.array) if by_position else None))
    return classify_lanes(records, settings, r_switch)


def _switch_positions(lane: Any, dim: int) -> np.ndarray:
    """(S, dim) vessel positions (m) at the rows where the guidance switched waypoint."""
    rows = np.searchsorted(np.asarray(lane.t), np.asarray(lane.switch_times, dtype=np.float64))
    return _positions_at(lane, rows, dim)


def _unstable(task: EvaluationTask, lane: Any, counts: np.ndarray, switch_positions: np.ndarray) -> float:
    if task.unstable_denominator == "switch":
        first, last = _positions_at(lane, [0, len(lane.leg) - 1], lane.waypoints.dim)
        n_used = int(np.count_nonzero(counts))
        ends = [first, *switch_positions]
        if len(ends) < n_used + 1:                            # the run ended on an unfinished leg
            ends.append(last)
        return fit_unstable(counts, task.plan, "switch", np.asarray(ends[: n_used + 1]), task.min_span)
    return fit_unstable(counts, task.plan, "plan")


def summarise_lanes(task: EvaluationTask, lanes: Sequence[Any]) -> list[Case]:
    """The :class:`Case` of each simulated lane (a ``LeanTrajectory`` or a full ``Trajectory``).

    A diverged lane gets the worst objectives and every leg ``"missing"``, with
    the counts and switches logged before it blew up.
    """
    finished = [lane for lane in lanes if not lane.diverged] if task.classify else []
    classes = iter(_classify_lanes(finished, task.classifier, task.vessel.r_switch))
    cases = []
    for lane in lanes:
        waypoints = lane.waypoints
        counts = np.asarray(lane.leg_counts())
        switch_positions = _switch_positions(lane, waypoints.dim)
        summary = {
            "waypoints": waypoints,
            "leg_counts": tuple(int(c) for c in counts),
            "switch_times": tuple(float(t) for t in lane.switch_times),
            "switch_positions": tuple(tuple(float(v) for v in p) for p in switch_positions),
        }
        if lane.diverged:
            cases.append(Case(dist=float(task.worst_dist), unstable=0.0, leg_classes=("missing",) * (waypoints.n - 1),
                              reached_all=False, diverged=True, **summary))
        else:
            cases.append(Case(dist=fit_dist_wps(task.plan, waypoints, task.distance),
                              unstable=_unstable(task, lane, counts, switch_positions),
                              leg_classes=next(classes) if task.classify else (),
                              reached_all=bool(lane.reached_all), diverged=False,
                              **summary))
    return cases


def summarise(task: EvaluationTask, trajectory: Any) -> Case:
    """The :class:`Case` of one simulated run (see :func:`summarise_lanes`)."""
    return summarise_lanes(task, [trajectory])[0]


def _failed(task: EvaluationTask, waypoints: Waypoints, exc: BaseException) -> Case:
    """The case of a waypoint set whose simulation raised: the worst objectives and the message."""
    n_legs = waypoints.n - 1
    return Case(waypoints=waypoints, dist=float(task.worst_dist), unstable=0.0, leg_counts=(0,) * n_legs,
                leg_classes=("missing",) * n_legs, switch_times=(), switch_positions=(), reached_all=False,
                diverged=True, error=f"{type(exc).__name__}: {exc}")


def lane_groups(waypoints: Sequence[Waypoints], width: int, call_lanes: int = Vessel.call_lanes) -> list[np.ndarray]:
    """Indices of the waypoint sets to simulate together, one array per ``simulate_batch`` call.

    A lockstep call runs until its last lane is done, with every lane computed
    meanwhile, in whole vectors of ``width`` lanes, and its cost per step has a fixed
    part besides the lanes.  A batch of at most ``max(call_lanes, 2 width)`` plans
    (``call_lanes``: the vessel's :attr:`~pytest_wpgen.vessels.Vessel.call_lanes`) is one
    call; a larger one (searches sharing a batch) is cut into calls of that many plans of
    similar length (m), whose lanes then finish at about the same time.  Lanes do not
    depend on their neighbours, so the grouping never changes a result.
    """
    size = max(int(call_lanes), 2 * width)
    if len(waypoints) <= size:
        return [np.arange(len(waypoints))]
    order = np.argsort([w.leg_lengths.sum() for w in waypoints], kind="stable")
    return [order[i:i + size] for i in range(0, len(order), size)]


#: The start of a timed-out case's ``error`` (after ``CaseTimeout: ``).
SIMULATION_TIMED_OUT = "the simulation ran longer than"


def timed_out(case: Case) -> bool:
    """Whether ``case``'s simulation was stopped by its time limit (``simulation_timeout``)."""
    return case.error.startswith(f"CaseTimeout: {SIMULATION_TIMED_OUT}")


class _BrokenContract(RuntimeError):
    """A simulator returned something else than one run per waypoint set (a bug to report, not a lane's failure)."""


def simulate_lanes(task: EvaluationTask, waypoints: Sequence[Waypoints]) -> list[Any]:
    """The task's simulation of each waypoint set (its log, lockstep calls by :func:`lane_groups`), in order."""
    from ..vessels.kernel import vector_width

    # the authors' leg split looks for the last waypoint within R_switch: run on past the switch
    stop_early = not (task.classify and task.classifier.leg_split == "r-switch")
    lanes: list[Any] = [None] * len(waypoints)
    for group in lane_groups(waypoints, vector_width(), getattr(task.vessel, "call_lanes", Vessel.call_lanes)):
        limit, timeout = None, task.simulation_timeout
        if timeout is not None:
            limit = timeout * len(group)
        with time_limit(limit, f"{SIMULATION_TIMED_OUT} {timeout:g} s" if timeout is not None else ""):
            runs = list(task.vessel.simulate_batch([waypoints[i] for i in group], log=task.log,
                                                   stop_at_last_waypoint=stop_early))
        if len(runs) != len(group):
            raise _BrokenContract(f"{task.vessel.name}.simulate_batch returned {len(runs)} runs for "
                               f"{len(group)} waypoint sets")
        for i, run in zip(group, runs):
            lanes[i] = run
    return lanes


def evaluate_batch(task: EvaluationTask, points: Sequence[Any]) -> list[Case]:
    """Simulate the waypoint sets ``points`` as one batch and summarise each; cases in input order.

    Never raises for a bad simulation: a lane whose state became non-finite, or
    whose simulation raised, gives a case marked ``diverged`` with the worst
    objectives (and the exception message in ``error``).  When the batch raises,
    its waypoint sets are simulated one by one, so that only the culprits fail.  A
    vessel that breaks its contract (:class:`~pytest_wpgen.vessels.VesselContractError`:
    ``simulate`` returned no valid Trajectory) stops the search with that error.
    """
    waypoints = [Waypoints(p) for p in points]
    if not waypoints:
        return []
    try:
        lanes = simulate_lanes(task, waypoints)
    except _BrokenContract:
        raise
    except VesselContractError as exc:          # a bug of the vessel, not a finding: stop the search
        exc.add_note(f"while simulating {task.vessel.name} over "
                     + (f"{waypoints[0]!r}" if len(waypoints) == 1 else
                        f"{len(waypoints)} waypoint sets, the first {waypoints[0]!r}"))
        raise
    except Exception as exc:  # noqa: BLE001 -- a failing simulation must not kill the search
        if len(waypoints) == 1:
            return [_failed(task, waypoints[0], exc)]
        return [case for w in waypoints for case in evaluate_batch(task, [w])]
    return summarise_lanes(task, lanes)


def evaluate_case(task: EvaluationTask, waypoints: Any) -> Case:
    """The :class:`Case` of one waypoint set (a batch of one, see :func:`evaluate_batch`)."""
    return evaluate_batch(task, [waypoints])[0]


def shares(n: int, parts: int) -> list[slice]:
    """Split ``range(n)`` into at most ``parts`` contiguous, non-empty slices whose sizes differ by at most 1.

    The larger shares come first; a batch of ``n`` items goes to ``min(n, parts)`` workers.
    """
    if n < 0 or parts < 1:
        raise ValueError(f"cannot split {n} items into {parts} shares")
    parts = min(parts, n)
    if parts == 0:
        return []
    size, extra = divmod(n, parts)
    bounds = np.cumsum([0] + [size + (i < extra) for i in range(parts)])
    return [slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]


def vector_shares(n: int, parts: int, width: int) -> list[slice]:
    """Split ``range(n)`` into at most ``parts`` contiguous shares of whole vectors of ``width`` lanes.

    A lockstep call computes its lanes in whole vectors, so a share of 5 lanes costs what one of
    8 does at ``width`` 4: the ``ceil(n / width)`` vectors are dealt out as evenly as possible
    (the larger shares first) and only the last share holds a partial vector.  ``n = 10``,
    ``width = 4``, two parts: 8 + 2 lanes (3 vectors), not 5 + 5 (4 vectors).
    """
    if width < 1:
        raise ValueError(f"a vector holds at least one lane; got width {width}")
    vectors = shares(-(-n // width), parts)
    return [slice(s.start * width, min(n, s.stop * width)) for s in vectors]


@runtime_checkable
class Evaluator(Protocol):
    """Evaluates batches of waypoint sets; results in input order.

    ``points`` is a sequence of (N, D) waypoint arrays.  Evaluators are context
    managers; :meth:`close` releases what the evaluator created (never a
    ``Client`` it was given).
    """

    backend: str
    n_workers: int

    def evaluate(self, task: EvaluationTask, points: Sequence[Any]) -> list[Case]: ...

    def close(self) -> None: ...


class _ContextManager:
    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:  # pragma: no cover - overridden where something is held
        pass


class SerialEvaluator(_ContextManager):
    """Evaluate in the calling process (the whole batch at once)."""

    backend = "serial"
    n_workers = 1

    def evaluate(self, task: EvaluationTask, points: Sequence[Any]) -> list[Case]:
        return evaluate_batch(task, points)


def check_picklable(task: EvaluationTask) -> None:
    """``ValueError`` naming the field of the task's vessel that cannot be sent to worker processes.

    Worker processes get the vessel by pickling; a lambda, a local function or an open
    file in one of its fields would fail inside ``concurrent.futures`` with a long
    traceback (a test failure, not the usage error it is).
    """
    import dataclasses
    import pickle

    try:
        pickle.dumps(task)
        return
    except Exception as exc:  # noqa: BLE001 - pickle raises PicklingError, TypeError, AttributeError...
        problem = exc
    vessel = task.vessel
    path = _unpicklable_field(vessel, type(vessel).__name__, dataclasses, pickle)
    where = f"its field {path}" if path else "it"
    raise ValueError(f"the vessel {vessel.name!r} cannot be sent to worker processes: {where} does not pickle "
                     f"({type(problem).__name__}: {str(problem).splitlines()[0] if str(problem) else ''}); "
                     f"use a module-level function or class there, or run with one worker "
                     f"(--wpgen-workers=1, workers=1)") from None


def _unpicklable_field(value: Any, path: str, dataclasses: Any, pickle: Any, depth: int = 0) -> str | None:
    """The dotted path of the first (data class or ``__dict__``) field under ``value`` that does not pickle."""
    if depth > 4:
        return None
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        items = [(f.name, getattr(value, f.name)) for f in dataclasses.fields(value)]
    else:
        items = list(getattr(value, "__dict__", {}).items())
    for name, item in items:
        try:
            pickle.dumps(item)
        except Exception:  # noqa: BLE001
            return _unpicklable_field(item, f"{path}.{name}", dataclasses, pickle, depth + 1) or f"{path}.{name}"
    return None


class WorkerProcessesEnded(OSError):
    """A worker process of a :class:`ProcessEvaluator` ended abruptly (killed, out of memory, a
    crash in compiled code, an environment in which spawned processes cannot run)."""


def _pool_ended(exc: BaseException) -> WorkerProcessesEnded:
    return WorkerProcessesEnded(
        f"a worker process ended abruptly while simulating ({exc}); the search cannot go on in this "
        f"pool: run it with one worker (--wpgen-workers=1, wpgen search --workers 1, workers=1)")


#: Seconds :meth:`ProcessEvaluator.close` waits for idle workers to exit before it terminates them.
WORKER_EXIT_GRACE = 2.0
#: Seconds :meth:`ProcessEvaluator.close` waits for the pool's manager thread once the workers are gone.
MANAGER_EXIT_SECONDS = 10.0


class ProcessEvaluator(_ContextManager):
    """Evaluate in a pool of ``workers`` spawned processes, each a contiguous share of the batch in whole
    vectors (:func:`vector_shares`; the workers run on this machine's vector path).

    :meth:`close` never waits without bound: after a timeout (pytest-timeout's), Ctrl-C or
    an error, the workers may still be simulating; they are terminated, then killed.
    """

    backend = "processes"

    def __init__(self, workers: int):
        self.n_workers = integer("workers", workers, 1)
        self._pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                         initializer=end_with_parent)
        self._sendable: list[EvaluationTask] = []        # tasks checked by check_picklable (once each)

    def evaluate(self, task: EvaluationTask, points: Sequence[Any]) -> list[Case]:
        """The cases of ``points``, one contiguous share of whole vectors per worker (:func:`vector_shares`:
        a population of 10 at 4 lanes per vector is 8 + 2 lanes, the same wall time as 5 + 5 for a
        vector less of work)."""
        from ..vessels.kernel import vector_width

        points = [np.asarray(p) for p in points]
        futures = [self.submit(task, points[share])
                   for share in vector_shares(len(points), self.n_workers, vector_width())]
        return [case for f in futures for case in self.cases(f)]

    def submit(self, task: EvaluationTask, points: Sequence[Any]) -> Future:
        """Send ``points`` to one worker as one batch (:func:`evaluate_batch`); the future of its cases,
        to be read with :meth:`cases`.  Safe to call from several threads."""
        if not any(task is known for known in self._sendable):     # once per search, not per generation
            check_picklable(task)
            self._sendable.append(task)
        from concurrent.futures.process import BrokenProcessPool

        try:
            return self._pool.submit(evaluate_batch, task, [np.asarray(p) for p in points])
        except BrokenProcessPool as exc:
            raise _pool_ended(exc) from None
        except UserWarning as exc:
            # under -W error: multiprocessing's "resource_tracker: process died unexpectedly", raised while
            # the pool starts its workers, says that spawned processes cannot run here (they die next)
            if "resource_tracker" not in str(exc):
                raise
            raise _pool_ended(exc) from None

    @staticmethod
    def cases(future: Future) -> list[Case]:
        """The cases of a :meth:`submit`; :class:`WorkerProcessesEnded` when the pool lost a worker."""
        from concurrent.futures.process import BrokenProcessPool

        try:
            return future.result()
        except BrokenProcessPool as exc:
            raise _pool_ended(exc) from None

    def close(self) -> None:
        """End the workers (:func:`end_processes`), then wait for the pool's own manager thread, so
        that nothing of the pool still runs in this process when ``close`` returns."""
        processes = list((getattr(self._pool, "_processes", None) or {}).values())
        manager = getattr(self._pool, "_executor_manager_thread", None)      # CPython's, 3.9+
        self._pool.shutdown(wait=False, cancel_futures=True)
        end_processes(processes, grace=WORKER_EXIT_GRACE)
        if manager is not None and manager is not threading.current_thread():
            manager.join(MANAGER_EXIT_SECONDS)      # its workers are gone: it ends at once


def end_processes(processes: Sequence[Any], grace: float) -> None:
    """Let ``processes`` exit for ``grace`` seconds, then terminate them, then kill what is left."""
    import time

    deadline = time.monotonic() + grace
    for process in processes:
        process.join(max(0.0, deadline - time.monotonic()))
    for ending, wait in ((lambda p: p.terminate(), 3.0), (lambda p: p.kill(), 3.0)):
        alive = [p for p in processes if p.is_alive()]
        if not alive:
            return
        for process in alive:
            ending(process)
        deadline = time.monotonic() + wait
        for process in alive:
            process.join(max(0.0, deadline - time.monotonic()))


class DaskEvaluator(_ContextManager):
    """Evaluate on a ``dask.distributed`` cluster, one contiguous share of the batch per worker thread.

    ``client`` is a ``distributed.Client`` (left open by :meth:`close`) or a
    scheduler address such as ``"tcp://10.0.0.5:8786"`` (connected here, giving
    up after ``timeout`` seconds, and closed by :meth:`close`).  Each task is
    scattered to the workers once.
    """

    backend = "dask"

    def __init__(self, client: Any, timeout: float = 10.0):
        try:
            from distributed import Client
        except ImportError as exc:  # pragma: no cover - optional dependency
            raise ValueError("the Dask backend needs dask.distributed: pip install 'pytest-wpgen[dask]'") from exc
        if isinstance(client, str):
            try:
                self._client = Client(client, timeout=timeout)
            except OSError as exc:
                raise ValueError(f"cannot connect to the Dask scheduler at {client!r}: {exc}") from None
            self._owned = True
        elif isinstance(client, Client):
            self._client = client
            self._owned = False
        else:
            raise ValueError(f"expected a distributed.Client or a scheduler address; got {client!r}")
        self._scattered: list[tuple[EvaluationTask, Any]] = []

    @property
    def n_workers(self) -> int:
        return max(1, sum(w.get("nthreads", 1) for w in self._client.scheduler_info()["workers"].values()))

    def _task_future(self, task: EvaluationTask):
        for known, future in self._scattered:
            if known is task:
                return future
        future = self._client.scatter(task, broadcast=True, hash=False)
        self._scattered.append((task, future))
        return future

    def evaluate(self, task: EvaluationTask, points: Sequence[Any]) -> list[Case]:
        shared = self._task_future(task)
        points = [np.asarray(p) for p in points]
        futures = [self._client.submit(evaluate_batch, shared, points[share], pure=False)
                   for share in shares(len(points), self.n_workers)]
        return [case for cases in self._client.gather(futures) for case in cases]

    def close(self) -> None:
        self._scattered = []
        if self._owned:
            self._client.close()


def make_evaluator(workers: Any) -> tuple[Any, bool]:
    """The evaluator for ``workers`` and whether the caller owns it (must close it).

    ``workers``: 1 (serial), an integer k > 1 (k spawned processes), ``"auto"``
    (one process per available core, serial on one core), a
    ``distributed.Client``, a scheduler address string, or an object with an
    ``evaluate(task, points)`` method (an :class:`Evaluator`, used as given).
    """
    if isinstance(workers, (str, int, np.integer)):
        workers = parse_workers(workers)
        if isinstance(workers, str) and workers != AUTO:
            return DaskEvaluator(workers), True
        n = available_cores() if workers == AUTO else workers
        return (SerialEvaluator() if n == 1 else ProcessEvaluator(n)), True
    if hasattr(workers, "evaluate") and callable(workers.evaluate):
        return workers, False
    if _is_dask_client(workers):
        return DaskEvaluator(workers), False
    raise ValueError(f"workers must be an integer, 'auto', a Dask Client or a scheduler address; got {workers!r}")


def _is_dask_client(value: Any) -> bool:
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - optional dependency
        return False
    return isinstance(value, Client)
