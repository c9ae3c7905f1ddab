"""Profiles: one named reading of the method, selectable in every entry point and recorded in the results."""

from __future__ import annotations


import numpy as np
import pytest

import pytest_wpgen as wpgen
from pytest_wpgen import profiles, vessels
from pytest_wpgen.cli import main as wpgen_main
from pytest_wpgen.engine.classify import ClassifierSettings
from pytest_wpgen.engine.space import SearchSpace


def test_three_profiles_are_registered_the_paper_first():
    assert profiles.names() == ("paper", "authors-code", "authors-objectives")
    assert profiles.get() is profiles.get("paper") is profiles.PAPER


def test_the_paper_profile_reads_the_paper():
    p = profiles.get("paper")
    assert p.classifier_for("mariner") == ClassifierSettings()          # roll/pitch/yaw, 0.1, autocovariance
    assert (p.unstable_denominator, p.depth_bounds, p.depth_rating, p.front) == \
        ("plan", "plan-delta", False, "final-population")


def test_the_authors_code_profile_reads_their_code():
    p = profiles.get("authors-code")
    assert p.classifier_for("mariner") == ClassifierSettings(threshold=0.01, signals=("surge", "sway"), remove_mean=False,
                                                            peak_rule="authors-code", leg_split="r-switch")
    assert p.classifier_for("remus100") == p.classifier_for("mariner").replace(signals=("roll", "pitch", "yaw"))
    assert (p.unstable_denominator, p.depth_bounds, p.min_span) == ("switch", "surface", 1.0)
    # their search to the letter (experiments/authors-code-reading.md): seedPopulation.m's plan mutants,
    # the per-waypoint distances summed, no duplicate elimination, the front of the saved parents
    assert (p.seeding, p.distance, p.eliminate_duplicates, p.front) == \
        ("plan-mutants", "sum", False, "saved-parents")


def test_the_earlier_authors_code_reading_stays_available_as_authors_objectives():
    old, new = profiles.get("authors-objectives"), profiles.get("authors-code")
    assert old.classifier_for("mariner") == new.classifier_for("mariner")
    assert (old.unstable_denominator, old.depth_bounds) == (new.unstable_denominator, new.depth_bounds)
    assert (old.seeding, old.distance, old.eliminate_duplicates, old.front) == \
        ("algorithm-1", "euclidean", True, "final-population")
    # a run file of the earlier authors-code reading (no seeding, distance, ... fields) reads as it
    saved = {k: v for k, v in old.to_dict().items()
             if k not in ("seeding", "distance", "eliminate_duplicates", "min_span")}
    assert profiles.Profile.from_dict({**saved, "name": "authors-code"}) == old.replace(name="authors-code")


@pytest.mark.parametrize("field, value, message", [
    ("seeding", "algorithm-2", "unknown seeding 'algorithm-2'"),
    ("distance", "manhattan", "unknown fit_distWPs form 'manhattan'"),
    ("min_span", 0.0, "min_span must be a positive number of metres"),
    ("min_span", float("inf"), "min_span must be a positive number of metres"),
    ("eliminate_duplicates", "yes", "eliminate_duplicates must be True or False"),
])
def test_a_profile_refuses_unknown_choices(field, value, message):
    with pytest.raises(ValueError, match=message):
        profiles.get("paper").replace(name="x", **{field: value})


def test_an_unknown_profile_is_refused_naming_the_known_ones():
    with pytest.raises(ValueError, match="unknown profile 'matlab'; known: paper, authors-code, authors-objectives"):
        profiles.get("matlab")
    with pytest.raises(ValueError, match="unknown front"):
        profiles.get("paper").replace(name="x", front="best")


def test_a_profile_round_trips_through_a_dict():
    for name in profiles.names():
        p = profiles.get(name)
        assert profiles.Profile.from_dict(p.to_dict()) == p


# ---- the search space ---------------------------------------------------------------------------
def test_the_paper_profile_searches_plus_minus_150_m_of_depth_beyond_the_remus_rating():
    remus = vessels.get("remus100")
    assert remus.max_depth == 100.0                               # the rating stays on the vessel
    lifted = profiles.get("paper").vessel_for(remus)
    assert lifted.max_depth is None
    space = SearchSpace.for_vessel(lifted)
    z_upper = space.upper.reshape(-1, 3)[:, 2]
    z_lower = space.lower.reshape(-1, 3)[:, 2]
    plan_z = remus.default_waypoints.array[1:, 2]
    np.testing.assert_array_equal(z_upper, plan_z + 150.0)        # 100 m waypoints have room downwards
    np.testing.assert_array_equal(z_lower, np.maximum(plan_z - 150.0, 0.0))


