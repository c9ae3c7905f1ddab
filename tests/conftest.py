"""Test configuration shared by the project's own tests."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings

from pytest_wpgen import vessels

# Compiled kernels pay their (cached) compile cost on first call: no per-example
# deadline.  On CI (CI=true) start from Hypothesis's own "ci" profile.
settings.register_profile(
    "wpgen",
    parent=settings.get_profile("ci") if os.environ.get("CI") else settings.get_profile("default"),
    deadline=None,
)
settings.load_profile("wpgen")

pytest_plugins = ["pytester"]

# The worked example's own vessel (example_tests/own_vessel/nomoto.py), registered as a team
# registers theirs, so that every test over ``vessels.names()`` also covers a user vessel.
# Its folder goes on sys.path (as pytest's rootdir-relative import does for the example's
# conftest), so that worker processes can unpickle it.
OWN_VESSEL_DIR = Path(__file__).resolve().parents[1] / "example_tests" / "own_vessel"
sys.path.insert(0, str(OWN_VESSEL_DIR))
from nomoto import NomotoShip  # noqa: E402

vessels.register("nomoto", NomotoShip)


@pytest.fixture(scope="session")
def _compiled_code_loaded():
    """Load every vessel's compiled code once, before the first inline pytest run.

    ``pytester`` restores ``sys.modules`` after each inline run.  numba imports its
    typing and lowering modules lazily, on the first call of a compiled function, and
    registers them in process-wide tables: if they were first imported inside an
    inline run, the next run would import them again ("duplicate registration").
    """
    from pytest_wpgen import vessels

    for name in vessels.names():
        vessel = vessels.get(name)
        vessel.simulate(vessel.default_waypoints, t_final=2 * vessel.h)


@pytest.fixture
def pytester(pytester, _compiled_code_loaded):
    """pytest's ``pytester``, after the compiled code is loaded (see ``_compiled_code_loaded``)."""
    return pytester
