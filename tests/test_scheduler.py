"""A session's searches on one pool: whole populations per worker, the waited-for search first, each result its own.

Specification: :class:`~pytest_wpgen.engine.scheduler.SearchScheduler` drives several
searches on one process pool from a thread of its own; each result equals the
``run_search`` of its request alone (whatever order the populations came back in); a
search alone is split over the workers in whole vectors, several searches get whole
populations each; the search a caller waits for gets the workers first; one search's
error reaches its waiter only; a pool that lost a worker, or a closed scheduler, ends
every waiter with an error, never a hang.
"""

from __future__ import annotations

import threading
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np
import pytest

import pytest_wpgen as wpgen
from pytest_wpgen.engine.evaluate import ProcessEvaluator, WorkerProcessesEnded, evaluate_batch, vector_shares
from pytest_wpgen.engine.request import SearchRequest
from pytest_wpgen.engine.scheduler import SchedulerClosed, SearchScheduler
from pytest_wpgen.vessels import VesselContractError


def request(vessel="remus100", strategy="comb", budget=20, pop_size=10, seed=1, **kwargs) -> SearchRequest:
    return SearchRequest.resolve(vessel, strategy, budget, pop_size, seed, **kwargs)


class ThreadEvaluator:
    """An evaluator with ``n_workers`` threads that records every share it is sent (thread, size)."""

    backend = "threads"

    def __init__(self, n_workers: int):
        self.n_workers = n_workers
        self._pool = ThreadPoolExecutor(n_workers)
        self.sent: list[tuple[str, int]] = []
        self._lock = threading.Lock()

    def submit(self, task, points) -> Future:
        with self._lock:
            self.sent.append((task.vessel.name, len(points)))
        return self._pool.submit(evaluate_batch, task, [np.asarray(p) for p in points])

    @staticmethod
    def cases(future):
        return future.result()

    def close(self):
        self._pool.shutdown(wait=True)


@pytest.fixture
def threads():
    evaluator = ThreadEvaluator(2)
    yield evaluator
    evaluator.close()


# ---- vector shares ---------------------------------------------------------------------------
@pytest.mark.parametrize("n, parts, width, sizes", [
    (10, 2, 4, [8, 2]),          # 3 vectors, not 5 + 5 = 4 vectors
    (10, 1, 4, [10]),
    (16, 2, 4, [8, 8]),
    (10, 2, 1, [5, 5]),          # the scalar path: lanes are vectors
    (3, 4, 4, [3]),              # one vector: one share
    (0, 2, 4, []),
])
def test_a_population_is_split_in_whole_vectors(n, parts, width, sizes):
    slices = vector_shares(n, parts, width)
    assert [s.stop - s.start for s in slices] == sizes
    assert [i for s in slices for i in range(s.start, s.stop)] == list(range(n))


# ---- each result its own ------------------------------------------------------------------------
def test_searches_scheduled_together_equal_each_search_alone():
    requests = [request("mariner", "comb", 30, seed=2, classify_cases="front"),
                request("remus100", "random", 30, seed=3),
                request("npsauv", "seed", 25, seed=4, classify_cases="front"),
                request("remus100", "rnd", 20, seed=5, profile="authors-code")]
    with ProcessEvaluator(2) as pool, SearchScheduler(pool) as scheduler:
        tickets = [scheduler.submit(r) for r in requests]
        results = [scheduler.wait(t) for t in reversed(tickets)][::-1]
    alone = [wpgen.run_search(r.vessel, r.strategy, r.budget, r.pop_size, r.seed, profile=r.profile,
                              classify_cases=r.classify) for r in requests]
    assert results == alone
    assert all(r.timing["scheduled"] and r.timing["backend"] == "processes" for r in results)


def test_the_waiting_thread_sees_its_search_progress(threads):
    shown = []
    with SearchScheduler(threads, width=4) as scheduler:
        ticket = scheduler.submit(request(budget=30, progress=lambda p: pytest.fail("called in the scheduler")))
        result = scheduler.wait(ticket, progress=shown.append)
    assert result.n_evaluations == 30
    assert shown and shown[-1].n_evaluations == 30
    assert all(a.n_evaluations <= b.n_evaluations for a, b in zip(shown, shown[1:]))
    assert threading.current_thread() is threading.main_thread()


# ---- whole populations, the waited-for first -----------------------------------------------------------
def test_a_search_alone_is_split_over_the_workers_in_whole_vectors(threads):
    with SearchScheduler(threads, width=4) as scheduler:
        scheduler.wait(scheduler.submit(request(budget=20, classify_cases="all")))
    assert threads.sent == [("remus100", 8), ("remus100", 2)] * 2


def test_several_searches_get_whole_populations_each(threads):
    with SearchScheduler(threads, width=4) as scheduler:
        a = scheduler.submit(request("remus100", budget=30, classify_cases="all"))
        b = scheduler.submit(request("mariner", budget=30, classify_cases="all"))
        scheduler.wait(a)
        scheduler.wait(b)
    # while both search, every share is a whole population (the first rounds at least: the
    # one search left at the end is split again)
    assert threads.sent[:2] == [("remus100", 10), ("mariner", 10)]
    assert sum(size for name, size in threads.sent if name == "mariner") == 30


