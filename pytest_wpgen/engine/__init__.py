"""WPgen's search: the space around a plan, seedings, operators, NSGA-II and random search.

The entry point is :func:`run_search`; it returns a :class:`SearchResult` of
:class:`Case` summaries.  Every search is first resolved into one :class:`SearchRequest`
(vessel under its profile, space, evaluation task); :func:`run_searches` and
:func:`run_requests` run several searches with their populations evaluated together;
:func:`classify_all` classifies what a search left unclassified.  The engine imports nothing
of pytest, of the run of a marked test (:mod:`pytest_wpgen.testing`) or of the pictures and
recordings (:mod:`pytest_wpgen.evidence`).  The names below are imported on first use (pymoo
is heavy).
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["Case", "SearchResult", "SearchProgress", "SearchSpace", "STRATEGIES", "SEEDINGS",
           "classify_all", "non_dominated", "run_search", "run_searches", "run_requests", "SearchRequest"]

#: Public name -> submodule it lives in.
_LAZY = {
    "Case": ".result",
    "SearchResult": ".result",
    "non_dominated": ".result",
    "STRATEGIES": ".approaches",
    "SearchProgress": ".runner",
    "classify_all": ".runner",
    "run_search": ".runner",
    "run_searches": ".runner",
    "run_requests": ".runner",
    "SearchRequest": ".request",
    "SEEDINGS": ".seeding",
    "SearchSpace": ".space",
}


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'pytest_wpgen.engine' has no attribute {name!r}")
    value = getattr(importlib.import_module(_LAZY[name], __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
