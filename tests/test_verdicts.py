"""Verdicts a CI can trust (issue 11): no silent pass, no lost failure, no hang.

Each test is a user project run through ``pytester`` (tiny budgets on the Mariner,
the cheapest vessel per evaluation); each pins one defect found by a hostile user.
"""

from __future__ import annotations

import json
import math
import re
import sys
import time
import xml.etree.ElementTree as ET

import pytest

#: Fails on every case (a cross-track bound no Mariner run meets); three cases checked.
FAILING = """
import pytest_wpgen as wpgen

@wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=3)
def test_tracking(case):
    assert abs(case.trajectory.cross_track).max() < 1.0, "cross-track error above 1 m"
"""


def _run(pytester, *args):
    return pytester.runpytest("-p", "no:cacheprovider", "--wpgen-record=none", *args)


def _example_files(pytester) -> list:
    return sorted((pytester.path / ".wpgen" / "examples").glob("*/*.json"))


def _examples(pytester) -> list[dict]:
    return [json.loads(f.read_text()) for f in _example_files(pytester)]


# ---- silent wrong verdicts ----------------------------------------------------------------
def test_an_async_test_is_never_a_silent_pass(pytester):
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=10, seed=1, max_cases=1)
        async def test_async_oracle(case):
            assert False
    """)
    result = _run(pytester)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*async def*not supported*"])


def test_a_skipped_case_does_not_hide_the_failures_of_the_others(pytester):
    pytester.makepyfile("""
        import pytest
        import pytest_wpgen as wpgen

        calls = []

        @wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=3)
        def test_tracking(case):
            calls.append(case)
            if len(calls) == 1:
                pytest.skip("not judged on this case")
            assert False, "always fails"
    """)
    result = _run(pytester, "--wpgen-no-shrink", "--wpgen-show-statistics")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*wpgen: 2 of 3 checked cases failed, 1 skipped*", "*2 of 3 checked cases failed*"])
    assert len(_examples(pytester)) == 2


def test_a_test_skipped_on_every_case_is_skipped(pytester):
    pytester.makepyfile("""
        import pytest
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=2)
        def test_tracking(case):
            pytest.skip("no oracle for this vessel yet")
    """)
    result = _run(pytester, "-rs")
    result.assert_outcomes(skipped=1)
    result.stdout.fnmatch_lines(["*no oracle for this vessel yet*"])


def test_stacked_markers_run_one_search_each(pytester):
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=1)
        @wpgen.search(vessel="remus100", budget=10, seed=1, cases="all", max_cases=1)
        def test_both(case):
            print("checked", case.vessel.name)
    """)
    result = _run(pytester, "-v", "-s")
    result.assert_outcomes(passed=2)
    # one item per marker, its id naming the vessel, each checked on its own vessel's cases
    # (progress lines may come between an item's name and its output on a loaded machine)
    out = result.stdout.str()
    assert "::test_both[remus100]" in out and "::test_both[mariner]" in out
    assert out.count("checked mariner") == 1 and out.count("checked remus100") == 1


def test_tests_whose_ids_sanitise_alike_keep_separate_examples(pytester):
    pytester.makepyfile("""
        import pytest
        import pytest_wpgen as wpgen

        @pytest.mark.parametrize("label", ["a b", "a_b"])
        @wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=2)
        def test_labelled(case, label):
            assert label != "a b"
    """)
    _run(pytester, "--wpgen-no-shrink").assert_outcomes(passed=1, failed=1)
    again = _run(pytester, "--wpgen-no-shrink", "--wpgen-show-statistics")
    again.assert_outcomes(passed=1, failed=1)
    text = again.stdout.str()
    passing = text[text.index("test_labelled[a_b]:"):]
    assert re.search(r"0 of \d+ checked cases failed; 0 replayed", passing), passing


def test_an_example_file_of_another_test_is_not_replayed(pytester):
    pytester.makepyfile(FAILING)
    _run(pytester, "--wpgen-no-shrink").assert_outcomes(failed=1)
    for path in _example_files(pytester):
        data = json.loads(path.read_text())
        data["test"] = "test_other.py::test_other"
        path.write_text(json.dumps(data))
    again = _run(pytester, "--wpgen-no-shrink", "--wpgen-show-statistics")
    again.stdout.fnmatch_lines(["*belongs to test_other.py::test_other*", "*3 of 3 checked cases failed; 0 replayed"])


