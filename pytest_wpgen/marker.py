"""``@wpgen.search(...)``: mark a test function as an oracle over generated cases.

The decorator validates its arguments when the test module is imported (a bad
argument is a collection error naming it) and attaches a ``wpgen_search`` pytest
mark carrying a :class:`SearchSpec`.  pytest is imported only when the decorator is
applied, i.e. inside a test module: the core package never imports it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from . import approaches
from .validation import integer

__all__ = ["SearchSpec", "search", "CASE_SELECTIONS", "STRATEGIES", "MARK_NAME"]

MARK_NAME = "wpgen_search"
CASE_SELECTIONS = ("front", "unstable", "all")
STRATEGIES = approaches.STRATEGIES


@dataclass(frozen=True)
class SearchSpec:
    """What a ``@wpgen.search`` test asked for; None means "take the option/ini/default"."""

    vessel: str
    strategy: str | None = None
    budget: int | None = None
    pop_size: int | None = None
    seed: int | None = None
    cases: str = "front"
    max_cases: int | None = None

    def __post_init__(self):
        from . import vessels

        if self.vessel not in vessels.names():
            raise ValueError(f"@wpgen.search: unknown vessel {self.vessel!r}; known vessels: "
                             f"{', '.join(vessels.names())}")
        if self.strategy is not None and self.strategy not in approaches.names():
            raise ValueError(f"@wpgen.search: unknown strategy {self.strategy!r}; "
                             f"choose one of {', '.join(approaches.names())}")
        for name, minimum in (("budget", 1), ("pop_size", 2), ("max_cases", 1), ("seed", 0)):
            if getattr(self, name) is not None:
                integer(f"@wpgen.search: {name}", getattr(self, name), minimum)
        if self.cases not in CASE_SELECTIONS:
            raise ValueError(f"@wpgen.search: cases must be one of {', '.join(CASE_SELECTIONS)}; got {self.cases!r}")


def search(vessel: str, *, strategy: str | None = None, budget: int | None = None, pop_size: int | None = None,
           seed: int | None = None, cases: str = "front", max_cases: int | None = None) -> Callable:
    """Run a WPgen search on ``vessel`` and call the decorated test once per selected case.

    ``cases``: ``"front"`` (the Pareto front, default), ``"unstable"`` (every case with an
    unstable leg) or ``"all"``; ``max_cases`` caps how many are checked (closest to the plan
    first).  ``strategy``, ``budget``, ``pop_size`` and ``seed`` default to the
    ``--wpgen-*`` options / ini settings; ``--wpgen-budget``, ``--wpgen-seed`` and
    ``--wpgen-strategy`` given on the command line override the marker.  The test
    function takes a ``case`` argument (:class:`~pytest_wpgen.case.CaseUnderTest`).
    """
    spec = SearchSpec(vessel=vessel, strategy=strategy, budget=budget, pop_size=pop_size, seed=seed,
                      cases=cases, max_cases=max_cases)

    def decorate(function: Any) -> Any:
        import pytest

        if not callable(function):
            raise TypeError("@wpgen.search(...) decorates a test function")
        return getattr(pytest.mark, MARK_NAME)(spec)(function)

    return decorate
