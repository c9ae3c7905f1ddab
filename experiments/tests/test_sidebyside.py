"""The upper cluster of fit_unstable: which runs' fronts a side-by-side reason counts."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from wpgen_experiments.sidebyside import CLUSTER_GAP, cluster_edge


@given(low=st.lists(st.floats(0.0, 0.3), min_size=1, max_size=30),
       high=st.lists(st.floats(0.7, 1.0), min_size=1, max_size=30), top=st.floats(1e-3, 1e5))
def test_two_groups_far_apart_split_at_the_gap_between_them(low, high, top):
    # within a group no gap exceeds 0.3 of the axis, between them every gap is at least 0.4
    edge = cluster_edge([u * top for u in low + high])
    assert edge == min(high) * top


@given(values=st.lists(st.floats(1 - 0.9 * CLUSTER_GAP, 1.0), min_size=1, max_size=60), top=st.floats(1e-3, 1e5))
def test_runs_whose_largest_values_lie_closer_than_the_gap_form_one_group(values, top):
    assert cluster_edge([u * top for u in values]) is None


def test_a_family_of_values_counts_whole_not_only_the_largest():
    # the NPS AUV under the authors' code: loiters score 0.79 to 1.00 of the largest, the other runs
    # at most 0.23 of it; all loiters are in the cluster, not only the run at the very top
    largest = [0.01, 0.02, 0.05, 0.07, 0.12, 0.23, 0.79, 0.95, 0.97, 1.0]
    assert cluster_edge(np.multiply(largest, 20376.59)) == 0.79 * 20376.59


def test_runs_without_a_front_take_no_part():
    assert cluster_edge([-np.inf, 1.0, 2.0, 10.0]) == 10.0
    assert cluster_edge([-np.inf, 10.0]) is None
    assert cluster_edge([]) is None


def test_a_reading_within_five_points_is_called_agreeing_not_a_cause():
    # the audit: "the reading ... explains the difference" claimed a cause where only agreement was shown
    from wpgen_experiments.sidebyside import Reading, _rq3_reason

    close, far = Reading("ours: a", (), "runs under a"), Reading("ours: b", (), "runs under b")
    text = _rq3_reason([(far, 30.0), (close, 22.0)], 20.0, lambda reading: None, "%")
    assert text == "ours: b 30.0% vs 20.0%; within 5 points: ours: a (runs under a) -- a reading that agrees, " \
                   "not a cause shown"
    assert "explain" not in text
