"""The pytest plugin, end to end through pytest's own ``pytester``.

Each test writes a small user project (oracle tests on the Mariner, tiny budgets)
and runs pytest on it, as a user would.
"""

from __future__ import annotations

import json
import os
import textwrap

import pytest

from pytest_wpgen.evidence.recording import test_file_stem

PASSING = """
import pytest_wpgen as wpgen

@wpgen.search(vessel="mariner", budget=20, seed=1)
def test_every_waypoint_is_reached(case):
    assert case.trajectory.reached_all, case.describe()
"""

FAILING = """
import pytest_wpgen as wpgen

@wpgen.search(vessel="mariner", budget=20, seed=1, max_cases=3)
def test_cross_track_error_is_small(case):
    assert abs(case.trajectory.cross_track).max() < 50.0, case.describe()
"""


def _run(pytester, *args, record=False):
    """Run pytest on the project; recordings only where a test is about them (they cost time)."""
    extra = () if record else ("--wpgen-record=none",)
    return pytester.runpytest("-p", "no:cacheprovider", *extra, *args)


def test_a_passing_oracle_passes_and_reports_statistics(pytester):
    pytester.makepyfile(PASSING)
    result = _run(pytester, "--wpgen-show-statistics")
    result.assert_outcomes(passed=1)
    result.stdout.fnmatch_lines([
        "*wpgen statistics*",
        "*test_every_waypoint_is_reached:",
        "*20 evaluations (mariner, comb, seed 1)*",
        "*front of * cases, hypervolume *",
        "*0 of * checked cases failed; 0 replayed",
    ])


def test_a_failing_oracle_names_the_closest_case_as_a_literal(pytester):
    pytester.makepyfile(FAILING)
    result = _run(pytester, record=True)
    result.assert_outcomes(failed=1)
    stem = test_file_stem("test_a_failing_oracle_names_the_closest_case_as_a_literal.py::"
                          "test_cross_track_error_is_small")
    assert stem.startswith("test_a_failing_oracle_names_the_closest_case_as_a_literal.py") and len(stem) == 71
    result.stdout.fnmatch_lines([
        "wpgen: * of * checked cases failed (vessel mariner, strategy comb, budget 20, seed 1).",
        "Closest failing case: search case #*, fit_distWPs = * m (waypoints numbered from 1, WP1 = the start*",
        "  waypoints = Waypoints([[]*",
        f"Recording: .wpgen/recordings/{stem}__wp*.rrd (search case #*)",   # relative to the rootdir
        f"Open it with: rerun .wpgen/recordings/{stem}__wp*.rrd",
        "Failing cases are stored and replayed first: pytest *::test_cross_track_error_is_small",
        "The oracle's failure on that case:",
        "*AssertionError*",
    ])


@pytest.mark.parametrize("on_ci", [False, True], ids=["terminal", "on-ci"])
def test_the_failure_report_comes_first_without_numpy_reprs(pytester, monkeypatch, on_ci):
    # the finding: ~10 wrapped lines of pytest's introspection of Trajectory(...) and its arrays first;
    # on CI ($CI set) pytest's short summary prints the whole crash message, which had them too
    for name in ("CI", "BUILD_NUMBER"):
        monkeypatch.delenv(name, raising=False)
    if on_ci:
        monkeypatch.setenv("CI", "true")
    pytester.makepyfile(FAILING)
    result = _run(pytester)
    result.assert_outcomes(failed=1)
    out = result.stdout.str()
    section = out[out.index("_ test_cross_track_error_is_small _"):out.index("short test summary info")]
    first_lines = section.splitlines()[1:3]
    assert first_lines[0].startswith("wpgen: ") and "checked cases failed" in first_lines[0], first_lines
    assert section.index("The oracle's failure on that case:") < section.index("AssertionError")
    assert "array(" not in out and "Trajectory(vessel=" not in out
    assert "introspection of numpy arrays left out" in out
    assert "<Trajectory mariner: " in out                  # the short repr pytest may still print
    assert section.count("checked cases failed") == 1      # not repeated as exception notes
    # the traceback starts in the user's function: the wrapper that runs the search is hidden
    assert "searching_test" not in section and "run_marked_test" not in section and "check_case" not in section


