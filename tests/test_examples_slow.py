"""Heavier checks (``pytest -m slow``): the example tests at the budget the README gives."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "example_tests"


@pytest.mark.slow
def test_the_example_tests_run_at_the_documented_budget(pytester):
    """``pytest example_tests --wpgen-budget=200``: every test runs to a verdict (no errors).

    Several example oracles fail by design - they are findings on MSS's navigation
    (README, "Example tests"); the ones that check the tool's own plumbing pass.
    """
    shutil.copytree(EXAMPLES, pytester.path / "example_tests")
    result = pytester.runpytest_subprocess("example_tests", "-p", "no:cacheprovider", "--wpgen-budget=200",
                                           "--wpgen-record=none", "--wpgen-db=none", "-n", "2")
    outcomes = result.parseoutcomes()
    assert outcomes.get("errors", 0) == 0, result.stdout.str()[-3000:]
    assert outcomes.get("passed", 0) >= 10
    result.stdout.no_fnmatch_line("*INTERNALERROR*")
    for must_pass in ("test_rudder_stays_within_its_limit", "test_the_fixture_carries_the_navigation",
                      "test_no_adaptation_on_the_mss_plan"):
        result.stdout.no_fnmatch_line(f"FAILED *{must_pass}*")
