"""Test configuration shared by the project's own tests."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from pytest_wpgen import vessels



# The worked example's own vessel (example_tests/own_vessel/nomoto.py), registered as a team
# registers theirs, so that every test over ``vessels.names()`` also covers a user vessel.
# Its folder goes on sys.path (as pytest's rootdir-relative import does for the example's
# conftest), so that worker processes can unpickle it.
OWN_VESSEL_DIR = Path(__file__).resolve().parents[1] / "example_tests" / "own_vessel"
sys.path.insert(0, str(OWN_VESSEL_DIR))
from nomoto import NomotoShip  # noqa: E402

vessels.register("nomoto", NomotoShip)


@pytest.fixture(scope="session")
def _engine_loaded():
    """Import the simulators and the search engine once, before the first inline pytest run.

    ``pytester`` restores ``sys.modules`` after each inline run, and the plugin imports
    its core lazily (a session without the marker pays nothing), so without this the
    core would be imported afresh by every inline run.  numba registers the typing and
    lowering modules it imports on a compiled function's first call in process-wide
    tables ("duplicate registration" on a second import), and pymoo compares classes
    across its modules (a re-imported ``Individual`` is another class): both must be
    imported once, here (session-scoped, so before pytester's first snapshot).
    """
    from pytest_wpgen import vessels
    from pytest_wpgen.engine import run_search

    import pytest_wpgen.engine.hypervolume  # noqa: F401 - the gate's hypervolume
    import pytest_wpgen.testing.verdict  # noqa: F401 - the plugin's core

    # dask.distributed too: imported inside a test that uses pytester, it would be dropped
    # from sys.modules at that test's end with importlib.metadata's helpers it brought in,
    # and later inline runs would no longer find pytest-wpgen's entry point
    # ("unrecognized arguments: --wpgen-...")
    try:
        import distributed  # noqa: F401
    except ImportError:
        pass

    for name in vessels.names():
        vessel = vessels.get(name)
        vessel.simulate(vessel.default_waypoints, t_final=2 * vessel.h)
    for strategy in ("comb", "random"):
        run_search("mariner", strategy=strategy, budget=4, pop_size=2, seed=0)


@pytest.fixture
def pytester(pytester, _engine_loaded):
    """pytest's ``pytester``, after the engine is loaded (see ``_engine_loaded``)."""
    return pytester