def test_the_failing_case_is_recorded_as_a_readable_rrd(pytester):
    from rerun.chunk import RrdReader

    pytester.makepyfile(FAILING)
    _run(pytester, record=True).assert_outcomes(failed=1)
    recordings = sorted((pytester.path / ".wpgen" / "recordings").glob("*.rrd"))
    assert recordings, "no recording written"
    reader = RrdReader(str(recordings[0]))
    assert reader.recordings()[0].application_id == "pytest_wpgen"
    schema = str(reader.store().schema())
    for entity in ("/world/waypoints", "/world/plan", "/attitude/yaw", "/tracking/cross_track", "/summary"):
        assert entity in schema


def test_failing_cases_are_replayed_first_on_the_next_run(pytester):
    pytester.makepyfile(FAILING)
    _run(pytester).assert_outcomes(failed=1)
    stored = list((pytester.path / ".wpgen" / "examples").glob("*/*.json"))
    assert len({path.parent for path in stored}) == 1                  # one folder: the test's
    examples = [json.loads(path.read_text()) for path in stored]
    assert examples and all(json.loads(path.with_suffix(".history").read_text())["passes"] == 0 for path in stored)

    again = _run(pytester, "--wpgen-show-statistics")
    again.assert_outcomes(failed=1)
    again.stdout.fnmatch_lines(["Closest failing case: replayed example 1, fit_distWPs = * m*", f"*{len(examples)} replayed"])


def test_a_fixed_case_is_forgotten_after_three_passing_runs(pytester):
    pytester.makepyfile(FAILING)
    _run(pytester).assert_outcomes(failed=1)
    pytester.makepyfile(FAILING.replace("< 50.0", "< 1e9"))
    for _ in range(3):
        _run(pytester).assert_outcomes(passed=1)
    assert not list((pytester.path / ".wpgen" / "examples").rglob("*.json"))


def test_a_corrupted_example_file_is_reported_and_skipped(pytester):
    pytester.makepyfile(FAILING)
    _run(pytester).assert_outcomes(failed=1)
    for stored in (pytester.path / ".wpgen" / "examples").glob("*/*.json"):
        stored.write_text("{ not json")
    result = _run(pytester)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*wpgen problems*", "*skipped corrupted example file*"])


def test_an_error_inside_the_oracle_counts_as_a_failure_of_that_case(pytester):
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=20, seed=2, cases="all")
        def test_oracle_with_a_bug(case):
            if case.dist > 0:
                raise KeyError("monitor state")
    """)
    result = _run(pytester)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*wpgen: * of * checked cases failed*", "*KeyError*monitor state*"])


def test_every_test_of_one_configuration_shares_one_search(pytester):
    pytester.makepyfile("""
        import pytest_wpgen as wpgen
        from pytest_wpgen.engine import runner

        calls = []
        original = runner.run_search

        @wpgen.search(vessel="mariner", budget=20, seed=3)
        def test_a(case):
            pass

        @wpgen.search(vessel="mariner", budget=20, seed=3, cases="all")
        def test_b(case):
            pass
    """)
    result = _run(pytester, "--wpgen-show-statistics")
    result.assert_outcomes(passed=2)
    # both report the same (shared) search wall time
    lines = [line for line in result.outlines if line.startswith("  - ") and "evaluations" in line]
    assert len(lines) == 2 and lines[0] == lines[1]


def test_a_shared_search_classifies_every_case_once_a_test_selects_from_all(pytester):
    # the front test runs first: its search classifies only the front; the second test of the
    # same search reads every case, so the rest are classified before it runs
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        LEGS = {"stable", "unstable", "missing"}

        @wpgen.search(vessel="mariner", budget=20, seed=3)
        def test_front(case):
            assert case.leg_classes and set(case.leg_classes) <= LEGS

        @wpgen.search(vessel="mariner", budget=20, seed=3, cases="all")
        def test_every_case(case):
            assert case.leg_classes and set(case.leg_classes) <= LEGS, case.describe()
    """)
    result = _run(pytester, "--wpgen-show-statistics")
    result.assert_outcomes(passed=2)
    lines = [line for line in result.outlines if line.startswith("  - ") and "evaluations" in line]
    assert len(lines) == 2 and lines[0] == lines[1]          # one search