def _save_baseline(pytester):
    pytester.makepyfile(FAILING)
    _run(pytester, "--wpgen-save=base", "--wpgen-db=none", "--wpgen-no-shrink").assert_outcomes(failed=1)
    return pytester.path / ".wpgen" / "stats" / "base.json"


@pytest.mark.parametrize("field, value, message", [
    ("hypervolume", math.nan, "hypervolume must be a finite number; got nan"),
    ("failing_cases", "many", "failing_cases must be an integer; got 'many'"),
])
def test_a_bad_baseline_is_a_one_line_usage_error(pytester, field, value, message):
    path = _save_baseline(pytester)
    data = json.loads(path.read_text())
    (entry,) = data["tests"].values()
    entry[field] = value
    path.write_text(json.dumps(data))
    result = _run(pytester, "--wpgen-compare=base", "--wpgen-compare-fail=hv:5%,failures:0", "--wpgen-db=none")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines([f"*--wpgen-compare*{message}*"])
    assert "Traceback" not in result.stderr.str() + result.stdout.str()


@pytest.mark.parametrize("text, message", [
    ("[" * 100_000 + "]" * 100_000, "nested too deeply to be read"),       # the finding: INTERNALERROR (exit 3)
    ('{"version": 1}', "it has no 'tests' object (not a file written by --wpgen-save)"),   # said only 'tests'
])
def test_a_crafted_baseline_is_a_usage_error_never_an_internal_error(pytester, text, message):
    path = _save_baseline(pytester)
    path.write_text(text)
    result = _run(pytester, "--wpgen-compare=base", "--wpgen-db=none")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines([f"*--wpgen-compare*{message}*"])
    assert "INTERNALERROR" not in result.stdout.str() + result.stderr.str()


def test_failing_cases_count_the_checked_cases_only(pytester):
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=3)
        def test_plan_only(case):
            assert case.dist < 1.0, "a waypoint moved"
    """)
    result = _run(pytester, "--wpgen-show-statistics", "--wpgen-save=s", "--wpgen-db=none",
                  "--wpgen-shrink-budget=8")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*Minimal failing change: * shrunk from*"])
    text = result.stdout.str()
    reported = re.search(r"wpgen: (\d+) of (\d+) checked cases failed", text).groups()
    summarised = re.search(r"(\d+) of (\d+) checked cases failed", text).groups()
    assert reported == summarised == ("2", "3")
    (saved,) = json.loads((pytester.path / ".wpgen" / "stats" / "s.json").read_text())["tests"].values()
    assert saved["failing_cases"] == 2


# ---- lost work ------------------------------------------------------------------------------
def test_an_interrupt_keeps_the_failures_found_so_far(pytester):
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        calls = []

        @wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=3)
        def test_tracking(case):
            calls.append(case)
            if len(calls) == 2:
                raise KeyboardInterrupt          # Ctrl-C while the oracle checks the second case
            assert False, "fails"
    """)
    result = pytester.runpytest("-p", "no:cacheprovider", "--wpgen-record=none", "--wpgen-no-shrink",
                                no_reraise_ctrlc=True)
    assert result.ret == pytest.ExitCode.INTERRUPTED
    assert len(_examples(pytester)) == 1


def test_one_malformed_example_does_not_discard_the_others(pytester):
    pytester.makepyfile(FAILING)
    _run(pytester, "--wpgen-no-shrink").assert_outcomes(failed=1)
    files = _example_files(pytester)
    good = len(files)
    data = json.loads(files[0].read_text())
    (files[0].parent / "ill-typed.json").write_text(json.dumps({**data, "waypoints": [[[0.0, 0.0]]]}))
    again = _run(pytester, "--wpgen-no-shrink", "--wpgen-show-statistics")
    again.stdout.fnmatch_lines(["*skipped corrupted example file*ill-typed.json*", f"*{good} replayed"])
    assert [p.name for p in files[0].parent.glob("*.corrupt")] == ["ill-typed.json.corrupt"]
    assert len(_example_files(pytester)) == good


