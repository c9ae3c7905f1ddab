"""pytest-wpgen: search for the waypoint changes that make a maritime autonomous vessel navigate badly.

The core (this package without :mod:`pytest_wpgen.plugin`) never imports pytest:
it is usable from scripts and notebooks.  Importing the package is cheap: the
simulators (numba), the search (pymoo) and the analysis (scipy) are imported when
first used (``wpgen.run_search``, ``wpgen.vessels.get(...)``), so a pytest session
that never uses ``@wpgen.search`` pays nothing for the installed plugin.
"""

from __future__ import annotations

import importlib
from typing import Any

# ``search`` is the test decorator ``@wpgen.search(...)``.  The engine is the subpackage
# of the same name: ``from pytest_wpgen.search import ...``.  Importing that (light)
# subpackage first and binding the decorator afterwards lets the decorator shadow the
# subpackage as an attribute of this package.
from . import search as _search_package  # noqa: F401
from .marker import search  # noqa: E402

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
    "Case": "pytest_wpgen.search",
    "SearchResult": "pytest_wpgen.search",
    "SearchSpace": "pytest_wpgen.search",
    "run_search": "pytest_wpgen.search",
    "run_searches": "pytest_wpgen.search",
    "CaseUnderTest": "pytest_wpgen.case",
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
