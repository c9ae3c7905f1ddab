"""pytest-wpgen: search for the waypoint changes that make a maritime autonomous vessel navigate badly.

The core (this package without :mod:`pytest_wpgen.plugin.hooks`) never imports pytest:
it is usable from scripts and notebooks.  Importing the package is cheap: the
simulators (numba), the search (pymoo) and the analysis (scipy) are imported when
first used (``wpgen.run_search``, ``wpgen.vessels.get(...)``), so a pytest session
that never uses ``@wpgen.search`` pays nothing for the installed plugin.
"""

from __future__ import annotations

import importlib
import warnings
from typing import Any

# ``search`` is the test decorator ``@wpgen.search(...)``; the search engine is
# :mod:`pytest_wpgen.engine`.
from .plugin.marker import search

__all__ = ["search", "run_search", "run_searches", "SearchResult", "Case", "CaseUnderTest", "Waypoints",
           "vessels", "SimulatedVessel", "Trajectory", "Adaptation", "AdaptationError", "Observation",
           "oracles", "profiles"]
__version__ = "0.1.0"

#: Public name -> module it lives in (imported on first access; a module itself for the subpackages).
_LAZY = {
    "vessels": "pytest_wpgen.vessels",
    "oracles": "pytest_wpgen.oracles",
    "profiles": "pytest_wpgen.profiles",
    "SimulatedVessel": "pytest_wpgen.vessels",
    "Adaptation": "pytest_wpgen.vessels",
    "AdaptationError": "pytest_wpgen.vessels",
    "Observation": "pytest_wpgen.vessels",
    "Trajectory": "pytest_wpgen.vessels",
    "Waypoints": "pytest_wpgen.waypoints",
    "Case": "pytest_wpgen.engine",
    "SearchResult": "pytest_wpgen.engine",
    "run_search": "pytest_wpgen.engine",
    "run_searches": "pytest_wpgen.engine",
    "CaseUnderTest": "pytest_wpgen.testing.case",
}
_MODULES = ("vessels", "oracles", "profiles")

#: Names this package exported before 0.2 that are internal: still given, with a DeprecationWarning
#: saying where they live (removed in 0.3).
_MOVED = {
    "Vessel": ("pytest_wpgen.vessels", "the MSS vessels' base class; your own simulator subclasses SimulatedVessel"),
    "SearchSpace": ("pytest_wpgen.engine", "the search space of a search"),
}


def __getattr__(name: str) -> Any:
    if name in _MOVED:
        module, what = _MOVED[name]
        warnings.warn(f"pytest_wpgen.{name} is deprecated: import it from {module} ({what})",
                      DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(module), name)
    if name not in _LAZY:
        raise AttributeError(f"module 'pytest_wpgen' has no attribute {name!r}")
    module = importlib.import_module(_LAZY[name])
    value = module if name in _MODULES else getattr(module, name)
    globals()[name] = value               # looked up once
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