def test_a_stored_example_of_the_wrong_size_says_what_is_wrong(pytester):
    pytester.makepyfile(FAILING)
    _run(pytester, "--wpgen-no-shrink").assert_outcomes(failed=1)
    for path in _example_files(pytester):
        data = json.loads(path.read_text())
        data["waypoints"] = data["waypoints"][:3]
        path.write_text(json.dumps(data))
    again = _run(pytester, "--wpgen-no-shrink")
    again.stdout.fnmatch_lines(["*dropped stored example 1: it has 3 waypoints, the plan has 6*"])
    assert "leg_counts" not in again.stdout.str()


# ---- hangs and usage errors -------------------------------------------------------------------
HANGING = """
import time
import pytest_wpgen as wpgen

calls = []

@wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=3)
def test_hangs(case):
    calls.append(case)
    if len(calls) == 1:
        time.sleep(600)
"""


@pytest.mark.parametrize("how", ["option", "ini"])
def test_a_hanging_case_fails_after_the_case_timeout(pytester, how):
    pytester.makepyfile(HANGING)
    if how == "ini":
        pytester.makeini("[pytest]\nwpgen_case_timeout = 0.5\n")
        args = ()
    else:
        args = ("--wpgen-case-timeout=0.5",)
    result = _run(pytester, "--wpgen-no-shrink", *args)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*wpgen: 1 of 3 checked cases failed*",
                                 "*CaseTimeout: the oracle ran longer than 0.5 s on this case (--wpgen-case-timeout)*"])


def test_pytest_timeout_stops_a_hanging_marked_test(pytester):
    pytest.importorskip("pytest_timeout")
    pytester.makepyfile(HANGING.replace("if len(calls) == 1:", "if True:"))
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "--wpgen-record=none", "--wpgen-no-shrink",
                                           "--timeout=3", "--timeout-method=signal", timeout=120)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*Timeout*"])


SPINNING_WITHOUT_A_LINE = """
import pytest_wpgen as wpgen

def spin():
    while True:
        pass

# every instruction of spin() belongs to no source line, as the jump back of some of CPython's
# loops does: pytest-timeout's alarm lands in a frame whose tb_lineno is None
spin.__code__ = spin.__code__.replace(co_linetable=b"")

@wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=1)
def test_spins(case):
    spin()
"""


def test_a_time_limit_landing_on_an_instruction_without_a_line_is_reported(pytester):
    # the finding: pytest's report computed tb_lineno - 1 on such a frame: INTERNALERROR, the test's report lost
    pytest.importorskip("pytest_timeout")
    pytester.makepyfile(SPINNING_WITHOUT_A_LINE)
    # the outer limit only guards against a hang: on a fresh venv the session first compiles the Mariner's
    # kernels (pytest-timeout's limit waits for that), which took over 120 s on a loaded 2-core runner
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "--wpgen-record=none", "--wpgen-no-shrink",
                                           "--timeout=3", "--timeout-method=signal", timeout=600)
    assert "INTERNALERROR" not in result.stdout.str() + result.stderr.str()
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*Timeout*"])


@pytest.mark.parametrize("source, message", [
    ("@wpgen.search(vessel='mariner', budget=5)\ndef test_small(case):\n    pass\n",
     "*test_small: budget = 5 is smaller than pop_size = 10*"),
    ("@wpgen.search(vessel='mariner', budget=10)\ndef test_without_case():\n    pass\n",
     "*test_without_case: a test decorated with @wpgen.search must take a 'case' argument*"),
])
def test_marker_misuse_is_a_usage_error_not_a_test_failure(pytester, source, message):
    pytester.makepyfile("import pytest_wpgen as wpgen\n\n" + source)
    result = _run(pytester)
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines([message])
    assert "plugin.py" not in result.stdout.str() + result.stderr.str()


# ---- what CI shows ------------------------------------------------------------------------------
def _junit_failure(pytester, source: str):
    """The one ``<failure>`` element of the JUnit XML of a run of ``source`` (one failing test)."""
    pytester.makepyfile(source)
    result = pytester.runpytest("-p", "no:cacheprovider", "--wpgen-no-shrink", "--junitxml=junit.xml")
    result.assert_outcomes(failed=1)
    (failure,) = ET.parse(pytester.path / "junit.xml").getroot().iter("failure")
    return failure


def test_the_junit_failure_message_carries_the_wpgen_report(pytester):
    message = _junit_failure(pytester, FAILING).get("message")
    assert "cross-track error above 1 m" in message
    assert "wpgen: 3 of 3 checked cases failed (vessel mariner, strategy comb, budget 10, seed 1)" in message
    assert "Waypoints([[" in message
    assert re.search(r"Recording: \S+\.rrd", message)


