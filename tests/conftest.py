"""Test configuration shared by the project's own tests."""

from __future__ import annotations

import os
import sys
from pathlib import Path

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

# numba imports a few of its own modules on the first call of a compiled function; pytester's
# in-process runs drop the modules imported during a run, and numba cannot import them twice
# ("duplicate registration for PolynomialType"). Make that first call here, outside any run.
NomotoShip().simulate(t_final=1.0)