def test_command_line_budget_overrides_the_marker(pytester):
    pytester.makepyfile(PASSING)
    result = _run(pytester, "--wpgen-budget=12", "--wpgen-show-statistics")
    result.assert_outcomes(passed=1)
    result.stdout.fnmatch_lines(["*12 evaluations*"])


def test_options_are_also_ini_settings(pytester):
    pytester.makepyfile(PASSING)
    pytester.makeini("[pytest]\nwpgen_show_statistics = true\nwpgen_record = none\n")
    result = _run(pytester)
    result.assert_outcomes(passed=1)
    result.stdout.fnmatch_lines(["*wpgen statistics*"])


@pytest.mark.parametrize("option, message", [
    ("--wpgen-budget=0", "--wpgen-budget must be >= 1; got 0"),
    ("--wpgen-budget=many", "--wpgen-budget must be an integer; got 'many'"),
    ("--wpgen-record=sometimes", "--wpgen-record must be one of closest, failures, all, none; got 'sometimes'"),
    ("--wpgen-strategy=greedy", "--wpgen-strategy must be one of seed, comb, rnd, random; got 'greedy'"),
    ("--wpgen-workers=-2", "--wpgen-workers must be >= 1; got -2"),
    ("--wpgen-compare-fail=hv5", "*--wpgen-compare-fail: cannot read the gate 'hv5'*"),
    ("--wpgen-compare=nothing-saved", "*no saved wpgen statistics named 'nothing-saved'*"),
])
def test_bad_option_values_are_usage_errors(pytester, option, message):
    pytester.makepyfile(PASSING)
    result = _run(pytester, option)
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines([f"*{message}*"])


@pytest.mark.parametrize("value, message", [
    ("lots", "ini setting wpgen_budget must be an integer; got 'lots'"),
    ("0", "ini setting wpgen_budget must be >= 1; got 0"),
])
def test_a_bad_ini_value_names_the_ini_key_not_the_flag(pytester, value, message):
    pytester.makepyfile(PASSING)
    pytester.makeini(f"[pytest]\nwpgen_budget = {value}\n")
    result = _run(pytester)
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines([f"*{message}*"])
    assert "--wpgen-budget" not in result.stderr.str()


UNWRITABLE = "/proc/1/nope"          # not writable even for root


@pytest.mark.parametrize("args", [(), ("--collect-only",), ("--help",)], ids=["run", "collect-only", "help"])
def test_a_session_without_marked_tests_never_checks_the_folders(pytester, args):
    # the finding: in a read-only project every pytest, even --collect-only and --help, failed
    # with "--wpgen-record-dir: cannot write to ...", checked in pytest_configure
    pytester.makepyfile("def test_ok():\n    assert 1\n")
    pytester.makeini(f"[pytest]\nwpgen_record_dir = {UNWRITABLE}\nwpgen_db = {UNWRITABLE}\n")
    result = pytester.runpytest("-p", "no:cacheprovider", *args)
    assert result.ret == pytest.ExitCode.OK, result.stdout.str() + result.stderr.str()
    assert "cannot write" not in result.stdout.str() + result.stderr.str()


@pytest.mark.parametrize("option", ["--wpgen-record-dir", "--wpgen-db"])
def test_a_marked_test_that_cannot_store_its_failures_fails_before_its_search(pytester, option):
    pytester.makepyfile(PASSING)
    result = pytester.runpytest("-p", "no:cacheprovider", f"{option}={UNWRITABLE}")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines([f"*wpgen {option}: cannot write to '{UNWRITABLE}'*would be lost*"])
    assert "evaluations" not in result.stdout.str()          # no search ran


def test_bad_marker_arguments_name_the_problem(pytester):
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="titanic")
        def test_x(case):
            pass
    """)
    result = _run(pytester)
    result.stdout.fnmatch_lines(["*unknown vessel 'titanic'; known vessels: mariner, remus100, npsauv*"])
    assert result.ret == pytest.ExitCode.INTERRUPTED


def test_the_case_fixture_needs_the_marker(pytester):
    pytester.makepyfile("""
        def test_x(case):
            pass
    """)
    result = _run(pytester)
    result.stdout.fnmatch_lines(["*only available in tests decorated with @wpgen.search*"])


def test_vessel_fixtures_and_a_custom_navigation(pytester):
    pytester.makeconftest("""
        import pytest
        from pytest_wpgen.vessels.mariner import MarinerNavigation

        @pytest.fixture
        def wpgen_navigation():
            return MarinerNavigation(delta_h=900.0)
    """)
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        def test_fixture_uses_the_navigation(mariner):
            assert mariner.navigation.delta_h == 900.0

        @wpgen.search(vessel="mariner", budget=12, seed=1)
        def test_cases_use_the_navigation(case):
            assert case.vessel.navigation.delta_h == 900.0
    """)
    _run(pytester).assert_outcomes(passed=2)


