"""Exact 2-D hypervolume and the campaign's global ideal/nadir normalisation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pytest_wpgen.engine.hypervolume import (
    PLATEMO_MARGIN, CampaignNormalisation, campaign_normalisation, hypervolume_2d, minimisation_form,
    normalised_objectives,
)

points = st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=25)


# ---- hypervolume_2d ---------------------------------------------------------------------------
def test_hypervolume_of_a_hand_computed_staircase():
    # three steps under reference (4, 4): 3 x 1 + 2 x 1 + 1 x 1
    front = [(1, 3), (2, 2), (3, 1)]
    assert hypervolume_2d(front, (4, 4)) == pytest.approx(6.0)


def test_dominated_duplicate_and_outside_points_add_nothing():
    front = [(1, 3), (2, 2), (3, 1)]
    extra = [(2.5, 2.5), (2, 2), (5, 0), (0, 5), (4, 1)]       # dominated, duplicate, beyond the reference
    assert hypervolume_2d(front + extra, (4, 4)) == pytest.approx(6.0)
    assert hypervolume_2d([], (4, 4)) == 0.0
    assert hypervolume_2d([(4, 0)], (4, 4)) == 0.0              # on the reference boundary


@given(points)
def test_hypervolume_matches_moocore_and_pymoo(pts):
    moocore = pytest.importorskip("moocore")
    from pymoo.indicators.hv import HV

    ref = np.array([1.1, 1.1])
    arr = np.array(pts)
    ours = hypervolume_2d(arr, ref)
    assert ours == pytest.approx(float(moocore.hypervolume(arr, ref=ref)), abs=1e-12)
    assert ours == pytest.approx(float(HV(ref_point=ref)(arr)), abs=1e-12)


# ---- the existing CI-gating normalisation keeps its behaviour ------------------------------------
def test_normalised_objectives_divide_by_the_given_scales():
    out = normalised_objectives([100.0, 50.0], [2.0, 4.0], dist_scale=200.0, unstable_scale=4.0)
    np.testing.assert_allclose(out, [[0.5, -0.5], [0.25, -1.0]])


def test_minimisation_form_negates_fit_unstable():
    np.testing.assert_allclose(minimisation_form([0.0, 10.0], [3.0, 5.0]), [[0.0, -3.0], [10.0, -5.0]])
    with pytest.raises(ValueError):
        minimisation_form([1.0], [1.0, 2.0])


# ---- the campaign normalisation ------------------------------------------------------------------
def fronts_of_two_runs():
    # dist in m, unstable in samples/m: (dist, unstable)
    run_a = minimisation_form([0.0, 100.0, 300.0], [10.0, 12.0, 20.0])
    run_b = minimisation_form([50.0, 400.0], [11.0, 30.0])
    return run_a, run_b


def test_ideal_and_nadir_are_taken_over_all_fronts():
    norm = campaign_normalisation(fronts_of_two_runs())
    assert norm.ideal == (0.0, -30.0)        # best dist, best (largest) unstable
    assert norm.nadir == (400.0, -10.0)      # worst dist on a front, worst unstable on a front
    assert norm.margin == PLATEMO_MARGIN
    # the reference point (1, 1) normalised is ideal + 1.1 (nadir - ideal) in objective space
    assert norm.reference_objectives == pytest.approx((440.0, -8.0))


def test_normalised_points_map_ideal_to_zero_and_nadir_to_one_over_margin():
    norm = campaign_normalisation(fronts_of_two_runs())
    np.testing.assert_allclose(norm.normalise([norm.ideal, norm.nadir]), [[0.0, 0.0], [1 / 1.1, 1 / 1.1]])


def test_campaign_hypervolume_by_hand():
    norm = campaign_normalisation(fronts_of_two_runs())
    assert norm.hypervolume([norm.ideal]) == pytest.approx(1.0)               # the utopia point fills it all
    assert norm.hypervolume([norm.nadir]) == pytest.approx((1 - 1 / 1.1) ** 2)  # the nadir still counts
    run_a, _ = fronts_of_two_runs()
    # normalised run a: x = d / 440, y = (-u + 30) / 22 -> (0, 20/22), (100/440, 18/22), (300/440, 10/22)
    pts = [(0.0, 20 / 22), (100 / 440, 18 / 22), (300 / 440, 10 / 22)]
    expected = (1 - 0) * (1 - 20 / 22) + (1 - 100 / 440) * (20 / 22 - 18 / 22) + (1 - 300 / 440) * (18 / 22 - 10 / 22)
    assert hypervolume_2d(pts, (1, 1)) == pytest.approx(expected)
    assert norm.hypervolume(run_a) == pytest.approx(expected)


def test_every_runs_hypervolume_is_in_zero_one():
    fronts = fronts_of_two_runs()
    norm = campaign_normalisation(fronts)
    for f in fronts:
        assert 0.0 < norm.hypervolume(f) <= 1.0


def test_hypervolume_does_not_depend_on_the_objectives_units():
    fronts = fronts_of_two_runs()
    km = [f * np.array([1e-3, 1.0]) for f in fronts]          # metres -> kilometres
    hv_m = [campaign_normalisation(fronts).hypervolume(f) for f in fronts]
    hv_km = [campaign_normalisation(km).hypervolume(f) for f in km]
    np.testing.assert_allclose(hv_m, hv_km)


def test_a_component_all_fronts_agree_on_is_divided_by_the_margin_only():
    norm = campaign_normalisation([minimisation_form([0.0, 10.0], [5.0, 5.0])])
    assert norm.ideal[1] == norm.nadir[1] == -5.0
    np.testing.assert_allclose(norm.normalise([(10.0, -5.0)]), [[1 / 1.1, 0.0]])


def test_empty_fronts_are_ignored_and_all_empty_is_an_error():
    run_a, run_b = fronts_of_two_runs()
    assert campaign_normalisation([run_a, np.empty((0, 2)), run_b]) == campaign_normalisation([run_a, run_b])
    with pytest.raises(ValueError, match="no front"):
        campaign_normalisation([np.empty((0, 2))])


def test_normalisation_refuses_inconsistent_bounds():
    with pytest.raises(ValueError, match="nadir"):
        CampaignNormalisation(ideal=(1.0, 0.0), nadir=(0.0, 1.0))
    with pytest.raises(ValueError, match="margin"):
        CampaignNormalisation(ideal=(0.0, 0.0), nadir=(1.0, 1.0), margin=0.5)


def test_the_authors_normalisation_divides_by_the_largest_values():
    # calculateHV.m: points (1 - f/F, d/D), reference (1, 1), F and D the largest saved values, no margin
    from pytest_wpgen.engine.hypervolume import ratio_to_max_normalisation

    norm = ratio_to_max_normalisation(800.0, 20.0)
    np.testing.assert_allclose(norm.normalise(minimisation_form([200.0, 0.0], [5.0, 20.0])),
                               [[0.25, 0.75], [0.0, 0.0]])
    assert norm.hypervolume(minimisation_form([0.0], [20.0])) == pytest.approx(1.0)     # the ideal corner
    assert norm.hypervolume(minimisation_form([400.0], [10.0])) == pytest.approx(0.25)
    with pytest.raises(ValueError, match="positive and finite"):
        ratio_to_max_normalisation(800.0, float("inf"))