LONG_ORACLE_MESSAGE = FAILING.replace('"cross-track error above 1 m"',
                                      '"cross-track error above 1 m\\n" + "\\n".join(f"leg {i}: " + "x" * 70 for i in range(40))')


def test_the_junit_message_keeps_the_wpgen_summary_within_pytests_500_characters(pytester):
    # the finding: pytest 9.2 cuts the message attribute to 500 characters; the oracle's long
    # message came first, so neither the Waypoints literal nor the .rrd path survived
    failure = _junit_failure(pytester, LONG_ORACLE_MESSAGE)
    message = failure.get("message")
    assert len(message) <= 500 and "more lines" not in message      # nothing left for pytest to cut
    lines = message.splitlines()
    assert lines[0].startswith("wpgen: 3 of 3 checked cases failed")
    literal = re.fullmatch(r"Closest failing case: (Waypoints\(.*\))", lines[1]).group(1)
    assert all(len(number.split(".")[-1]) <= 3 for number in re.findall(r"-?\d+\.\d+", literal))   # millimetres
    assert re.fullmatch(r"Recording: \S+\.rrd", lines[2])
    assert "cross-track error above 1 m" in message and "leg 0: xxx" in message
    assert "leg 39" in failure.text                  # the element text keeps the oracle's whole message


# ---- a plugin that costs nothing when unused --------------------------------------------------
HEAVY = ("numba", "pymoo", "scipy", "numpy", "pytest_wpgen.vessels", "pytest_wpgen.engine.runner", "pytest_wpgen.engine.evaluate",
         "wpgen_experiments")

PLAIN_SESSION = """
import sys
import pytest

status = pytest.main(["-q", "-p", "no:cacheprovider", *sys.argv[1:]])
heavy = sorted(name for name in {heavy!r} if name in sys.modules)
print("wpgen-plugin-loaded", "pytest_wpgen.plugin.hooks" in sys.modules)
print("heavy modules:", ",".join(heavy) or "none")
sys.exit(status)
"""


def test_a_session_without_the_marker_imports_no_simulator(tmp_path):
    import subprocess
    import sys

    (tmp_path / "test_plain.py").write_text("def test_arithmetic():\n    assert 1 + 1 == 2\n")
    script = tmp_path / "session.py"
    script.write_text(PLAIN_SESSION.format(heavy=HEAVY))
    # other installed plugins may import numpy themselves: judge only what pytest-wpgen adds
    baseline = subprocess.run([sys.executable, str(script), str(tmp_path / "test_plain.py"), "-p", "no:wpgen"],
                              capture_output=True, text=True, cwd=tmp_path, timeout=120)
    proc = subprocess.run([sys.executable, str(script), str(tmp_path / "test_plain.py")],
                          capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "wpgen-plugin-loaded True" in proc.stdout
    before = baseline.stdout.split("heavy modules:")[1].strip()
    after = proc.stdout.split("heavy modules:")[1].strip()
    assert after == before, f"pytest-wpgen imported {after} (without it: {before})"


# ---- scale-out from pytest --------------------------------------------------------------------
def _saved_tests(pytester, name: str) -> dict:
    tests = json.loads((pytester.path / ".wpgen" / "stats" / f"{name}.json").read_text())["tests"]
    for entry in tests.values():
        entry.pop("wall_time")
    return tests


def test_searches_run_on_a_dask_cluster_with_the_serial_results(pytester):
    distributed = pytest.importorskip("distributed")
    pytester.makepyfile(FAILING)
    serial = _run(pytester, "--wpgen-no-shrink", "--wpgen-db=none", "--wpgen-save=serial")
    serial.assert_outcomes(failed=1)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=True, dashboard_address=None) \
            as cluster:
        on_dask = _run(pytester, "--wpgen-no-shrink", "--wpgen-db=none", "--wpgen-save=dask",
                       f"--wpgen-workers={cluster.scheduler_address}")
        on_dask.assert_outcomes(failed=1)
        assert "evaluate_batch" in cluster.scheduler.task_prefixes       # the simulations ran there
    assert _saved_tests(pytester, "dask") == _saved_tests(pytester, "serial")