def test_save_and_compare_gate_a_worsened_navigation(pytester):
    oracle = """
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=20, seed=1)
        def test_tracking(case):
            assert abs(case.trajectory.cross_track).max() < 420.0
    """
    pytester.makepyfile(oracle)
    saved = _run(pytester, "--wpgen-save=baseline", "--wpgen-db=none")
    saved.assert_outcomes(passed=1)
    assert (pytester.path / ".wpgen" / "stats" / "baseline.json").exists()

    same = _run(pytester, "--wpgen-compare=baseline", "--wpgen-compare-fail=hv:5%,failures:0", "--wpgen-db=none")
    same.assert_outcomes(passed=1)
    assert same.ret == pytest.ExitCode.OK
    same.stdout.fnmatch_lines(["*wpgen comparison with 'baseline'*", "*test_tracking*+0.0%*"])

    # a sluggish course autopilot (closed-loop bandwidth 0.01 rad/s instead of MSS's 0.05)
    pytester.makeconftest("""
        import pytest
        from pytest_wpgen.vessels.mariner import MarinerNavigation

        @pytest.fixture
        def wpgen_navigation():
            return MarinerNavigation(wn=0.01)
    """)
    worse = _run(pytester, "--wpgen-compare=baseline", "--wpgen-compare-fail=failures:0", "--wpgen-db=none")
    assert worse.ret == pytest.ExitCode.TESTS_FAILED
    worse.stdout.fnmatch_lines(["*GATE FAILED: failing cases 0 -> *", "*navigation got worse than 'baseline'*"])


def test_runs_under_xdist(pytester):
    pytester.makepyfile(PASSING + FAILING.replace("import pytest_wpgen as wpgen", "")
                        + SLOW_ORACLE.replace("import pytest_wpgen as wpgen", ""))
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "-n", "2", "--wpgen-show-statistics",
                                           "--wpgen-record=none", "--wpgen-no-shrink")
    result.assert_outcomes(passed=1, failed=2)
    # the controller shows the workers' progress, and the report comes first there too
    result.stdout.fnmatch_lines(["[[]gw?[]] wpgen *::test_slow_oracle: checking 3/3 cases, * so far, * s"])
    out = result.stdout.str()
    section = out[out.index("_ test_cross_track_error_is_small _"):]
    assert section.splitlines()[2].startswith("wpgen: ")      # after xdist's "[gw1] linux -- Python ..."
    assert section.index("The oracle's failure on that case:") < section.index("AssertionError")
    result.stdout.fnmatch_lines(["*wpgen statistics*", "*test_cross_track_error_is_small:*"])


def test_the_failing_case_is_shrunk_toward_the_plan(pytester):
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=20, seed=1, cases="all")
        def test_plan_is_not_modified_much(case):
            assert case.dist < 150.0, case.describe()
    """)
    result = _run(pytester, "--wpgen-shrink-budget=12")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines([
        "Minimal failing change: search case #* shrunk from fit_distWPs = * m to * m "
        "(waypoints numbered from 1, WP1 = the start*",
        "    WP* moved * m: Δnorth [+-]* m, Δeast [+-]* m",
        "*minimal failing change of search case #*, shrunk from fit_distWPs = * m to * m, seed 1",
    ])
    skipped = _run(pytester, "--wpgen-no-shrink", "--wpgen-db=none")
    skipped.assert_outcomes(failed=1)
    assert "Minimal failing change" not in skipped.stdout.str()
    skipped.stdout.fnmatch_lines(["Not shrunk (--wpgen-no-shrink or --wpgen-shrink-budget=0)."])


def test_a_case_that_cannot_be_shrunk_says_so(pytester):
    # the finding: "shrunk from 112.3 m" to 112.3 m; a failure only the search's own cases show
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=20, seed=1, cases="all", max_cases=4)
        def test_only_search_cases_fail(case):
            assert case.dist == 0.0 or case.shrunk_from is not None
    """)
    result = _run(pytester, "--wpgen-shrink-budget=4", "--wpgen-db=none", record=True)
    result.assert_outcomes(failed=1)
    assert len(list((pytester.path / ".wpgen" / "recordings").glob("*.rrd"))) == 1, "no second file"
    result.stdout.fnmatch_lines([
        "Closest failing case: search case #*, fit_distWPs = * m (waypoints numbered from 1*",
        "    WP* moved * m: Δnorth * m, Δeast * m",
        "Could not shrink search case #* (fit_distWPs = * m): no waypoint moved toward the plan with the oracle "
        "still failing the same way (* simulations).",
    ])
    assert "shrunk from" not in result.stdout.str()


