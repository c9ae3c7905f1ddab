"""One request per search: resolved once, and everything after reads it."""

from __future__ import annotations

import pytest

import pytest_wpgen as wpgen
from pytest_wpgen import profiles, vessels
from pytest_wpgen.engine import SearchRequest, run_requests


def test_a_request_runs_the_search_that_run_search_runs():
    request = SearchRequest.resolve("remus100", "comb", budget=20, pop_size=10, seed=3, classify_cases="front")
    (from_request,) = run_requests([request])
    assert from_request == wpgen.run_search("remus100", "comb", budget=20, pop_size=10, seed=3, classify_cases="front")


def test_a_request_holds_the_vessel_under_its_profile_and_the_task_of_its_space():
    remus = vessels.get("remus100")
    request = SearchRequest.resolve(remus, budget=10)
    assert request.profile is profiles.get() and request.vessel == profiles.get().vessel_for(remus)
    assert request.vessel.max_depth is None                      # the paper's reading lifts the 100 m rating
    task = request.task()
    assert (task.vessel, task.plan, task.worst_dist) == (request.vessel, request.space.plan, request.space.max_distance)
    assert task.classifier == profiles.get().classifier_for("remus100") and task.classify
    assert not request.with_progress(print).task(classify=False).classify
    assert request.with_progress(print) == request                # the callback is not part of the search


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"budget": 5}, "budget = 5 is smaller than pop_size = 10"),
    ({"strategy": "nsga3"}, "unknown strategy 'nsga3'"),
    ({"profile": "mine"}, "unknown profile 'mine'"),
    ({"classify_cases": "some"}, "classify_cases must be"),
    ({"simulation_timeout": 0}, "simulation_timeout must be a positive number"),
])
def test_a_request_refuses_what_run_search_refuses(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SearchRequest.resolve("mariner", **kwargs)


def test_every_result_records_the_one_environment_stamp():
    from pytest_wpgen.environment import versions

    result = wpgen.run_search("mariner", budget=10, seed=0)
    stamp = result.settings["versions"]
    assert set(stamp) == set(versions()) >= {"pytest_wpgen", "numpy", "scipy", "numba", "pymoo", "vector_path"}
    import numba

    assert stamp["numba"] == numba.__version__       # the package that changes the bits


def test_front_is_the_profiles_front_and_the_archive_front_keeps_its_own_name(tmp_path):
    result = wpgen.run_search("remus100", budget=40, seed=2)
    assert result.front_kind == "final-population" == profiles.get().front
    assert result.front == result.final_front and set(result.front_indices) <= set(result.final_population)
    assert result.archive_front == result.front_of("archive")
    data = result.to_dict()
    assert data["front"] == list(result.final_front_indices)
    assert data["archive_front"] == list(result.archive_front_indices)
    path = tmp_path / "result.json"
    result.save(path)
    assert wpgen.SearchResult.load(path).front == result.front