def test_an_unreachable_dask_scheduler_is_a_usage_error(pytester):
    pytest.importorskip("distributed")
    pytester.makepyfile(FAILING)
    result = _run(pytester, "--wpgen-workers=tcp://127.0.0.1:9")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(["*--wpgen-workers: cannot reach the Dask scheduler at tcp://127.0.0.1:9 within*"])
    assert "Traceback" not in result.stderr.str()


# ---- every verdict earned (issue 21) ------------------------------------------------------------
#: What the run's environment, not the test, warns about under ``-W error``: pytest-benchmark under
#: xdist (installed on some machines), and pytest's assertion rewriting of the already imported
#: plugin in an in-process pytester run (seen with a uv editable install on Python 3.12).
ENVIRONMENT_WARNINGS_IGNORED = ("-p", "no:benchmark", "-W", "ignore::pytest.PytestAssertRewriteWarning")

NOTHING_UNSTABLE = """
import pytest_wpgen as wpgen

@wpgen.search(vessel="mariner", budget=20, seed=1, cases="unstable")
def test_monitor_flags_unstable_legs(case):
    raise AssertionError("never reached: no case is unstable at this budget")
"""


def test_a_marked_test_that_checked_no_case_fails_and_says_why(pytester):
    # the finding: PASSED, even with -rA -W error; only --wpgen-show-statistics said "0 of 0"
    pytester.makepyfile(NOTHING_UNSTABLE)
    result = _run(pytester, "-W", "error", *ENVIRONMENT_WARNINGS_IGNORED)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*wpgen: nothing was checked: the search found no unstable case at budget 20 "
                                 "(front: * cases, legs 100% stable); raise --wpgen-budget, or select "
                                 "cases='front'*"])


@pytest.mark.parametrize("where", ["option", "ini"])
def test_an_empty_selection_may_be_skipped_never_passed(pytester, where):
    pytester.makepyfile(NOTHING_UNSTABLE)
    if where == "ini":
        pytester.makeini("[pytest]\nwpgen_empty = skip\n")
    result = _run(pytester, "-rs", *(["--wpgen-empty=skip"] if where == "option" else []))
    result.assert_outcomes(skipped=1)
    result.stdout.fnmatch_lines(["*nothing was checked: the search found no unstable case*"])


def test_an_oracle_that_returns_a_value_fails_that_case(pytester):
    # the finding: `return case.dist < 0.5` passed on every case, while a plain test returning
    # False in the same run got pytest's PytestReturnNotNoneWarning
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=2)
        def test_close(case):
            return case.dist < 0.5
    """)
    result = _run(pytester, "--wpgen-no-shrink")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*wpgen: 2 of 2 checked cases failed*",
                                 "*the test returned * instead of None: an oracle checks a case by asserting*"])


def test_pytests_own_checks_apply_to_the_test_that_runs_the_oracles(pytester):
    # the search's test is an ordinary pytest test: pytest calls it (no pytest_pyfunc_call of
    # ours returning True), applies -W error and filterwarnings inside the oracle, and checks it
    pytester.makepyfile("""
        import warnings

        import pytest
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=1)
        def test_warns(case):
            warnings.warn("the oracle saw something odd", UserWarning)

        @pytest.mark.filterwarnings("ignore:the oracle saw")
        @wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=1)
        def test_warning_filtered(case):
            warnings.warn("the oracle saw something odd", UserWarning)

        def test_plain_returns():
            return False
    """)
    result = _run(pytester, "--wpgen-no-shrink", "-W", "error::UserWarning", "-W",
                  "error::pytest.PytestReturnNotNoneWarning", *ENVIRONMENT_WARNINGS_IGNORED)
    result.assert_outcomes(failed=2, passed=1)
    out = result.stdout.str()
    assert "FAILED test_pytests_own_checks_apply_to_the_test_that_runs_the_oracles.py::test_warns" in out
    assert "UserWarning: the oracle saw something odd" in out
    assert "test_plain_returns" in out and "PytestReturnNotNoneWarning" in out
    assert "test_warning_filtered" not in out.split("short test summary info")[-1]


def test_the_search_runs_in_pytests_call_so_another_plugins_pyfunc_call_sees_it(pytester):
    pytester.makeconftest("""
        import pytest

        @pytest.hookimpl(wrapper=True)
        def pytest_pyfunc_call(pyfuncitem):
            print("pyfunc_call of", pyfuncitem.name)
            return (yield)
    """)
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="mariner", budget=10, seed=1, max_cases=1)
        def test_sees(case):
            pass
    """)
    result = _run(pytester, "-s")
    result.assert_outcomes(passed=1)
    result.stdout.fnmatch_lines(["*pyfunc_call of test_sees*"])