def test_by_default_the_closest_failure_and_its_shrunk_version_are_recorded_replacing_the_last_run(pytester):
    # the finding: 82 files for one test, piling up across runs
    pytester.makepyfile(test_volume="""
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=20, seed=1, cases="all")
        def test_plan_is_not_modified_much(case):
            assert case.dist < 150.0
    """)
    folder = pytester.path / ".wpgen" / "recordings"
    stem = test_file_stem("test_volume.py::test_plan_is_not_modified_much")
    other = folder / f"{stem}_and_more__case1.rrd"          # another test whose stem starts alike
    folder.mkdir(parents=True)
    other.write_bytes(b"")
    result = _run(pytester, "--wpgen-shrink-budget=6", "--wpgen-db=none", record=True)
    result.assert_outcomes(failed=1)
    written = sorted(p.name for p in folder.glob(f"{stem}__*.rrd"))
    assert len(written) == 2, written
    out = result.stdout.str()
    case_file = next(name for name in written if f"{name} (search case #" in out)
    shrunk_file = next(name for name in written if name != case_file)
    result.stdout.fnmatch_lines([
        "Recordings:",
        f"    .wpgen/recordings/{case_file} (search case #*)",
        f"    .wpgen/recordings/{shrunk_file} (minimal failing change of search case #*)",
        f"Open one with: rerun .wpgen/recordings/*.rrd",
    ])
    stale = folder / f"{stem}__case999.rrd"
    stale.write_bytes(b"")
    again = _run(pytester, "--wpgen-shrink-budget=6", "--wpgen-db=none", record=True)
    again.assert_outcomes(failed=1)
    assert sorted(p.name for p in folder.glob(f"{stem}__*.rrd")) == written      # replaced, not piled up
    assert other.exists()

    everything = _run(pytester, "--wpgen-no-shrink", "--wpgen-db=none", "--wpgen-record=failures")
    everything.assert_outcomes(failed=1)
    failing = sorted(folder.glob(f"{stem}__*.rrd"))
    assert len(failing) > 2 and "minimal failing change" not in everything.stdout.str()


def test_inner_process_pools_never_oversubscribe_the_cores(monkeypatch):
    from pytest_wpgen.plugin.hooks import _inner_workers

    monkeypatch.setattr("pytest_wpgen.engine.workers.available_cores", lambda: 8)
    monkeypatch.delenv("PYTEST_XDIST_WORKER_COUNT", raising=False)
    assert (_inner_workers("auto"), _inner_workers(3), _inner_workers(16)) == (8, 3, 8)
    monkeypatch.setenv("PYTEST_XDIST_WORKER_COUNT", "4")
    assert (_inner_workers("auto"), _inner_workers(1), _inner_workers(6)) == (2, 1, 2)


def test_auto_workers_are_the_cores_this_process_may_use_as_everywhere_else(monkeypatch):
    """One reading of "auto" for the plugin, run_search and the CLI: the affinity mask, not the machine."""
    import os

    from pytest_wpgen.engine.workers import available_cores
    from pytest_wpgen.plugin.hooks import _inner_workers

    if not hasattr(os, "sched_getaffinity"):
        pytest.skip("no affinity masks on this platform")
    monkeypatch.setattr("os.cpu_count", lambda: 64)
    monkeypatch.setattr("os.sched_getaffinity", lambda pid: {0, 1})
    monkeypatch.delenv("PYTEST_XDIST_WORKER_COUNT", raising=False)
    assert available_cores() == 2 == _inner_workers("auto")


