"""The search evaluates populations: whole batches, shared batches, shares per worker, the same cases everywhere.

Specification: a search hands its whole population to the vessel as one batch
(``Vessel.simulate_batch``); process and Dask backends give each worker one
contiguous share of a batch, never one case per task; several searches run
together (``run_searches``) share batches and each gives exactly the result it
gives alone; and one seed gives identical cases on every backend, batch size
and worker count.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import pytest_wpgen as wpgen
from pytest_wpgen import vessels
from pytest_wpgen.engine import SearchSpace
from pytest_wpgen.engine.evaluate import (
    DaskEvaluator,
    EvaluationTask,
    ProcessEvaluator,
    SerialEvaluator,
    evaluate_batch,
    evaluate_case,
    lane_groups,
    shares,
)
from pytest_wpgen.vessels.remus100 import Remus100
from pytest_wpgen.vessels.kernel import vector_width

VESSEL = "remus100"          # the cheapest simulation


@pytest.fixture(scope="module")
def auv():
    return vessels.get(VESSEL)


@pytest.fixture(scope="module")
def space(auv):
    return SearchSpace.for_vessel(auv)


@pytest.fixture(scope="module")
def task(auv, space):
    return EvaluationTask(vessel=auv, plan=space.plan, worst_dist=space.max_distance)


def some_waypoints(space: SearchSpace, n: int, seed: int = 0) -> np.ndarray:
    return space.points(space.sample_uniform(np.random.default_rng(seed), n))


@pytest.fixture(scope="module")
def two_processes():
    with ProcessEvaluator(2) as pool:
        yield pool


@pytest.fixture(scope="module")
def three_processes():
    with ProcessEvaluator(3) as pool:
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


class OneByOne:
    """An evaluator simulating every waypoint set as a batch of one (today's engine's unit of work)."""

    backend = "one-by-one"
    n_workers = 1

    def evaluate(self, task, points):
        return [case for p in points for case in evaluate_batch(task, [p])]

    def close(self):
        pass


# ---- shares ---------------------------------------------------------------------------------
@given(n=st.integers(0, 200), parts=st.integers(1, 16))
def test_shares_split_a_batch_into_contiguous_balanced_non_empty_pieces(n, parts):
    pieces = shares(n, parts)
    assert len(pieces) == min(n, parts)
    assert [i for s in pieces for i in range(n)[s]] == list(range(n))          # contiguous, in order, all
    sizes = [s.stop - s.start for s in pieces]
    assert all(size >= 1 for size in sizes)
    assert not sizes or max(sizes) - min(sizes) <= 1
    assert sizes == sorted(sizes, reverse=True)


@pytest.mark.parametrize("n, parts", [(-1, 2), (3, 0)])
def test_shares_refuse_impossible_splits(n, parts):
    with pytest.raises(ValueError, match="cannot split"):
        shares(n, parts)


# ---- whole populations as batches -------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class CountingRemus(Remus100):
    """Remus 100 that remembers the size of every batch it was asked to simulate (this process only)."""

    batches: list = dataclasses.field(default_factory=list, compare=False, hash=False, repr=False)

    def simulate_batch(self, waypoints, *args, **kwargs):
        self.batches.append(len(waypoints))
        return super().simulate_batch(waypoints, *args, **kwargs)


def lockstep_calls(*batch_sizes: int) -> list[int]:
    """The ``simulate_batch`` calls (lanes each) that batches of these sizes become on this CPU.

    A batch of at most ``max(call_lanes, 2 vectors)`` plans is one call; a larger one is cut into
    calls of that many (:func:`lane_groups`): a population of 10 is one Remus 100 call on every CPU.
    """
    plan = wpgen.Waypoints([[0.0, 0.0], [100.0, 0.0]])
    return [len(g) for n in batch_sizes for g in lane_groups([plan] * n, vector_width(), Remus100.call_lanes)]


def test_a_search_simulates_each_population_as_one_batch():
    auv = CountingRemus()
    res = wpgen.run_search(auv, strategy="comb", budget=25, pop_size=10, seed=0)
    assert res.n_evaluations == 25
    assert auv.batches == lockstep_calls(10, 10, 5)


def test_searches_run_together_share_their_batches():
    auv = CountingRemus()
    wpgen.run_searches([{"vessel": auv, "strategy": "comb", "budget": 8, "pop_size": 4, "seed": 1},
                  {"vessel": auv, "strategy": "random", "budget": 6, "pop_size": 3, "seed": 2}])
    assert auv.batches == lockstep_calls(7, 7)


def test_a_large_shared_batch_is_simulated_in_vectors_of_plans_of_similar_length(space):
    auv = CountingRemus()
    task = EvaluationTask(vessel=auv, plan=space.plan, worst_dist=space.max_distance)
    width = vector_width()
    size = max(auv.call_lanes, 2 * width)
    n = size + 3
    points = some_waypoints(space, n, seed=8)
    cases = evaluate_batch(task, points)
    assert auv.batches == [size, 3]
    lengths = [wpgen.Waypoints(p).leg_lengths.sum() for p in points]
    groups = lane_groups([wpgen.Waypoints(p) for p in points], width, auv.call_lanes)
    assert sorted(i for g in groups for i in g) == list(range(n))
    assert [max(lengths[i] for i in a) <= min(lengths[i] for i in b) for a, b in zip(groups, groups[1:])] \
        == [True] * (len(groups) - 1)
    assert cases == [evaluate_case(task, p) for p in points]          # grouping never changes a case
    assert [len(g) for g in lane_groups([wpgen.Waypoints(p) for p in points[:size]], width, auv.call_lanes)] \
        == [size]
    assert lockstep_calls(10) == [10]                                # a population: one call


@pytest.mark.parametrize("name", ["mariner", "remus100", "npsauv"])
@pytest.mark.parametrize("width", [1, 2, 4, 8])
def test_a_population_is_cut_into_calls_of_the_vessels_call_lanes(name, width):
    size = max(vessels.get(name).call_lanes, 2 * width)
    plans = [wpgen.Waypoints([[0.0, 0.0], [100.0 + i, 0.0]]) for i in range(10)]
    calls = lane_groups(plans, width, vessels.get(name).call_lanes)
    assert sorted(i for c in calls for i in c) == list(range(10))
    assert [len(c) for c in calls] == ([10] if size >= 10 else [size] * (10 // size) + [10 % size] * (10 % size > 0))


def test_a_process_pool_ships_one_contiguous_share_per_worker(task, space, three_processes, monkeypatch):
    submitted = []
    submit = three_processes._pool.submit

    def spy(fn, task_, points):
        submitted.append([np.asarray(p).tolist() for p in points])
        return submit(fn, task_, points)

    monkeypatch.setattr(three_processes._pool, "submit", spy)
    points = some_waypoints(space, 7, seed=3)
    cases = three_processes.evaluate(task, points)
    # in whole vectors: 3 + 2 + 2 on the scalar path, 4 + 3 at 4 lanes per vector (the same wall
    # time: a vector each), all 7 in one share at 8 lanes per vector
    assert [len(s) for s in submitted] == {1: [3, 2, 2], 2: [4, 2, 1], 4: [4, 3], 8: [7]}[vector_width()]
    assert [p for s in submitted for p in s] == points.tolist()
    assert cases == SerialEvaluator().evaluate(task, points)


def test_dask_ships_one_contiguous_share_per_worker_thread(task, space, dask_client, monkeypatch):
    submitted = []
    submit = dask_client.submit

    def spy(fn, task_, points, **kwargs):
        submitted.append(len(points))
        return submit(fn, task_, points, **kwargs)

    monkeypatch.setattr(dask_client, "submit", spy)
    points = some_waypoints(space, 5, seed=4)
    with DaskEvaluator(dask_client) as dask:
        cases = dask.evaluate(task, points)
    assert submitted == [3, 2]
    assert cases == SerialEvaluator().evaluate(task, points)


# ---- a lane does not depend on its batch -------------------------------------------------------
def test_a_batch_gives_each_waypoint_set_the_case_it_gets_alone(task, space):
    points = some_waypoints(space, 6, seed=5)
    batch = evaluate_batch(task, points)
    assert batch == [evaluate_case(task, p) for p in points]
    assert batch[2:4] == evaluate_batch(task, points[2:4])
    assert evaluate_batch(task, []) == []


@dataclasses.dataclass(frozen=True)
class RemusRefusing(Remus100):
    """A simulator that raises for any batch containing one particular waypoint set."""

    refused: tuple = ()

    def simulate_batch(self, waypoints, *args, **kwargs):
        if any(np.asarray(w).tolist() == [list(p) for p in self.refused] for w in waypoints):
            raise FloatingPointError("overflow in the thruster model")
        return super().simulate_batch(waypoints, *args, **kwargs)


def test_a_raising_lane_fails_alone_and_the_rest_of_its_batch_is_evaluated(task, space):
    points = some_waypoints(space, 4, seed=6)
    refusing = RemusRefusing(refused=tuple(map(tuple, points[1].tolist())))
    cases = evaluate_batch(dataclasses.replace(task, vessel=refusing), points)
    assert [c.diverged for c in cases] == [False, True, False, False]
    assert "FloatingPointError: overflow in the thruster model" in cases[1].error
    assert (cases[1].dist, cases[1].unstable) == (space.max_distance, 0.0)
    assert [cases[i] for i in (0, 2, 3)] == [evaluate_case(task, points[i]) for i in (0, 2, 3)]


# ---- seeds in, identical cases out -----------------------------------------------------------------
SEARCH = {"vessel": VESSEL, "strategy": "comb", "budget": 12, "pop_size": 4, "seed": 3}


@pytest.fixture(scope="module")
def serial_search():
    return wpgen.run_search(**SEARCH)


@pytest.mark.parametrize("backend", ["one-by-one", "2 processes", "3 processes", "dask"])
def test_the_same_seed_gives_the_same_search_on_every_backend_and_worker_count(
        serial_search, backend, two_processes, three_processes, dask_client):
    workers = {"one-by-one": OneByOne(), "2 processes": two_processes, "3 processes": three_processes,
               "dask": dask_client}[backend]
    kwargs = {k: v for k, v in SEARCH.items() if k != "vessel"}
    assert wpgen.run_search(SEARCH["vessel"], workers=workers, **kwargs) == serial_search


def test_the_same_seed_gives_the_same_search_in_a_shared_batch(serial_search, two_processes):
    others = [{**SEARCH, "seed": 11}, {**SEARCH, "strategy": "random", "pop_size": 5, "budget": 10}]
    together = wpgen.run_searches([others[0], SEARCH, others[1]], workers=two_processes)
    assert together[1] == serial_search
    assert together[0] == wpgen.run_search(**others[0])
    assert together[2] == wpgen.run_search(**others[1])
    assert {r.timing["searches"] for r in together} == {3}


# ---- run_searches -------------------------------------------------------------------------------------
def test_run_searches_gives_each_search_its_own_result():
    searches = [
        {"vessel": VESSEL, "strategy": "seed", "budget": 9, "pop_size": 4, "seed": 5},
        {"vessel": VESSEL, "strategy": "rnd", "budget": 6, "pop_size": 3, "seed": 5},      # finishes first
        {"vessel": VESSEL, "strategy": "comb", "budget": 8, "pop_size": 4, "seed": 0,
         "unstable_denominator": "switch"},                                                # another task
        {"vessel": "mariner", "strategy": "random", "budget": 4, "pop_size": 2, "seed": 1},  # another vessel
    ]
    reported = []
    searches[0]["progress"] = reported.append
    results = wpgen.run_searches(searches)
    assert [r.n_evaluations for r in results] == [9, 6, 8, 4]
    alone = [wpgen.run_search(**s) for s in searches]
    assert results == alone
    assert [p.n_evaluations for p in reported] == [4, 8, 9] * 2      # the same reports as alone
    assert wpgen.run_searches([]) == []


@pytest.mark.parametrize("searches, message", [
    ({"vessel": VESSEL}, "a sequence of run_search keyword mappings"),
    ([{"vessel": VESSEL, "budget": 10}, {"strategy": "comb"}], r"searches\[1\] has no 'vessel'"),
    ([{"vessel": VESSEL, "budget": 3, "pop_size": 4}], r"searches\[0\]: budget = 3 is smaller than pop_size = 4"),
    ([{"vessel": VESSEL, "workers": 2}], r"searches\[0\]: workers are given to run_searches"),
    ([{"vessel": VESSEL, "colour": "red"}], r"searches\[0\]: unknown argument\(s\) 'colour'"),
    (["mariner"], r"searches\[0\] must be a mapping"),
])
def test_run_searches_names_the_bad_search(searches, message):
    with pytest.raises(ValueError, match=message):
        wpgen.run_searches(searches)
