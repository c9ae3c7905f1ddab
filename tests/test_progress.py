"""Progress phases and what a person sees of them (terminal vs pipe), and the words of a case."""

from __future__ import annotations

import pytest

from pytest_wpgen import vessels
from pytest_wpgen.testing.checking import check_cases
from pytest_wpgen.testing.describe import WaypointOffset, waypoint_offsets
from pytest_wpgen.testing.progress import TestProgress, Throttle


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def event(phase="checking", done=1, total=10, elapsed=5.0, test_id="t::x"):
    return TestProgress(test_id, phase, done, total, 0, elapsed)


def test_a_pipe_gets_phase_boundaries_and_a_line_every_ten_seconds():
    clock = Clock()
    shown = Throttle(tty=False, clock=clock)
    assert not shown(event(elapsed=1.0))                   # a test done within 2 s stays quiet
    assert shown(event(done=1))                            # a phase starts
    clock.now = 5.0
    assert not shown(event(done=2))
    clock.now = 10.5
    assert shown(event(done=3))
    clock.now = 11.0
    assert shown(event(done=10))                           # the phase ends
    assert shown(event("recording", 0, 2))                 # the next begins


def test_a_terminal_is_redrawn_at_most_twice_a_second():
    clock = Clock()
    shown = Throttle(tty=True, clock=clock)
    assert shown(event(done=1))
    clock.now = 0.2
    assert not shown(event(done=2))
    clock.now = 0.6
    assert shown(event(done=3))


def test_a_compiling_notice_is_always_shown_at_once_and_says_what_happens():
    # the finding: the first search printed nothing for 19 s (compiling) - a silence the
    # quiet start of 2 s must never hide the reason of
    for tty in (True, False):
        shown = Throttle(tty=tty, clock=Clock())
        notice = TestProgress("t::x", "compiling", 0, None, 0, 0.0,
                              "compiling the mariner simulator (once per machine, ~10 s)", "gw0")
        assert shown(notice)
        assert notice.line() == "[gw0] wpgen t::x: compiling the mariner simulator (once per machine, ~10 s)"
        assert not shown(event("search", 10, 100, elapsed=0.5))      # the search itself: quiet start as before


def test_a_progress_line_names_the_phase_counts_and_failures():
    line = TestProgress("t::x", "shrinking", 4, 30, 2, 12.4, "from search case #7, 112.3 m", "gw1").line()
    assert line == "[gw1] wpgen t::x: shrinking 4/30 simulations (from search case #7, 112.3 m), 2 failures so far, 12 s"
    assert TestProgress.from_dict(TestProgress("t", "search", 1, None, 1, 0.0).to_dict()).line() == \
        "wpgen t: search 1 evaluations, 1 failure so far, 0 s"
    with pytest.raises(ValueError, match="unknown phase 'thinking'"):
        TestProgress("t", "thinking", 0, 1, 0, 0.0)


def test_checking_reports_each_case_with_the_failures_so_far():
    seen = []

    def oracle(c):
        assert c != 0, "division by zero"

    failures = check_cases(oracle, [1, 0, 2, 0], on_checked=lambda i, n: seen.append((i, n)))
    assert len(failures) == 2 and seen == [(1, 0), (2, 1), (3, 1), (4, 2)]


def test_offsets_are_north_east_and_depth_with_numbered_waypoints():
    plan = vessels.get("remus100").default_waypoints
    moved = plan.with_points(3, (10.0, 940.0, 130.0))
    (offset,) = waypoint_offsets(plan, moved)
    assert offset == WaypointOffset(number=4, north=10.0, east=-10.0, depth=30.0)
    assert offset.describe() == "WP4 moved 33.2 m: Δnorth +10.0 m, Δeast -10.0 m, Δdepth +30.0 m"
    assert waypoint_offsets(plan, plan) == ()
    with pytest.raises(ValueError, match="cannot be compared"):
        waypoint_offsets(plan, vessels.get("mariner").default_waypoints)


def test_a_trajectory_repr_is_one_short_line():
    traj = vessels.get("mariner").simulate(t_final=20.0)
    assert repr(traj) == ("<Trajectory mariner: 401 samples over 20.0 s, 0 waypoint switches, "
                          "did not reach every waypoint>")
