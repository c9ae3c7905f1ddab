"""The suite's own settings hold on every supported Hypothesis version, on CI and off it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent

# Hypothesis before 6.131 (the lowest supported version is 6.100.2) registers no "ci" profile;
# the check makes asking for it fail, as those versions do, before importing the suite's conftest.
LOAD_CONFTEST_WITHOUT_A_CI_PROFILE = """
import importlib.util, sys
from hypothesis import settings
from hypothesis.errors import InvalidArgument
known = settings.get_profile
def get_profile(name):
    if name == "ci":
        raise InvalidArgument("Profile 'ci' is not registered")
    return known(name)
type.__setattr__(settings, "get_profile", staticmethod(get_profile))  # the class refuses plain assignment
spec = importlib.util.spec_from_file_location("suite_conftest", sys.argv[1])
spec.loader.exec_module(importlib.util.module_from_spec(spec))
s = settings.default
print(s.deadline, s.derandomize, s.database is None, s.print_blob)
"""


@pytest.mark.parametrize(
    ("ci", "expected"),
    [("true", "None True True True"), (None, "None False False False")],
    ids=["on-ci", "off-ci"],
)
def test_the_suite_loads_its_hypothesis_profile_without_hypothesis_own_ci_profile(ci, expected):
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    if ci is not None:
        env["CI"] = ci
    done = subprocess.run(
        [sys.executable, "-c", LOAD_CONFTEST_WITHOUT_A_CI_PROFILE, str(TESTS.parent / "conftest.py")],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[-2] == expected