def test_a_method_and_its_fixtures_are_called_once_per_case(pytester):
    pytester.makepyfile("""
        import pytest
        import pytest_wpgen as wpgen

        @pytest.fixture
        def bound():
            return 1e9

        class TestNavigation:
            @wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=2)
            def test_method(self, case, bound):
                assert isinstance(self, TestNavigation)
                print("checked", type(case).__name__, bound)
    """)
    result = _run(pytester, "-s")
    result.assert_outcomes(passed=1)
    assert result.stdout.str().count("checked CaseUnderTest 1000000000.0") == 2


def test_the_bare_mark_without_the_decorator_is_a_usage_error(pytester):
    pytester.makepyfile("""
        import pytest
        from pytest_wpgen.plugin.marker import SearchSpec

        @pytest.mark.wpgen_search(SearchSpec(vessel="mariner", budget=10))
        def test_bare(case):
            pass
    """)
    result = _run(pytester)
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(["*test_bare: marked with pytest.mark.wpgen_search directly; decorate it with "
                                 "@wpgen.search(...)*"])


def test_collect_only_never_connects_to_a_dask_scheduler(pytester):
    # the finding: --collect-only waited 10 s for tcp://127.0.0.1:1, then gave a usage error
    import time

    pytester.makepyfile(FAILING)
    began = time.perf_counter()
    result = pytester.runpytest("-p", "no:cacheprovider", "--collect-only", "--wpgen-workers=tcp://127.0.0.1:1")
    assert result.ret == pytest.ExitCode.OK
    result.stdout.fnmatch_lines(["*<Function test_tracking>*"])
    assert time.perf_counter() - began < 8.0


def test_the_replay_hint_is_a_command_a_shell_runs_as_is(pytester):
    pytester.makepyfile("""
        import pytest
        import pytest_wpgen as wpgen

        @pytest.mark.parametrize("limit", [1.0], ids=["a b"])
        @wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=1)
        def test_p(case, limit):
            assert abs(case.trajectory.cross_track).max() < limit
    """)
    result = _run(pytester, "--wpgen-no-shrink")
    result.assert_outcomes(failed=1)
    assert ("replayed first: pytest 'test_the_replay_hint_is_a_command_a_shell_runs_as_is.py::test_p[a b]'"
            in result.stdout.str())


VANDAL = """
import numpy as np
import pytest_wpgen as wpgen
from pytest_wpgen import vessels

@wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=2)
def test_vandal(case):
    for array in (case.waypoints.array, case.plan.array, case.trajectory.position,
                  case.vessel.default_waypoints.array, vessels.get("mariner").default_waypoints.array):
        try:
            array.setflags(write=True)
            array[...] = 1234.0
        except ValueError:
            pass
    assert False, "fails so that its cases are stored and recorded"

@wpgen.search(vessel="mariner", budget=10, seed=1, cases="all", max_cases=2)
def test_after_the_vandal(case):
    assert 1234.0 not in case.waypoints.array and 1234.0 not in case.plan.array
    assert vessels.get("mariner").default_waypoints.array[1].tolist() == [2000.0, 0.0]
"""


def test_an_oracle_cannot_change_a_case_its_plan_or_its_vessel(pytester):
    # the finding: an oracle that lifted the flags (setflags(write=True)) and wrote changed the
    # waypoints the next test saw, the vessel's default plan for the session, and the stored examples
    pytester.makepyfile(VANDAL)
    result = _run(pytester, "--wpgen-no-shrink")
    result.assert_outcomes(failed=1, passed=1)
    text = "".join(f.read_text() for f in _example_files(pytester))
    assert text and "1234" not in text