def test_progress_on_a_terminal_redraws_one_line():
    from types import SimpleNamespace

    from pytest_wpgen.testing.progress import TestProgress
    from pytest_wpgen.plugin.terminal import ProgressWriter

    lines = []
    reporter = SimpleNamespace(isatty=True, write_line=lines.append,
                               rewrite=lambda line, erase=False: lines.append(("rewrite", line)))
    plugins = {"terminalreporter": reporter}
    config = SimpleNamespace(pluginmanager=SimpleNamespace(get_plugin=plugins.get))
    writer = ProgressWriter(config)
    writer(TestProgress("t::a", "search", 50, 100, 0, 10.0, "front 4, best unstable 13.1"))
    writer(TestProgress("t::a", "checking", 2, 8, 1, 11.0))
    writer.close()
    assert lines == ["", ("rewrite", "wpgen t::a: search 50/100 evaluations (front 4, best unstable 13.1), "
                                     "0 failures so far, 10 s"),
                     ("rewrite", "wpgen t::a: checking 2/8 cases, 1 failure so far, 11 s"), ""]

    quiet = ProgressWriter(SimpleNamespace(pluginmanager=SimpleNamespace(get_plugin=lambda name: None)))
    quiet(TestProgress("t::a", "search", 50, 100, 0, 10.0))          # no terminal: nothing, no error


SLOW_ORACLE = """
import time
import pytest_wpgen as wpgen

@wpgen.search(vessel="mariner", budget=20, seed=1, max_cases=3)
def test_slow_oracle(case):
    time.sleep(0.8)
    assert case.dist == 0.0
"""


def test_progress_in_a_pipe_is_plain_lines_for_every_phase(pytester):
    # the finding: nothing when the output is piped (CI logs), nothing while checking, shrinking, recording
    pytester.makepyfile(SLOW_ORACLE)
    result = _run(pytester, "--wpgen-shrink-budget=3", "--wpgen-db=none", record=True)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines([
        "wpgen *::test_slow_oracle: checking 3/3 cases, * failure* so far, * s",
        "wpgen *::test_slow_oracle: shrinking */3 simulations (from search case #*, * m), * failure* so far, * s",
        "wpgen *::test_slow_oracle: recording */* recordings*",
    ])
    assert "\r" not in result.stdout.str()

    quiet = _run(pytester, "--wpgen-no-shrink", "--wpgen-db=none", "--wpgen-no-progress")
    quiet.assert_outcomes(failed=1)
    assert "wpgen test_progress_in_a_pipe" not in quiet.stdout.str()


# ---- issue 23: a report that leads to the failure ---------------------------------------------------
CROSS_TRACK = """
import pytest_wpgen as wpgen
from pytest_wpgen.oracles import bounded_cross_track


@wpgen.search(vessel="mariner", budget=20, seed=1, max_cases=2)
def test_ship_settles(case):
    bounded_cross_track(case, limit=120.0).check()
"""


def test_a_failing_ready_made_oracle_opens_its_recording_where_it_failed(pytester):
    import re

    from rerun.chunk import RrdReader

    pytester.makepyfile(test_where=CROSS_TRACK)
    result = _run(pytester, "--wpgen-no-shrink", "--wpgen-db=none", record=True)
    result.assert_outcomes(failed=1)
    out = result.stdout.str()
    found = re.search(r"\|y_e\| = ([\d.]+) m > 120.0 m on leg (\d) at t = ([\d.]+) s", out)
    assert found, out
    leg, time = found.group(2), found.group(3)
    stem = test_file_stem("test_where.py::test_ship_settles")
    result.stdout.fnmatch_lines([
        f"Recording: .wpgen/recordings/{stem}__wp*.rrd (search case #*; opens on leg {leg} at t = {time} s, "
        "where the oracle failed)",
        f"Open it with: rerun .wpgen/recordings/{stem}__wp*.rrd",
    ])
    # the finding: 16 digits per coordinate; and the plugin's own Verdict.check() frame in every traceback
    literal = re.search(r"  waypoints = Waypoints\((.*)\)", out).group(1)
    assert all(len(number.split(".")[1]) <= 3 for number in re.findall(r"-?\d+\.\d+", literal)), literal
    assert "builtin.py" not in out and "def check(self)" not in out
    (path,) = (pytester.path / ".wpgen" / "recordings").glob(f"{stem}__wp*.rrd")
    reader = RrdReader(str(path))
    schema = str(reader.store().schema())
    assert "/tracking/oracle_failed" in schema and "/tracking/limit_upper" in schema


