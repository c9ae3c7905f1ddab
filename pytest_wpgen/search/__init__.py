"""WPgen's search: the space around a plan, seedings, operators, NSGA-II and random search.

The entry point is :func:`run_search`; it returns a :class:`SearchResult` of
:class:`Case` summaries.  :func:`run_searches` runs several searches with their
populations evaluated together.
"""

from __future__ import annotations

from .result import Case, SearchResult, non_dominated
from .runner import STRATEGIES, SearchProgress, run_search, run_searches
from .seeding import SEEDINGS
from .space import SearchSpace

__all__ = ["Case", "SearchResult", "SearchProgress", "SearchSpace", "STRATEGIES", "SEEDINGS",
           "non_dominated", "run_search", "run_searches"]