def test_every_array_handed_to_an_oracle_stays_read_only_after_setflags():
    from pytest_wpgen import vessels
    from pytest_wpgen.testing.case import CaseUnderTest
    from pytest_wpgen.testing.verdict import evaluate_waypoints

    mariner = vessels.get("mariner")
    case = CaseUnderTest(evaluate_waypoints(mariner, mariner.default_waypoints), vessel=mariner,
                         plan=mariner.default_waypoints, seed=1)
    traj = case.trajectory
    arrays = [case.waypoints.array, case.plan.array, traj.t, traj.position, traj.attitude, traj.velocity,
              traj.leg, traj.cross_track, *traj.signals.values()]
    for array in arrays:
        with pytest.raises(ValueError, match="WRITEABLE"):
            array.setflags(write=True)
    with pytest.raises(AttributeError, match="a case is read-only"):
        case.plan = mariner.default_waypoints


# ---- every time limit is a real one (issue 21) ---------------------------------------------------
HANGING_VESSEL = """
import pytest_wpgen as wpgen
from tests.user_vessels import HangsOffPlan

@wpgen.search(vessel=HangsOffPlan(), budget=4, pop_size=2, seed=1, cases="all")
def test_navigation(case):
    pass
"""


def _user_vessel_project(pytester, source):
    import shutil
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    shutil.copytree(root / "tests", pytester.path / "tests", ignore=shutil.ignore_patterns("test_*.py", "__pycache__",
                                                                                           "data"))
    (pytester.path / "tests" / "conftest.py").unlink()
    pytester.makeconftest(f"import sys\nsys.path.insert(0, {str(root / 'example_tests' / 'own_vessel')!r})\n")
    pytester.makepyfile(test_project=source)


@pytest.mark.timeout(300)
def test_the_case_timeout_covers_a_hanging_simulation_serially(pytester):
    # the finding: serially, --wpgen-case-timeout covered only the oracle: the session hung silently
    _user_vessel_project(pytester, HANGING_VESSEL)
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "--wpgen-record=none", "--wpgen-no-shrink",
                                           "--wpgen-case-timeout=1", "--wpgen-workers=1", "test_project.py",
                                           timeout=240)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*the simulation ran longer than 1 s on this case (--wpgen-case-timeout); "
                                 "the oracle was not called*"])


@pytest.mark.timeout(300)
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_workers_never_outlive_a_test_stopped_by_pytest_timeout(pytester, monkeypatch):
    # the finding: the session hung in ProcessEvaluator.close() (shutdown(wait=True)) after
    # pytest-timeout fired; after Ctrl-C the workers kept running at 80 % CPU with parent 1
    pytest.importorskip("pytest_timeout")
    monkeypatch.delenv("PYTEST_XDIST_WORKER_COUNT", raising=False)     # else our xdist share caps it at 1 worker
    _user_vessel_project(pytester, HANGING_VESSEL)
    began = time.monotonic()
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "--wpgen-record=none", "--wpgen-no-shrink",
                                           "--wpgen-workers=2", "--timeout=12", "--timeout-method=signal",
                                           "test_project.py", timeout=240)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*Timeout*"])
    assert time.monotonic() - began < 120
    deadline = time.monotonic() + 10
    while _processes_running("test_project") and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _processes_running("test_project"), "a worker outlived the session"


@pytest.mark.timeout(300)
def test_a_search_after_a_timed_out_one_gets_a_fresh_pool(pytester, monkeypatch):
    # the session's pool serves every search: one whose workers a timeout left busy is ended, not reused
    pytest.importorskip("pytest_timeout")
    monkeypatch.delenv("PYTEST_XDIST_WORKER_COUNT", raising=False)
    _user_vessel_project(pytester, HANGING_VESSEL + """
import pytest

# its own limit: a fresh pool's start (spawn, imports, cached kernels) took 15 s under Python 3.13
# on a loaded 2-core machine, on this tree as before it; the point is a fresh pool, not its speed
@pytest.mark.timeout(120)
@wpgen.search(vessel="mariner", budget=20, seed=1, max_cases=1)
def test_after_the_hang(case):
    assert case.trajectory.reached_all
""")
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "--wpgen-record=none", "--wpgen-no-shrink",
                                           "--wpgen-workers=2", "--timeout=12", "--timeout-method=signal",
                                           "test_project.py", timeout=240)
    result.assert_outcomes(failed=1, passed=1)
    deadline = time.monotonic() + 10
    while _processes_running("test_project") and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _processes_running("test_project"), "a worker outlived the session"


def _processes_running(marker: str) -> list[int]:
    """Pids of processes whose command line or environment-free cwd names the pytester project."""
    import os
    from pathlib import Path

    found = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit() or int(proc.name) == os.getpid():
            continue
        try:
            cwd = os.readlink(proc / "cwd")
        except OSError:
            continue
        if "test_workers_never_outlive" in cwd:
            found.append(int(proc.name))
    return found


