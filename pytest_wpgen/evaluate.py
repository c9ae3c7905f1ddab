"""Evaluating waypoint sets: one simulation -> one :class:`~pytest_wpgen.search.Case`.

:func:`evaluate_case` is the pure unit of work (simulate, then summarise).
An :class:`Evaluator` maps it over a batch, in order, on one of three backends:

* :class:`SerialEvaluator` — in this process;
* :class:`ProcessEvaluator` — a ``spawn`` process pool (safe with numba and on
  every OS; scripts that use it need the usual ``if __name__ == "__main__":`` guard);
* :class:`DaskEvaluator` — a ``dask.distributed`` cluster (a ``Client``, or a
  scheduler address; the workers must be able to import ``pytest_wpgen``).

Simulations are deterministic and results come back in submission order, so a
search gives identical results on every backend.  :func:`make_evaluator` turns
the ``workers=`` argument of :func:`~pytest_wpgen.run_search` into a backend.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .fitness import UNSTABLE_DENOMINATORS, fit_dist_wps, fit_unstable
from .oracles.classify import ClassifierSettings, classify_trajectory
from .search.result import Case
from .vessels.contract import VesselContractError
from .waypoints import Waypoints
from .validation import integer
from .workers import AUTO, available_cores, parse_workers

__all__ = [
    "EvaluationTask", "evaluate_case", "evaluate_batch", "summarise",
    "Evaluator", "SerialEvaluator", "ProcessEvaluator", "DaskEvaluator", "make_evaluator", "available_cores",
]


@dataclass(frozen=True)
class EvaluationTask:
    """What every evaluation of one search shares (pickled to workers).

    vessel : the :class:`~pytest_wpgen.vessels.Vessel` (with its navigation).
    plan : the original plan W_o.
    worst_dist : fit_distWPs given to a diverged case (m; the space's largest).
    classifier : how legs are classified.
    unstable_denominator : ``"plan"`` (paper) or ``"switch"`` (authors' code).
    classify : classify every case's legs (False: ``leg_classes`` stays empty; a
        campaign classifies only the front members afterwards, by re-simulation).
    """

    vessel: Any
    plan: Waypoints
    worst_dist: float
    classifier: ClassifierSettings = field(default_factory=ClassifierSettings)
    unstable_denominator: str = "plan"
    classify: bool = True

    def __post_init__(self) -> None:
        if self.unstable_denominator not in UNSTABLE_DENOMINATORS:
            raise ValueError(
                f"unknown fit_unstable denominator {self.unstable_denominator!r}; "
                f"known: {', '.join(UNSTABLE_DENOMINATORS)}"
            )


def summarise(task: EvaluationTask, trajectory: Any) -> Case:
    """The :class:`Case` of a finished (non-diverged) simulation."""
    waypoints = trajectory.waypoints
    counts = trajectory.leg_counts()
    dim = waypoints.dim
    position = np.asarray(trajectory.position)[:, :dim]
    switch_positions = _switch_positions(trajectory, dim)
    if task.unstable_denominator == "switch":
        n_used = int(np.count_nonzero(counts))
        ends = [position[0], *switch_positions]
        if len(ends) < n_used + 1:                            # the run ended on an unfinished leg
            ends.append(position[-1])
        unstable = fit_unstable(counts, task.plan, "switch", np.asarray(ends[: n_used + 1]))
    else:
        unstable = fit_unstable(counts, task.plan, "plan")
    return Case(
        waypoints=waypoints,
        dist=fit_dist_wps(task.plan, waypoints),
        unstable=unstable,
        leg_counts=tuple(int(c) for c in counts),
        leg_classes=classify_trajectory(trajectory, task.classifier, task.vessel.r_switch) if task.classify else (),
        switch_times=tuple(float(t) for t in trajectory.switch_times),
        switch_positions=tuple(tuple(float(v) for v in p) for p in switch_positions),
        reached_all=bool(trajectory.reached_all),
        diverged=False,
    )


def _switch_positions(trajectory: Any, dim: int) -> np.ndarray:
    """(S, dim) vessel positions (m) at the rows where the guidance switched waypoint."""
    rows = np.searchsorted(np.asarray(trajectory.t), np.asarray(trajectory.switch_times, dtype=np.float64))
    return np.asarray(trajectory.position)[rows, :dim]


def _diverged(task: EvaluationTask, waypoints: Waypoints, error: str = "", trajectory: Any = None) -> Case:
    """A diverged case: the worst objectives; what the run did before it blew up, if it ran."""
    n_legs = waypoints.n - 1
    if trajectory is None:
        counts, switches, positions = (0,) * n_legs, (), ()
    else:
        counts = tuple(int(c) for c in trajectory.leg_counts())
        switches = tuple(float(t) for t in trajectory.switch_times)
        positions = tuple(tuple(float(v) for v in p) for p in _switch_positions(trajectory, waypoints.dim))
    return Case(
        waypoints=waypoints,
        dist=float(task.worst_dist),
        unstable=0.0,
        leg_counts=counts,
        leg_classes=("missing",) * n_legs,
        switch_times=switches,
        switch_positions=positions,
        reached_all=False,
        diverged=True,
        error=error,
    )


def evaluate_case(task: EvaluationTask, waypoints: Any) -> Case:
    """Simulate ``waypoints`` with ``task.vessel`` and summarise the run.

    Never raises for a bad simulation: a run whose state became non-finite, or
    whose simulator raised, gives a case marked ``diverged`` with the worst
    objectives (and the exception message in ``error``).  A vessel that breaks its
    contract (:class:`~pytest_wpgen.vessels.VesselContractError`: ``simulate``
    returned no valid Trajectory) stops the search with that error.
    """
    waypoints = Waypoints(waypoints)
    try:
        if task.classify and task.classifier.leg_split == "r-switch":
            # the authors' leg split looks for the last waypoint within R_switch: run on past the switch
            trajectory = task.vessel.simulate(waypoints, stop_at_last_waypoint=False)
        else:
            trajectory = task.vessel.simulate(waypoints)
    except VesselContractError as exc:          # a bug of the vessel, not a finding: stop the search
        exc.add_note(f"while simulating {task.vessel.name} over {waypoints!r}")
        raise
    except Exception as exc:  # noqa: BLE001 -- a failing simulation must not kill the search
        return _diverged(task, waypoints, f"{type(exc).__name__}: {exc}")
    if trajectory.diverged:
        return _diverged(task, waypoints, trajectory=trajectory)
    return summarise(task, trajectory)


def evaluate_batch(task: EvaluationTask, points: Sequence[Any]) -> list[Case]:
    """:func:`evaluate_case` over a batch, in order (the unit of work shipped to a worker)."""
    return [evaluate_case(task, p) for p in points]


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
    """Evaluate in the calling process."""

    backend = "serial"
    n_workers = 1

    def evaluate(self, task: EvaluationTask, points: Sequence[Any]) -> list[Case]:
        return evaluate_batch(task, points)


class ProcessEvaluator(_ContextManager):
    """Evaluate in a pool of ``workers`` spawned processes (one case per task, in order)."""

    backend = "processes"

    def __init__(self, workers: int):
        self.n_workers = integer("workers", workers, 1)
        self._pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))

    def evaluate(self, task: EvaluationTask, points: Sequence[Any]) -> list[Case]:
        futures = [self._pool.submit(evaluate_case, task, np.asarray(p)) for p in points]
        return [f.result() for f in futures]

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskEvaluator(_ContextManager):
    """Evaluate on a ``dask.distributed`` cluster.

    ``client`` is a ``distributed.Client`` (left open by :meth:`close`) or a
    scheduler address such as ``"tcp://10.0.0.5:8786"`` (connected here, giving
    up after ``timeout`` seconds, and closed by :meth:`close`).  The task is
    scattered to the workers once per search.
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
        self._scattered: tuple[EvaluationTask, Any] | None = None

    @property
    def n_workers(self) -> int:
        return max(1, sum(w.get("nthreads", 1) for w in self._client.scheduler_info()["workers"].values()))

    def _task_future(self, task: EvaluationTask):
        if self._scattered is None or self._scattered[0] is not task:
            self._scattered = (task, self._client.scatter(task, broadcast=True, hash=False))
        return self._scattered[1]

    def evaluate(self, task: EvaluationTask, points: Sequence[Any]) -> list[Case]:
        shared = self._task_future(task)
        futures = [self._client.submit(evaluate_case, shared, np.asarray(p), pure=False) for p in points]
        return self._client.gather(futures)

    def close(self) -> None:
        self._scattered = None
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