def test_the_search_waited_for_gets_the_workers_first():
    one = ThreadEvaluator(1)
    try:
        with SearchScheduler(one, width=4) as scheduler:
            other = scheduler.submit(request("remus100", budget=60, seed=7, classify_cases="all"))
            wanted = scheduler.submit(request("remus100", budget=60, seed=8, classify_cases="all"))
            scheduler.wait(wanted)
            assert not other.finished.is_set()
            done_of_other = other.progress.n_evaluations if other.progress else 0
            assert done_of_other <= 10            # at most the population sent before anyone waited
            assert scheduler.wait(other).n_evaluations == 60
    finally:
        one.close()


def test_after_the_waited_for_search_the_one_with_most_work_left_goes_first(threads):
    with SearchScheduler(threads, width=4) as scheduler:
        wanted = scheduler.submit(request("mariner", budget=40, seed=1, classify_cases="all"))
        short = scheduler.submit(request("remus100", budget=20, seed=2, classify_cases="all"))
        long = scheduler.submit(request("npsauv", budget=100, seed=3, classify_cases="all"))
        scheduler.wait(wanted)
        assert scheduler.wait(short).n_evaluations == 20 and scheduler.wait(long).n_evaluations == 100
    # one worker for the waited-for search, the other for the search with most work left (each
    # search's first population measures its pace): while the waited-for search ran, the short
    # search got no more than that first population
    order = [name for name, _ in threads.sent]
    assert order[:2] == ["mariner", "npsauv"]
    last_of_wanted = max(i for i, name in enumerate(order) if name == "mariner")
    assert order[:last_of_wanted].count("remus100") == 1


# ---- errors reach their waiters, never a hang ----------------------------------------------------------
class BrokenVessel(type(wpgen.vessels.get("remus100"))):
    """A Remus 100 whose batches break the contract."""

    def simulate_batch(self, *args, **kwargs):
        raise VesselContractError("simulate_batch returned no valid Trajectory (a test's broken vessel)")


def test_one_searchs_error_reaches_its_waiter_only(threads):
    import dataclasses

    broken = BrokenVessel(**{f.name: getattr(wpgen.vessels.get("remus100"), f.name)
                             for f in dataclasses.fields(wpgen.vessels.get("remus100"))})
    with SearchScheduler(threads, width=4) as scheduler:
        bad = scheduler.submit(request(broken, budget=20))
        good = scheduler.submit(request("mariner", budget=20))
        with pytest.raises(VesselContractError, match="a test's broken vessel"):
            scheduler.wait(bad)
        assert scheduler.wait(good).n_evaluations == 20


def test_a_pool_that_lost_a_worker_ends_every_search():
    class DeadPool(ThreadEvaluator):
        def cases(self, future):
            raise WorkerProcessesEnded("a worker process ended abruptly (a test's dead pool)")

    dead = DeadPool(2)
    try:
        with SearchScheduler(dead, width=4) as scheduler:
            tickets = [scheduler.submit(request(budget=20, seed=s)) for s in (1, 2)]
            for ticket in tickets:
                with pytest.raises(WorkerProcessesEnded, match="dead pool"):
                    scheduler.wait(ticket)
    finally:
        dead.close()


def test_a_closed_scheduler_ends_its_searches_and_refuses_new_ones(threads):
    scheduler = SearchScheduler(threads, width=4)
    ticket = scheduler.submit(request(budget=2000))
    scheduler.start()
    scheduler.close()
    with pytest.raises(SchedulerClosed):
        scheduler.wait(ticket)
    with pytest.raises(SchedulerClosed):
        scheduler.submit(request())


def test_a_vessel_workers_cannot_get_is_refused_at_submit(threads):
    import dataclasses

    remus = wpgen.vessels.get("remus100")
    unpicklable = type("Local", (type(remus),), {})          # a class defined here, not importable by workers
    vessel = unpicklable(**{f.name: getattr(remus, f.name) for f in dataclasses.fields(remus)})
    with SearchScheduler(threads, width=4) as scheduler, pytest.raises(ValueError, match="cannot be sent to worker"):
        scheduler.submit(request(vessel))


def test_a_scheduler_needs_an_evaluator_that_can_submit():
    from pytest_wpgen.engine.evaluate import SerialEvaluator

    with pytest.raises(ValueError, match="needs an evaluator with submit"):
        SearchScheduler(SerialEvaluator())


def test_close_returns_only_when_the_scheduler_thread_has_ended(threads, monkeypatch):
    # the finding (CI, a loaded runner): close() gave up on its thread after 5 s; the thread went on
    # after the session and a pytester teardown saw sys.modules change under it ("dictionary changed
    # size during iteration")
    import time

    sent = threading.Event()
    submit = threads.submit

    def slow_submit(task, points):              # a step of work that outlasts the old 5 s bound
        sent.set()
        time.sleep(6.0)
        return submit(task, points)

    monkeypatch.setattr(threads, "submit", slow_submit)
    scheduler = SearchScheduler(threads, width=4)
    scheduler.submit(request(budget=20))
    scheduler.start()
    assert sent.wait(30)
    scheduler.close()
    assert not scheduler._thread.is_alive()


def test_a_closed_pool_leaves_no_thread_of_its_own(monkeypatch):
    vessel = wpgen.vessels.get("mariner")
    task = request("mariner").task()
    before = set(threading.enumerate())
    pool = ProcessEvaluator(2)
    pool.evaluate(task, [vessel.default_waypoints.array] * 2)
    pool.close()
    assert set(threading.enumerate()) <= before