LAMBDA_VESSEL = """
import pytest_wpgen as wpgen
from tests.user_vessels import CarriesALambda

@wpgen.search(vessel=CarriesALambda(), budget=4, pop_size=2, seed=1)
def test_navigation(case):
    pass
"""


def test_a_vessel_workers_cannot_get_is_named_before_the_search(pytester, monkeypatch):
    # the finding: a 93-line traceback through concurrent.futures ending in PicklingError
    monkeypatch.delenv("PYTEST_XDIST_WORKER_COUNT", raising=False)     # else our xdist share caps it at 1 worker
    _user_vessel_project(pytester, LAMBDA_VESSEL)
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "--wpgen-record=none", "--wpgen-workers=2",
                                           "test_project.py", timeout=240)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*wpgen: the vessel 'carries-a-lambda' cannot be sent to worker processes: its "
                                 "field CarriesALambda.on_step does not pickle*--wpgen-workers=1*"])
    assert "concurrent.futures" not in result.stdout.str()


def test_under_auto_a_vessel_that_cannot_be_sent_runs_in_this_process(pytester, monkeypatch):
    # auto takes what the session can use; only a number of workers asked for is refused
    monkeypatch.delenv("PYTEST_XDIST_WORKER_COUNT", raising=False)
    _user_vessel_project(pytester, LAMBDA_VESSEL)
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "--wpgen-record=none", "--wpgen-workers=auto",
                                           "test_project.py", timeout=240)
    result.assert_outcomes(passed=1)


DYING_VESSEL = """
import pytest_wpgen as wpgen
from tests.user_vessels import DiesInWorkers

@wpgen.search(vessel=DiesInWorkers(), budget=6, pop_size=3, seed=1, max_cases=1)
def test_navigation(case):
    assert case.trajectory.reached_all

@wpgen.search(vessel=DiesInWorkers(), budget=6, pop_size=3, seed=2, max_cases=1)
def test_navigation_again(case):
    assert case.trajectory.reached_all
"""


@pytest.mark.timeout(300)
def test_under_auto_a_machine_whose_worker_processes_die_runs_the_session_serially(pytester, monkeypatch):
    # auto (the default) takes what the session can use: workers that die (a sandbox, memory limits)
    # make the session serial, said once among the problems; a number of workers asked for stays an error
    from pytest_wpgen.engine.workers import available_cores

    if available_cores() < 2:
        pytest.skip("auto is serial on one core: no pool to lose")
    monkeypatch.delenv("PYTEST_XDIST_WORKER_COUNT", raising=False)
    _user_vessel_project(pytester, DYING_VESSEL)
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "--wpgen-record=none", "test_project.py",
                                           timeout=240)
    result.assert_outcomes(passed=2)
    result.stdout.fnmatch_lines(["*wpgen: a worker process ended abruptly while simulating*under "
                                 "--wpgen-workers=auto the session's searches run in this process from here on*"])
    assert result.stdout.str().count("a worker process ended abruptly") == 1
    asked = pytester.runpytest_subprocess("-p", "no:cacheprovider", "--wpgen-record=none", "--wpgen-workers=2",
                                          "test_project.py", timeout=240)
    asked.assert_outcomes(failed=2)
    asked.stdout.fnmatch_lines(["*a worker process ended abruptly while simulating*--wpgen-workers=1*"])


def test_a_time_limit_waits_while_numba_compiles_and_then_holds():
    # the finding (Python 3.13, cold cache): a limit that ran out inside numba's compiler broke the
    # first simulation ("generator raised StopIteration"); compiling is not the limited code's time
    from numba.core.compiler_lock import global_compiler_lock

    from pytest_wpgen.engine.timelimit import CaseTimeout, time_limit

    began = time.monotonic()
    compiled_until = None
    with pytest.raises(CaseTimeout, match="too slow"):
        with time_limit(0.2, "too slow"):
            with global_compiler_lock:                     # as numba holds it while compiling
                while time.monotonic() - began < 0.6:
                    pass
                compiled_until = time.monotonic()
            while True:                                      # the limited code itself
                pass
    assert compiled_until is not None and time.monotonic() - compiled_until < 0.5