def test_a_plain_assert_keeps_the_recording_on_the_first_unstable_or_missing_leg(pytester):
    pytester.makepyfile(FAILING)
    result = _run(pytester, "--wpgen-no-shrink", "--wpgen-db=none", record=True)
    result.assert_outcomes(failed=1)
    assert "where the oracle failed" not in result.stdout.str()
    (path,) = (pytester.path / ".wpgen" / "recordings").glob("*.rrd")
    from rerun.chunk import RrdReader

    assert "oracle_failed" not in str(RrdReader(str(path)).store().schema())


def test_a_recording_keeps_its_name_when_its_case_is_replayed_in_the_next_run(pytester):
    # the finding: case146-shrunk.rrd became replay2.rrd, so the first report's paths were gone
    import re

    pytester.makepyfile(test_where=CROSS_TRACK)
    first = _run(pytester, "--wpgen-shrink-budget=4", record=True)
    first.assert_outcomes(failed=1)
    again = _run(pytester, "--wpgen-shrink-budget=4", record=True)
    again.assert_outcomes(failed=1)
    assert "replayed example" in again.stdout.str()
    named = [set(re.findall(r"\.wpgen/recordings/(\S+\.rrd)", run.stdout.str())) for run in (first, again)]
    assert named[0] and named[0] <= named[1], named
    for name in named[0]:
        assert (pytester.path / ".wpgen" / "recordings" / name).exists()


# ---- one process pool per session ----------------------------------------------------------------
THREE_SEARCHES = """
import pytest_wpgen as wpgen

@wpgen.search(vessel="mariner", budget=20, seed=1, max_cases=1)
def test_one(case):
    pass

@wpgen.search(vessel="mariner", budget=20, seed=2, max_cases=1)
def test_two(case):
    pass

@wpgen.search(vessel="remus100", budget=20, seed=1, max_cases=1)
def test_three(case):
    pass
"""


def _counting_pools(monkeypatch):
    """Started pools' worker counts and closed pools, counted (in-process runs only)."""
    from pytest_wpgen.engine import evaluate
    from pytest_wpgen.engine.workers import available_cores

    if available_cores() < 2:
        pytest.skip("a process pool needs two cores here (--wpgen-workers is capped by the cores)")
    started, closed = [], []

    class CountingPool(evaluate.ProcessEvaluator):
        def __init__(self, workers):
            started.append(workers)
            super().__init__(workers)

        def close(self):
            closed.append(self.n_workers)
            super().close()

    monkeypatch.setattr(evaluate, "ProcessEvaluator", CountingPool)
    monkeypatch.delenv("PYTEST_XDIST_WORKER_COUNT", raising=False)     # else the xdist share caps it at 1
    return started, closed


def test_the_searches_of_a_session_share_one_process_pool(pytester, monkeypatch):
    # the finding (issue 24): every search started its own pool, paying its start each time
    started, closed = _counting_pools(monkeypatch)
    pytester.makepyfile(THREE_SEARCHES)
    _run(pytester, "--wpgen-workers=2", "--wpgen-db=none").assert_outcomes(passed=3)
    assert started == [2] and closed == [2]          # one pool, ended with the session


def _recording_submissions(monkeypatch) -> list[tuple[str, str, int]]:
    """(test running, vessel, seed) of every search handed to the session's scheduler (in-process runs)."""
    from pytest_wpgen.engine import scheduler

    submitted = []
    submit = scheduler.SearchScheduler.submit

    def recording(self, request):
        running = os.environ.get("PYTEST_CURRENT_TEST", "").split(" ")[0].rpartition("::")[2]
        submitted.append((running, request.vessel.name, request.seed))
        return submit(self, request)

    monkeypatch.setattr(scheduler.SearchScheduler, "submit", recording)
    return submitted


