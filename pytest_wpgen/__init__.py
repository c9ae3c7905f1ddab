"""pytest-wpgen: search for the waypoint changes that make a maritime autonomous vessel navigate badly.

The core (this package without :mod:`pytest_wpgen.plugin`) never imports pytest:
it is usable from scripts and notebooks.
"""

from __future__ import annotations

from . import vessels
from .vessels import Trajectory, Vessel
from .waypoints import Waypoints
from .search import Case, SearchResult, SearchSpace, run_search

__all__ = ["Waypoints", "Trajectory", "Vessel", "vessels", "run_search", "SearchResult", "Case", "SearchSpace"]
__version__ = "0.1.0"
