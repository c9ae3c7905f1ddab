"""pytest-wpgen: search for the waypoint changes that make a maritime autonomous vessel navigate badly.

The core (this package without :mod:`pytest_wpgen.plugin`) never imports pytest:
it is usable from scripts and notebooks.
"""

from __future__ import annotations

from . import vessels
from .vessels import Adaptation, AdaptationError, Observation, Trajectory, Vessel
from .waypoints import Waypoints
from .search import Case, SearchResult, SearchSpace, run_search, run_searches
from .case import CaseUnderTest

# ``search`` is the test decorator ``@wpgen.search(...)``.  It is bound after the
# ``search`` subpackage has been imported, so that it shadows the subpackage as an
# attribute of this package; import the engine as ``from pytest_wpgen.search import ...``.
from .marker import search  # noqa: E402

__all__ = ["Waypoints", "Trajectory", "Vessel", "vessels", "Adaptation", "AdaptationError", "Observation", "run_search", "run_searches", "SearchResult", "Case", "SearchSpace",
           "CaseUnderTest", "search"]
__version__ = "0.1.0"