def test_the_rating_stays_available_in_a_profile_variant():
    rated = profiles.get("paper").replace(name="paper-rated", depth_rating=True)
    remus = rated.vessel_for(vessels.get("remus100"))
    assert remus.max_depth == 100.0
    assert SearchSpace.for_vessel(remus).upper.reshape(-1, 3)[:, 2].max() == 100.0


def test_the_authors_code_profile_searches_depth_from_the_surface():
    npsauv = vessels.get("npsauv")
    space = SearchSpace.for_vessel(profiles.get("authors-code").vessel_for(npsauv), depth_bounds="surface")
    assert np.all(space.lower.reshape(-1, 3)[:, 2] == 0.0)       # [0, z + 150], the plan's 200 m too
    np.testing.assert_array_equal(space.upper.reshape(-1, 3)[:, 2], npsauv.default_waypoints.array[1:, 2] + 150.0)


# ---- the entry points ---------------------------------------------------------------------------
def test_run_search_records_the_profile_and_uses_its_choices():
    res = wpgen.run_search("remus100", budget=20, seed=3, profile="authors-code")
    assert res.settings["profile"]["name"] == "authors-code" and res.settings["profile"]["modified"] == []
    assert res.settings["unstable_denominator"] == "switch" and res.settings["depth_bounds"] == "surface"
    assert res.settings["classifier"] == profiles.AUTHORS_CODE.classifier_for("remus100").to_dict()
    assert res.settings["max_depth"] is None
    default = wpgen.run_search("remus100", budget=20, seed=3)
    assert default.settings["profile"]["name"] == "paper"


def test_explicit_arguments_override_the_profile_and_say_so():
    res = wpgen.run_search("mariner", budget=10, seed=0, unstable_denominator="switch")
    assert res.settings["profile"]["name"] == "paper" and res.settings["profile"]["modified"] == ["unstable_denominator"]


def test_both_fronts_are_offered():
    res = wpgen.run_search("remus100", budget=30, seed=1)
    final = set(res.final_front_indices)
    assert final <= set(res.final_population) and final
    assert res.front_of() == res.final_front                    # the paper profile: PlatEMO's front
    assert res.front_of("archive") == res.archive_front
    assert res.front == res.final_front == res.front_of()     # "front" is the profile's: PlatEMO's final population
    # a final-population member on the archive front is on the final front too
    assert set(res.archive_front_indices) & set(res.final_population) <= final


def test_wpgen_search_takes_a_profile(tmp_path, capsys):
    assert wpgen_main(["search", "remus100", "--budget", "10", "--profile", "authors-code", "--no-plot", "--quiet",
                       "--out", str(tmp_path)]) == 0
    assert "; profile authors-code" in capsys.readouterr().out
    assert wpgen.SearchResult.load(tmp_path / "result.json").settings["profile"]["name"] == "authors-code"


def test_wpgen_search_refuses_an_unknown_profile(tmp_path, capsys):
    assert wpgen_main(["search", "remus100", "--profile", "matlab", "--out", str(tmp_path)]) == 2
    assert "invalid choice: 'matlab'" in capsys.readouterr().err


PLUGIN_TEST = """
import pytest_wpgen as wpgen

@wpgen.search(vessel="remus100", budget=10, seed=1, cases="all", max_cases=2)
def test_depth(case):
    assert case.waypoints.array.shape == (7, 3)
"""


def test_the_plugin_takes_a_profile_option_and_ini(pytester):
    pytester.makepyfile(PLUGIN_TEST)
    result = pytester.runpytest("-p", "no:cacheprovider", "--wpgen-profile=authors-code", "--wpgen-db=none",
                                "--wpgen-record=none")
    result.assert_outcomes(passed=1)
    pytester.makeini("[pytest]\nwpgen_profile = matlab\n")
    bad = pytester.runpytest("-p", "no:cacheprovider")
    assert bad.ret != 0
    bad.stderr.fnmatch_lines(["*ini setting wpgen_profile must be one of paper, authors-code, authors-objectives; got 'matlab'*"])


def test_the_plugin_option_defaults_to_the_default_profile(tmp_path):
    """--wpgen-profile's default is written out in the light options module; it is profiles.DEFAULT."""
    from pytest_wpgen.plugin.options import parse_settings

    settings = parse_settings(lambda flag: (None, False), tmp_path)
    assert settings.profile == profiles.DEFAULT