def test_the_later_searches_of_a_session_start_with_the_first(pytester, monkeypatch):
    # the finding (issue 24): a session's searches ran one after the other although independent,
    # each on half a population per worker
    _counting_pools(monkeypatch)
    submitted = _recording_submissions(monkeypatch)
    pytester.makepyfile(THREE_SEARCHES + """
import pytest

@pytest.mark.skip(reason="not today")
@wpgen.search(vessel="npsauv", budget=20, seed=1, max_cases=1)
def test_skipped(case):
    pass
""")
    _run(pytester, "--wpgen-workers=2", "--wpgen-db=none").assert_outcomes(passed=3, skipped=1)
    # all three when the first ran; never the skipped test's
    assert submitted == [("test_one", "mariner", 1), ("test_one", "mariner", 2), ("test_one", "remus100", 1)]


def test_a_test_with_its_own_navigation_is_not_anticipated_with_another(pytester, monkeypatch):
    # a later test is anticipated only under the same wpgen_navigation definition as the running one
    _counting_pools(monkeypatch)
    submitted = _recording_submissions(monkeypatch)
    same = '''
import pytest_wpgen as wpgen

@wpgen.search(vessel="mariner", budget=20, seed=2, max_cases=1)
def test_{name}(case):
    pass
'''
    pytester.makepyfile(test_a=same.format(name="a"), test_c=same.format(name="c").replace("seed=2", "seed=3"))
    sub = pytester.mkpydir("sub")
    (sub / "conftest.py").write_text(textwrap.dedent('''
        import pytest

        @pytest.fixture
        def wpgen_navigation():
            return {"mariner": {"delta_h": 800.0}}
    '''))
    (sub / "test_b.py").write_text(same.format(name="b"))
    processes = _run(pytester, "--wpgen-workers=2", "--wpgen-db=none", "--wpgen-save=procs", "-p", "no:randomly")
    processes.assert_outcomes(passed=3)
    # test_b (sub/, its own navigation) was submitted when it ran, not guessed from test_a's
    assert ("test_b", "mariner", 2) in submitted and ("test_a", "mariner", 3) in submitted, submitted
    serial = _run(pytester, "--wpgen-db=none", "--wpgen-save=serial", "-p", "no:randomly")
    serial.assert_outcomes(passed=3)
    stats = pytester.path / ".wpgen" / "stats"
    one, two = (json.loads((stats / f"{name}.json").read_text())["tests"] for name in ("serial", "procs"))
    def without_wall_time(tests):
        return {test: {k: v for k, v in row.items() if k != "wall_time"} for test, row in tests.items()}

    assert without_wall_time(one) == without_wall_time(two)
    a, b = (next(row for test, row in one.items() if test.endswith(f"test_{n}")) for n in "ab")
    assert a["hypervolume"] != b["hypervolume"]          # the navigation matters: a guess would have shown


def test_a_serial_session_starts_no_pool(pytester, monkeypatch):
    started, closed = _counting_pools(monkeypatch)
    pytester.makepyfile(THREE_SEARCHES)
    _run(pytester, "--wpgen-db=none", "--wpgen-workers=1").assert_outcomes(passed=3)
    assert started == [] and closed == []


def test_the_default_takes_the_cores_of_the_session(pytester, monkeypatch):
    # issue 24: the default was serial, leaving every core but one idle
    from pytest_wpgen.engine.workers import available_cores

    started, closed = _counting_pools(monkeypatch)
    pytester.makepyfile(THREE_SEARCHES)
    _run(pytester, "--wpgen-db=none").assert_outcomes(passed=3)
    assert started == [available_cores()] and closed == started
    monkeypatch.setenv("PYTEST_XDIST_WORKER_COUNT", str(available_cores()))     # one core per xdist worker
    _run(pytester, "--wpgen-db=none").assert_outcomes(passed=3)
    assert started == [available_cores()]                                      # serial: no second pool



def test_auto_takes_the_cores_of_the_session(pytester, monkeypatch):
    from pytest_wpgen.engine.workers import available_cores

    started, _ = _counting_pools(monkeypatch)
    pytester.makepyfile(THREE_SEARCHES)
    _run(pytester, "--wpgen-db=none", "--wpgen-workers=auto").assert_outcomes(passed=3)
    assert started == [available_cores()]
    monkeypatch.setenv("PYTEST_XDIST_WORKER_COUNT", str(available_cores()))     # one core per xdist worker
    _run(pytester, "--wpgen-db=none", "--wpgen-workers=auto").assert_outcomes(passed=3)
    assert started == [available_cores()]                                      # serial: no second pool
