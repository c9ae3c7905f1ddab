"""pytest-wpgen: search for the waypoint changes that make a maritime autonomous vessel navigate badly.

The core (this package without :mod:`pytest_wpgen.plugin.hooks`) never imports pytest:
it is usable from scripts and notebooks.  Importing the package is cheap: the
simulators (numba), the search (pymoo) and the analysis (scipy) are imported when
first used (``wpgen.run_search``, ``wpgen.vessels.get(...)``), so a pytest session
that never uses ``@wpgen.search`` pays nothing for the installed plugin.
"""

from __future__ import annotations

import importlib
from typing import Any

# ``search`` is the test decorator ``@wpgen.search(...)``; the search engine is
# :mod:`pytest_wpgen.engine`.
from .plugin.marker import search

__all__ = ["Waypoints", "Trajectory", "Vessel", "vessels", "Adaptation", "AdaptationError", "Observation",
           "run_search", "run_searches", "SearchResult", "Case", "SearchSpace", "CaseUnderTest", "search"]
__version__ = "0.1.0"

#: Public name -> module it lives in (imported on first access).
_LAZY = {
    "vessels": "pytest_wpgen.vessels",
    "Adaptation": "pytest_wpgen.vessels",
    "AdaptationError": "pytest_wpgen.vessels",
    "Observation": "pytest_wpgen.vessels",
    "Trajectory": "pytest_wpgen.vessels",
    "Vessel": "pytest_wpgen.vessels",
    "Waypoints": "pytest_wpgen.waypoints",
    "Case": "pytest_wpgen.engine",
    "SearchResult": "pytest_wpgen.engine",
    "SearchSpace": "pytest_wpgen.engine",
    "run_search": "pytest_wpgen.engine",
    "run_searches": "pytest_wpgen.engine",
    "CaseUnderTest": "pytest_wpgen.testing.case",
}


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'pytest_wpgen' has no attribute {name!r}")
    module = importlib.import_module(_LAZY[name])
    value = module if name == "vessels" else getattr(module, name)
    globals()[name] = value               # looked up once
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
