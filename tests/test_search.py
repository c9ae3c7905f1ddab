"""``run_search``: the public contract of a WPgen search.

Specification: exactly ``budget`` evaluations, every evaluated waypoint set
feasible with the first waypoint fixed, the plan in every WPgen initial
population, a front of non-dominated cases, identical results for one seed,
a JSON round trip keeping all settings and seeds, progress reports, and a
clear ``ValueError`` for bad input.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import pytest_wpgen as wpgen
from pytest_wpgen import Case, SearchResult, vessels
from pytest_wpgen.engine import SearchSpace
from pytest_wpgen.engine import SearchProgress, non_dominated
from pytest_wpgen.vessels.kernel import vector_path

BUDGET = 25          # not a multiple of the population: the last generation is truncated


@pytest.fixture(scope="module")
def ship():
    return vessels.get("mariner")


@pytest.fixture(scope="module")
def result(ship):
    return wpgen.run_search(ship, strategy="comb", budget=BUDGET, pop_size=10, seed=0)


# ---- the shape of a result ------------------------------------------------------------------
def test_exactly_budget_cases_are_evaluated(result):
    assert result.n_evaluations == BUDGET == len(result.cases)


def test_every_case_is_a_feasible_modification_of_the_plan(result, ship):
    space = SearchSpace.for_vessel(ship)
    X = np.array([space.encode(c.waypoints) for c in result.cases])
    assert space.feasible(X).all()
    assert all(c.waypoints[0].tolist() == [0.0, 0.0] for c in result.cases)


def test_the_plan_is_in_the_initial_population(result, ship):
    first = result.cases[:10]
    plan_cases = [c for c in first if c.waypoints == ship.default_waypoints]
    assert len(plan_cases) == 1 and plan_cases[0].dist == 0.0


def test_a_case_carries_its_summary(result):
    case = result.cases[0]
    assert len(case.leg_counts) == len(case.leg_classes) == 5
    assert set(case.leg_classes) <= {"stable", "unstable", "missing"}
    assert case.unstable > 0 and not case.diverged
    assert case.path_type == case.leg_classes


def test_the_front_is_non_dominated_and_dominates_the_rest(result):
    front = result.front
    assert front
    dists = [c.dist for c in front]
    assert dists == sorted(dists)

    def dominates(a: Case, b: Case) -> bool:
        return a.dist <= b.dist and a.unstable >= b.unstable and (a.dist < b.dist or a.unstable > b.unstable)

    for f in front:
        assert not any(dominates(c, f) for c in result.cases)
    for c in result.cases:
        if c not in front:
            assert any(dominates(f, c) or f.objectives == c.objectives for f in front)


def test_the_final_population_indexes_the_cases(result):
    assert len(result.final_population) == 10
    assert all(0 <= i < BUDGET for i in result.final_population)


def test_cases_are_frozen(result):
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.cases[0].dist = 1.0


# ---- determinism -------------------------------------------------------------------------------
def test_the_same_seed_gives_the_same_result(result, ship):
    again = wpgen.run_search(ship, strategy="comb", budget=BUDGET, pop_size=10, seed=0)
    assert again == result


def test_a_vessel_name_works_like_the_vessel(result):
    assert wpgen.run_search("mariner", strategy="comb", budget=BUDGET, pop_size=10, seed=0) == result


def test_another_seed_gives_another_search(result, ship):
    other = wpgen.run_search(ship, strategy="comb", budget=BUDGET, pop_size=10, seed=1)
    assert [c.waypoints for c in other.cases] != [c.waypoints for c in result.cases]


# ---- strategies -----------------------------------------------------------------------------------
@pytest.mark.parametrize("strategy", ["seed", "rnd"])
def test_every_seeding_starts_from_the_plan(ship, strategy):
    res = wpgen.run_search(ship, strategy=strategy, budget=10, pop_size=5, seed=2)
    assert res.cases[0].dist == 0.0
    assert res.n_evaluations == 10


def test_seed_strategy_starts_closer_than_rnd(ship):
    seeded = wpgen.run_search(ship, strategy="seed", budget=10, pop_size=10, seed=4)
    random = wpgen.run_search(ship, strategy="rnd", budget=10, pop_size=10, seed=4)
    assert np.mean([c.dist for c in seeded.cases]) < np.mean([c.dist for c in random.cases])


def test_random_search_spends_the_same_budget_on_fresh_random_populations(ship):
    res = wpgen.run_search(ship, strategy="random", budget=15, pop_size=5, seed=0)
    assert res.n_evaluations == 15
    assert all(c.dist > 0 for c in res.cases)        # uniform draws: the plan is not seeded
    assert set(res.final_population) == set(res.front_indices)
    assert res.settings["algorithm"] == "random search"


# ---- progress ---------------------------------------------------------------------------------------
def test_progress_reports_every_batch(ship):
    reports: list[SearchProgress] = []
    wpgen.run_search(ship, strategy="rnd", budget=12, pop_size=5, seed=0, progress=reports.append)
    assert [p.n_evaluations for p in reports] == [5, 10, 12]
    assert all(p.budget == 12 for p in reports)
    last = reports[-1]
    assert last.front_size >= 1 and last.best_dist == 0.0 and last.best_unstable > 0
    assert last.elapsed >= reports[0].elapsed


# ---- classifying only the front ---------------------------------------------------------------------
@pytest.mark.parametrize("vessel, profile", [("mariner", "paper"), ("remus100", "authors-code")])
def test_classify_front_classifies_the_front_and_the_final_population_as_classify_all_does(vessel, profile):
    every = wpgen.run_search(vessel, strategy="comb", budget=30, pop_size=10, seed=4, profile=profile)
    front = wpgen.run_search(vessel, strategy="comb", budget=30, pop_size=10, seed=4, profile=profile,
                             classify_cases="front")
    # the profile's front too: the authors' code reads the front of the saved parent populations
    members = set(front.archive_front_indices) | set(front.final_population) | set(front.front_indices)
    # the same search: the objectives never read the classes
    assert [c.waypoints for c in front.cases] == [c.waypoints for c in every.cases]
    assert [(c.dist, c.unstable, c.leg_counts) for c in front.cases] == \
        [(c.dist, c.unstable, c.leg_counts) for c in every.cases]
    assert front.front_indices == every.front_indices and front.final_population == every.final_population
    for i, case in enumerate(front.cases):
        if i in members or case.diverged:
            assert case.leg_classes == every.cases[i].leg_classes, i
        else:
            assert case.leg_classes == (), i
    assert len(members) < len(front.cases)
    assert front.settings["classified"].startswith("the front and the final population")
    assert front.timing["classify_front"] > 0


def test_classify_front_reports_the_same_missed_waypoints_while_searching():
    seen = {}
    for mode in ("all", "front"):
        reports: list[SearchProgress] = []
        wpgen.run_search("npsauv", strategy="rnd", budget=30, pop_size=10, seed=0, progress=reports.append,
                         classify_cases=mode)
        seen[mode] = [(p.front_size, p.best_unstable, p.best_missed_waypoint) for p in reports]
    assert seen["front"] == seen["all"]


@pytest.mark.parametrize("mode", ["front", "none"])
def test_classify_all_completes_a_result_to_what_classify_all_gives(mode):
    from pytest_wpgen import profiles
    from pytest_wpgen.engine import classify_all

    every = wpgen.run_search("remus100", strategy="rnd", budget=20, pop_size=10, seed=5)
    partial = wpgen.run_search("remus100", strategy="rnd", budget=20, pop_size=10, seed=5, classify_cases=mode)
    assert partial != every
    # the paper's profile searched beyond the Remus 100's depth rating: its vessel simulates them again
    completed = classify_all(partial, profiles.get("paper").vessel_for(vessels.get("remus100")))
    assert completed == every                        # cases, fronts and settings (but timing)
    assert classify_all(completed, "remus100") is completed
    with pytest.raises(ValueError, match="the result is a search on 'remus100'; got the vessel 'mariner'"):
        classify_all(partial, "mariner")
    # a case the vessel does not reproduce: not the vessel the search ran
    k = next(i for i, c in enumerate(partial.cases) if not c.leg_classes)
    altered = dataclasses.replace(partial, cases=tuple(
        dataclasses.replace(c, unstable=c.unstable + 1.0) if i == k else c for i, c in enumerate(partial.cases)))
    with pytest.raises(ValueError, match=f"remus100 is not the vessel this search ran .*: case {k} simulated again"):
        classify_all(altered, profiles.get("paper").vessel_for(vessels.get("remus100")))


def test_an_unstable_selection_of_a_front_classified_search_is_a_clear_error(ship):
    from pytest_wpgen.testing.checking import select_cases

    res = wpgen.run_search(ship, strategy="comb", budget=20, pop_size=10, seed=0, classify_cases="front")
    assert select_cases(res, "front")
    with pytest.raises(ValueError, match="selection 'unstable' needs every case's leg classes, but .* of the "
                                         "20 cases have none .*classify_cases='all'"):
        select_cases(res, "unstable")


# ---- persistence ---------------------------------------------------------------------------------------
def test_save_and_load_round_trip(result, tmp_path):
    path = result.save(tmp_path / "run" / "result.json")
    loaded = SearchResult.load(path)
    assert loaded == result
    assert loaded.front == result.front
    assert loaded.timing["backend"] == "serial"


def test_the_json_keeps_all_settings_and_seeds(result, tmp_path):
    data = json.loads(result.save(tmp_path / "r.json").read_text())
    assert (data["vessel"], data["strategy"], data["budget"], data["pop_size"], data["seed"]) == \
        ("mariner", "comb", BUDGET, 10, 0)
    settings = data["settings"]
    assert settings["delta"] == 400.0 and settings["min_wp_distance"] == 401.0
    assert settings["operators"]["sbx_eta"] == 20 and settings["operators"]["pm_eta"] == 20
    assert settings["classifier"]["threshold"] == 0.1
    assert settings["unstable_denominator"] == "plan"
    assert settings["navigation"]["r_switch"] == 400.0
    assert settings["versions"]["vector_path"] == vector_path()      # reproducible bit for bit on it only
    assert len(data["cases"]) == BUDGET and data["cases"][0]["leg_counts"]


def test_a_case_round_trips_through_a_dict(result):
    case = result.cases[3]
    assert Case.from_dict(json.loads(json.dumps(case.to_dict()))) == case


def test_loading_something_else_is_a_value_error(tmp_path):
    path = tmp_path / "other.json"
    path.write_text('{"format": "something"}')
    with pytest.raises(ValueError, match="not a pytest-wpgen search result"):
        SearchResult.load(path)


# ---- options --------------------------------------------------------------------------------------------
def test_a_custom_plan_delta_and_authors_settings(ship):
    from pytest_wpgen.profiles import AUTHORS_CODE

    plan = [[0, 0], [2000, 0], [4000, 2000]]
    res = wpgen.run_search(ship, strategy="rnd", budget=4, pop_size=2, seed=0, plan=plan, delta=100.0,
                           classifier=AUTHORS_CODE.classifier_for("mariner"), unstable_denominator="switch")
    assert res.plan == wpgen.Waypoints(plan)
    assert all(c.dist <= np.sqrt(4 * 100.0 ** 2) for c in res.cases)
    assert res.settings["classifier"]["signals"] == ["surge", "sway"]
    assert res.settings["unstable_denominator"] == "switch"


# ---- bad input -------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, message", [
    ({"budget": 0}, "budget must be >= 1; got 0"),
    ({"budget": -5}, "budget must be >= 1; got -5"),
    ({"budget": 5, "pop_size": 10}, "budget = 5 is smaller than pop_size = 10"),
    ({"pop_size": 1}, "pop_size must be >= 2; got 1"),
    ({"budget": 10.5}, "budget must be an integer; got 10.5"),
    ({"strategy": "greedy"}, "unknown strategy 'greedy'"),
    ({"delta": 0.0}, "delta must be > 0 m; got 0.0"),
    ({"delta": -3}, "delta must be > 0 m; got -3"),
    ({"plan": [[0, 0], [300, 0], [2000, 0]]}, "the plan itself is infeasible: waypoints 0 and 1"),
    ({"plan": [[0, 0, 0], [3000, 0, 0]]}, "mariner needs 2-D waypoints"),
    ({"seed": -1}, "seed must be >= 0"),
    ({"unstable_denominator": "lengths"}, "unknown unstable_denominator 'lengths'"),
    ({"progress": "bar"}, "progress must be a callable"),
    ({"workers": 0}, "workers must be >= 1"),
    ({"classify_cases": "some"}, "classify_cases must be True, False or one of 'all', 'front', 'none'; got 'some'"),
])
def test_bad_input_is_a_clear_value_error(ship, kwargs, message):
    args = {"strategy": "comb", "budget": 10, "pop_size": 10, "seed": 0, **kwargs}
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        wpgen.run_search(ship, **args)


def test_an_unknown_vessel_is_a_value_error():
    with pytest.raises(ValueError, match="unknown vessel 'titanic'"):
        wpgen.run_search("titanic", budget=10)


# ---- the non-dominated filter -------------------------------------------------------------------------
def test_non_dominated_minimises_dist_and_maximises_unstable():
    dist = [0.0, 10.0, 5.0, 20.0, 10.0, 30.0]
    unstable = [1.0, 3.0, 2.0, 2.5, 3.0, 4.0]
    # 3 (20, 2.5) is dominated by 1 (10, 3); 4 duplicates 1
    assert non_dominated(dist, unstable).tolist() == [0, 2, 1, 5]
    assert non_dominated(dist, unstable, valid=[True, False, True, True, True, True]).tolist() == [0, 2, 4, 5]


def test_a_mating_that_yields_nothing_new_is_replaced_by_fresh_random_individuals(ship, monkeypatch):
    # pymoo's mating gives up when it only produces duplicates (a collapsed population);
    # the budget must still be spent exactly, on feasible individuals
    from pymoo.algorithms.base.genetic import GeneticAlgorithm

    monkeypatch.setattr(GeneticAlgorithm, "_infill", lambda self: None)
    res = wpgen.run_search(ship, strategy="seed", budget=14, pop_size=4, seed=0)
    space = SearchSpace.for_vessel(ship)
    assert res.n_evaluations == 14
    assert space.feasible(np.array([space.encode(c.waypoints) for c in res.cases])).all()


def test_a_result_whose_final_population_is_not_among_its_cases_is_refused(tmp_path):
    """A crafted or cut result file is a clear error, never an IndexError deep inside the front."""
    result = wpgen.run_search("mariner", budget=10, seed=0)
    data = result.to_dict()
    data["cases"] = data["cases"][:5]
    with pytest.raises(ValueError, match="final_population index .* is not one of the 5 cases"):
        SearchResult.from_dict(data)


# ---- the authors' code to the letter: the saved parent populations, their distance ------------------
@pytest.mark.parametrize("strategy", ["seed", "rnd"])
def test_the_saved_parents_are_every_population_but_the_final_one(ship, strategy):
    # WPgen.m saves the initial population, then the parents before every selection: a case evaluated
    # in the last batch is never saved, and a final-population member not saved is from that batch
    res = wpgen.run_search(ship, strategy=strategy, budget=60, pop_size=10, seed=2, profile="authors-code")
    saved = set(res.saved_parents)
    assert set(range(10)) <= saved                             # the initial population
    assert max(saved) < 50                                     # nothing of the last batch
    assert set(res.final_population) - saved <= set(range(50, 60))
    assert res.front_kind == "saved-parents"
    front = res.front_indices
    assert set(front) <= saved
    assert list(front) == [sorted(saved)[k] for k in non_dominated(
        [res.cases[i].dist for i in sorted(saved)], [res.cases[i].unstable for i in sorted(saved)],
        [not res.cases[i].diverged for i in sorted(saved)])]


def test_the_saved_parents_of_one_generation_are_the_initial_population(ship):
    res = wpgen.run_search(ship, strategy="comb", budget=10, pop_size=10, seed=1, profile="authors-code")
    assert res.saved_parents == tuple(range(10))


def test_random_search_saves_every_batch(ship):
    res = wpgen.run_search(ship, strategy="random", budget=30, pop_size=10, seed=1, profile="authors-code")
    assert res.saved_parents == tuple(range(30))
    assert res.front_indices == res.archive_front_indices


def test_the_authors_profile_sums_the_per_waypoint_distances_and_keeps_duplicates(ship):
    res = wpgen.run_search(ship, strategy="seed", budget=20, pop_size=10, seed=3, profile="authors-code")
    for case in res.cases:
        offsets = np.linalg.norm(case.waypoints.array - res.plan.array, axis=1)
        assert case.dist == pytest.approx(offsets.sum(), abs=1e-9)
    assert res.settings["operators"]["eliminate_duplicates"] is False
    assert res.settings["operators"]["seeding"] == "plan-mutants"
    assert all(np.abs(c.waypoints.array - res.plan.array).max() <= 20.0 for c in res.cases[:10])


def test_a_result_without_saved_parents_says_so_for_that_front(result):
    old = dataclasses.replace(result, saved_parents=())
    with pytest.raises(ValueError, match="does not record the parent populations"):
        old.front_of("saved-parents")
    with pytest.raises(ValueError, match="unknown front 'best'"):
        result.front_of("best")
    with pytest.raises(ValueError, match="saved_parents index 99"):
        dataclasses.replace(result, saved_parents=(99,))


def test_saved_parents_survive_the_json_round_trip(tmp_path, result):
    again = SearchResult.load(result.save(tmp_path / "r.json"))
    assert again.saved_parents == result.saved_parents and len(result.saved_parents) >= 10
