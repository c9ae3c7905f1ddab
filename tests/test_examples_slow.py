"""Heavier checks (``pytest -m slow``): the example tests at the budget the README gives, with the
outcomes its table states (README, "A first test": which fail and why, how many pass)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from .readme import readme_text, stated_example_outcomes

EXAMPLES = Path(__file__).resolve().parents[1] / "example_tests"

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def example_run(tmp_path_factory) -> str:
    """The output of ``pytest example_tests --wpgen-budget=200 -rA`` (node ids relative to example_tests/)."""
    folder = tmp_path_factory.mktemp("examples") / "example_tests"
    shutil.copytree(EXAMPLES, folder, ignore=shutil.ignore_patterns("__pycache__"))
    run = subprocess.run([sys.executable, "-m", "pytest", "example_tests", "-rA",
                          "-p", "no:cacheprovider", "--wpgen-budget=200", "--wpgen-record=none", "--wpgen-db=none",
                          "-n", "2"], cwd=folder.parent, capture_output=True, text=True, timeout=1800)
    return run.stdout


def outcomes(output: str, word: str) -> set[str]:
    """The node ids, relative to example_tests/, that ``-rA`` lists as ``word`` (PASSED, FAILED, ERROR)."""
    return {m.group(1).removeprefix("example_tests/") for m in re.finditer(rf"^{word} (\S+::\S+)", output, re.M)}


def test_the_example_tests_run_at_the_documented_budget(example_run):
    """``pytest example_tests --wpgen-budget=200``: every test runs to a verdict (no errors).

    Several example oracles fail by design - they are findings on MSS's navigation
    (README, "A first test"); the ones that check the tool's own plumbing pass.
    """
    assert not outcomes(example_run, "ERROR"), example_run[-3000:]
    assert "INTERNALERROR" not in example_run
    passed = outcomes(example_run, "PASSED")
    for must_pass in ("test_mariner.py::test_rudder_stays_within_its_limit",
                      "custom_navigation/test_retuned_mariner.py::test_the_fixture_carries_the_navigation",
                      "test_self_adaptation.py::test_no_adaptation_on_the_mss_plan[mariner]"):
        assert must_pass in passed, example_run[-3000:]


def test_the_examples_fail_and_pass_as_the_readme_says(example_run):
    failing, n_failing, n_passing = stated_example_outcomes()
    assert len(failing) == n_failing
    assert outcomes(example_run, "FAILED") == failing, example_run[-3000:]
    assert len(outcomes(example_run, "PASSED")) == n_passing, example_run[-3000:]


def test_the_missed_waypoint_is_explained_as_the_readme_quotes(example_run):
    quoted = re.search(r"`pytest example_tests/test_remus100.py::test_every_waypoint_is_reached --wpgen-budget=200`\):\n"
                       r"`(closest approach[^`]+)`", readme_text())
    assert quoted, "the README no longer quotes the Remus 100's missed waypoint"
    assert quoted.group(1) in example_run
