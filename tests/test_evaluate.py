"""The evaluator: one simulation -> one Case summary, on three interchangeable backends.

Specification: a case summarises its run exactly (objectives, per-leg counts,
classes, switches); a simulator that blows up or raises gives a diverged case
with the worst objectives instead of an exception; the serial, process-pool and
Dask backends give identical results, and so does a whole seeded search.
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest

import pytest_wpgen as wpgen
from pytest_wpgen import vessels
from pytest_wpgen.engine import SearchSpace
from pytest_wpgen.engine.evaluate import (
    DaskEvaluator,
    EvaluationTask,
    ProcessEvaluator,
    SerialEvaluator,
    available_cores,
    evaluate_case,
    make_evaluator,
)
from pytest_wpgen.engine.fitness import fit_unstable
from pytest_wpgen.engine.classify import classify_trajectory
from pytest_wpgen.vessels.mariner import Mariner


@pytest.fixture(scope="module")
def ship():
    return vessels.get("mariner")


@pytest.fixture(scope="module")
def space(ship):
    return SearchSpace.for_vessel(ship)


@pytest.fixture(scope="module")
def task(ship, space):
    return EvaluationTask(vessel=ship, plan=space.plan, worst_dist=space.max_distance)


def some_waypoints(space: SearchSpace, n: int, seed: int = 0) -> np.ndarray:
    return space.points(space.sample_uniform(np.random.default_rng(seed), n))


# ---- one case ----------------------------------------------------------------------------------
def test_a_case_summarises_its_simulation(ship, space, task):
    waypoints = some_waypoints(space, 1, seed=4)[0]
    trajectory = ship.simulate(waypoints)
    case = evaluate_case(task, waypoints)
    assert case.waypoints == wpgen.Waypoints(waypoints)
    assert case.dist == pytest.approx(space.plan.distance_to(waypoints))
    assert case.leg_counts == tuple(trajectory.leg_counts())
    assert case.unstable == pytest.approx(fit_unstable(trajectory.leg_counts(), space.plan))
    assert case.leg_classes == classify_trajectory(trajectory)
    assert case.switch_times == trajectory.switch_times
    assert len(case.switch_positions) == len(case.switch_times)
    assert case.reached_all == trajectory.reached_all
    assert not case.diverged and case.error == ""


def test_the_plan_has_distance_zero_and_mss_switch_positions(task, space):
    case = evaluate_case(task, space.plan)
    assert case.dist == 0.0
    assert case.reached_all
    # MSS (SIMmariner) switches to waypoint 2 at t = 207.4 s at (1600.36, 3.72) m
    assert case.switch_times[0] == pytest.approx(207.4)
    np.testing.assert_allclose(case.switch_positions[0], [1600.36, 3.72], atol=0.05)


def test_authors_code_denominator_divides_by_the_distance_between_switches(ship, space):
    paper = evaluate_case(EvaluationTask(ship, space.plan, space.max_distance), space.plan)
    code = evaluate_case(EvaluationTask(ship, space.plan, space.max_distance, unstable_denominator="switch"),
                         space.plan)
    ends = np.array([[0.0, 0.0], *code.switch_positions])
    spans = np.linalg.norm(np.diff(ends, axis=0), axis=1)
    assert code.unstable == pytest.approx(np.sum(np.array(code.leg_counts) / spans))
    assert code.unstable != paper.unstable


# ---- failing simulations never raise -----------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class RaisingMariner(Mariner):
    def simulate_batch(self, *args, **kwargs):
        raise FloatingPointError("overflow in the hull model")


@dataclasses.dataclass(frozen=True)
class DivergingMariner(Mariner):
    def simulate_batch(self, *args, **kwargs):
        return [dataclasses.replace(run, diverged=True) for run in super().simulate_batch(*args, **kwargs)]


def test_a_raising_simulator_gives_a_diverged_case_with_the_worst_objectives(space):
    task = EvaluationTask(vessel=RaisingMariner(), plan=space.plan, worst_dist=space.max_distance)
    case = evaluate_case(task, space.plan)
    assert case.diverged
    assert (case.dist, case.unstable) == (space.max_distance, 0.0)
    assert case.leg_classes == ("missing",) * 5
    assert "FloatingPointError: overflow" in case.error


def test_a_diverging_simulation_gives_a_diverged_case(space):
    task = EvaluationTask(vessel=DivergingMariner(), plan=space.plan, worst_dist=space.max_distance)
    case = evaluate_case(task, space.plan)
    assert case.diverged and case.error == ""
    assert (case.dist, case.unstable) == (space.max_distance, 0.0)


def test_a_search_survives_diverging_simulations():
    res = wpgen.run_search(DivergingMariner(), strategy="rnd", budget=10, pop_size=5, seed=0)
    assert res.n_evaluations == 10
    assert all(c.diverged for c in res.cases)
    assert res.front == ()


def test_a_search_whose_every_simulation_raises_reports_the_error():
    with pytest.raises(RuntimeError, match="overflow in the hull model"):
        wpgen.run_search(RaisingMariner(), strategy="rnd", budget=10, pop_size=5, seed=0)


# ---- backends ---------------------------------------------------------------------------------------
def test_make_evaluator_picks_the_backend():
    evaluator, owned = make_evaluator(1)
    assert isinstance(evaluator, SerialEvaluator) and owned
    evaluator, owned = make_evaluator(2)
    assert isinstance(evaluator, ProcessEvaluator) and evaluator.n_workers == 2 and owned
    evaluator.close()
    evaluator, owned = make_evaluator("auto")          # one process per available core
    assert evaluator.n_workers == available_cores() and owned
    evaluator.close()
    serial = SerialEvaluator()
    assert make_evaluator(serial) == (serial, False)     # an evaluator we are given is not ours to close


@pytest.mark.parametrize("bad", [0, -2, True, 2.5, "many", None])
def test_bad_workers_are_refused(bad):
    with pytest.raises(ValueError, match="workers"):
        make_evaluator(bad)


@pytest.fixture(scope="module")
def process_pool():
    with ProcessEvaluator(2) as pool:
        yield pool


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=":0", silence_logs=40)
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_the_three_backends_give_identical_cases(task, space, process_pool, dask_client):
    points = some_waypoints(space, 3, seed=9)
    serial = SerialEvaluator().evaluate(task, points)
    pooled = process_pool.evaluate(task, points)
    with DaskEvaluator(dask_client) as dask:
        distributed = dask.evaluate(task, points)
    assert serial == pooled == distributed
    assert dask_client.status == "running"          # a Client we were given is left open


def test_a_seeded_search_is_identical_on_every_backend(process_pool, dask_client):
    def search(workers):
        return wpgen.run_search("mariner", strategy="comb", budget=10, pop_size=4, seed=3, workers=workers)

    runs = {"serial": search(1), "processes": search(process_pool), "dask": search(dask_client)}
    assert runs["serial"] == runs["processes"] == runs["dask"]
    assert {r.timing["backend"] for r in runs.values()} == {"serial", "processes", "dask"}


def test_a_dask_scheduler_address_is_accepted(dask_client):
    address = dask_client.scheduler.address
    # the finding: the result's timing asked the client it owned for its workers after closing it
    # ("RuntimeError: IOLoop is closed" with distributed 2026.11)
    res = wpgen.run_search("mariner", strategy="rnd", budget=4, pop_size=2, seed=1, workers=address)
    assert res.n_evaluations == 4 and res.timing["backend"] == "dask"
    assert res.timing["workers"] == 2


def test_an_unreachable_scheduler_is_a_value_error():
    with pytest.raises(ValueError, match="cannot connect"):
        DaskEvaluator("tcp://127.0.0.1:9", timeout=1.0)


def test_a_worker_that_ends_abruptly_is_said_so_not_a_traceback_from_concurrent_futures():
    # the finding: in a read-only install run by another user, spawned workers died and `wpgen search`
    # printed a BrokenProcessPool traceback from concurrent.futures
    from pytest_wpgen.engine.evaluate import WorkerProcessesEnded

    from .user_vessels import DiesInWorkers

    vessel = DiesInWorkers()
    task = EvaluationTask(vessel=vessel, plan=vessel.default_waypoints, worst_dist=1e4, classify=False)
    with ProcessEvaluator(2) as pool:
        with pytest.raises(WorkerProcessesEnded, match="a worker process ended abruptly.*--wpgen-workers=1"):
            pool.evaluate(task, [vessel.default_waypoints.array] * 2)


def test_workers_that_cannot_start_under_warnings_as_errors_are_said_so(monkeypatch):
    # the finding: where spawned processes cannot run (an interpreter another user may not execute),
    # `-W error` turned multiprocessing's "resource_tracker: process died unexpectedly" into a
    # UserWarning raised from the pool's start: a traceback, not the WorkerProcessesEnded that
    # --wpgen-workers=auto falls back from
    from pytest_wpgen.engine.evaluate import WorkerProcessesEnded

    from .user_vessels import DiesInWorkers

    vessel = DiesInWorkers()
    task = EvaluationTask(vessel=vessel, plan=vessel.default_waypoints, worst_dist=1e4, classify=False)
    with ProcessEvaluator(2) as pool:
        def dying_tracker(*args, **kwargs):
            raise UserWarning("resource_tracker: process died unexpectedly, relaunching.  Some resources might leak.")

        monkeypatch.setattr(pool._pool, "submit", dying_tracker)
        with pytest.raises(WorkerProcessesEnded, match="resource_tracker: process died.*--wpgen-workers=1"):
            pool.evaluate(task, [vessel.default_waypoints.array] * 2)

        def other_warning(*args, **kwargs):
            raise UserWarning("something else")

        monkeypatch.setattr(pool._pool, "submit", other_warning)
        with pytest.raises(UserWarning, match="something else"):          # not ours to reword
            pool.evaluate(task, [vessel.default_waypoints.array] * 2)


def parent_death_signal(_=None) -> int:
    """In a worker: the signal this process gets when its parent dies (0: none)."""
    import ctypes

    signal_number = ctypes.c_int(0)
    ctypes.CDLL(None, use_errno=True).prctl(2, ctypes.byref(signal_number))      # PR_GET_PDEATHSIG
    return signal_number.value


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_the_pools_workers_end_with_their_parent():
    # the finding: `wpgen verify` killed left its two workers simulating at full CPU, parent 1
    import signal
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing

    from pytest_wpgen.engine.workers import end_with_parent

    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"), initializer=end_with_parent) as pool:
        assert pool.submit(parent_death_signal).result(timeout=120) == signal.SIGTERM
    with ProcessEvaluator(1) as evaluator:
        assert evaluator._pool.submit(parent_death_signal).result(timeout=120) == signal.SIGTERM
