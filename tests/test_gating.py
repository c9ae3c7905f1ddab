"""CI gating: statistics saved by name, gates parsed and compared."""

from __future__ import annotations

import pytest

from pytest_wpgen.engine.hypervolume import hypervolume_2d
from pytest_wpgen.testing.gating import (SearchStatistics, compare_statistics, load_statistics, parse_fail_criteria,
                                 save_statistics)


def stats(hv=0.5, failures=0, test_id="t::a"):
    return SearchStatistics(test_id=test_id, vessel="mariner", strategy="comb", budget=10, seed=0, evaluations=10,
                          wall_time=1.0, front_size=3, hypervolume=hv, cases_checked=3, failing_cases=failures,
                          replayed_cases=0, class_counts={"stable": 10, "unstable": 5, "missing": 0})


def test_parse_gates():
    hv, fail = parse_fail_criteria("hv:5%, failures:0")
    assert (hv.metric, hv.threshold, hv.relative) == ("hv", 5.0, True)
    assert (fail.metric, fail.threshold, fail.relative) == ("failures", 0.0, False)
    for bad in ("hv", "hv:-1", "speed:5%", ""):
        with pytest.raises(ValueError):
            parse_fail_criteria(bad)


def test_save_load_round_trip(tmp_path):
    save_statistics(tmp_path, "base", {"t::a": stats()})
    assert load_statistics(tmp_path, "base") == {"t::a": stats()}
    with pytest.raises(ValueError, match="no saved wpgen statistics named 'other'"):
        load_statistics(tmp_path, "other")
    with pytest.raises(ValueError, match="may only contain"):
        save_statistics(tmp_path, "../escape", {})


def test_hypervolume_growth_beyond_the_gate_fails():
    gates = parse_fail_criteria("hv:5%")
    assert not compare_statistics({"t::a": stats(0.5)}, {"t::a": stats(0.52)}, gates)[0].violations
    row = compare_statistics({"t::a": stats(0.5)}, {"t::a": stats(0.53)}, gates)[0]
    assert row.violations and row.hv_change_percent == pytest.approx(6.0)
    assert not compare_statistics({"t::a": stats(0.5)}, {"t::a": stats(0.3)}, gates)[0].violations


def test_more_failures_than_allowed_fail():
    gates = parse_fail_criteria("failures:0")
    assert compare_statistics({"t::a": stats(failures=1)}, {"t::a": stats(failures=2)}, gates)[0].violations
    assert not compare_statistics({"t::a": stats(failures=1)}, {"t::a": stats(failures=1)}, gates)[0].violations


def test_a_new_test_has_no_baseline_and_breaks_no_gate():
    row = compare_statistics({}, {"t::new": stats()}, parse_fail_criteria("hv:0%"))[0]
    assert row.hv_before is None and not row.violations


def test_hypervolume_of_a_hand_computed_front():
    # points (0.2, 0.6), (0.4, 0.3), (0.7, 0.1), reference (1, 1): 0.32 + 0.18 + 0.06 = 0.56
    assert hypervolume_2d([(0.4, 0.3), (0.2, 0.6), (0.7, 0.1), (0.8, 0.8)], (1, 1)) == pytest.approx(0.56)
    assert hypervolume_2d([(1.2, 0.1)], (1, 1)) == 0.0


def test_a_baseline_of_another_front_is_not_compared_silently():
    """Statistics saved before the front was recorded are of the archive front; the gate says so."""
    from pytest_wpgen.testing.gating import FailCriterion, SearchStatistics, compare_statistics

    fields = dict(test_id="t", vessel="mariner", strategy="comb", budget=20, seed=0, evaluations=20, wall_time=1.0,
                  front_size=3, hypervolume=0.5, cases_checked=3, failing_cases=0, replayed_cases=0)
    old = SearchStatistics.from_dict(fields)                          # no "front": written before it was recorded
    assert old.front == "archive"
    now = SearchStatistics(**fields, front="final-population")
    (row,) = compare_statistics({"t": old}, {"t": now}, (FailCriterion("hv", 5.0, True),))
    assert row.violations and "not comparable" in row.violations[0]
    (same,) = compare_statistics({"t": now}, {"t": now}, (FailCriterion("hv", 5.0, True),))
    assert same.violations == ()
