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

    vessel: Any                       # a registered vessel name, or a vessel instance
    strategy: str | None = None
    budget: int | None = None
    pop_size: int | None = None
    seed: int | None = None
    cases: str = "front"
    max_cases: int | None = None

    @property
    def vessel_name(self) -> str:
        """The vessel's name, whether the marker was given a name or an instance."""
        return self.vessel if isinstance(self.vessel, str) else self.vessel.name

    def resolve_vessel(self) -> Any:
        """The vessel to search (a new instance for a registered name; the instance given otherwise)."""
        from . import vessels

        return vessels.get(self.vessel) if isinstance(self.vessel, str) else self.vessel

    def __post_init__(self):
        from . import vessels

        if isinstance(self.vessel, str):
            if self.vessel not in vessels.names():
                raise ValueError(f"@wpgen.search: unknown vessel {self.vessel!r}; known vessels: "
                                 f"{', '.join(vessels.names())}")
        elif vessels.is_vessel(self.vessel):
            try:
                vessels.contract.check_vessel(self.vessel)
            except vessels.VesselContractError as exc:
                raise ValueError(f"@wpgen.search: {exc}") from None
        else:
            raise ValueError(f"@wpgen.search: vessel must be a registered vessel name or a vessel instance; "
                             f"got {self.vessel!r}")
        if self.strategy is not None and self.strategy not in approaches.names():
            raise ValueError(f"@wpgen.search: unknown strategy {self.strategy!r}; "
                             f"choose one of {', '.join(approaches.names())}")
        for name, minimum in (("budget", 1), ("pop_size", 2), ("max_cases", 1), ("seed", 0)):
            if getattr(self, name) is not None:
                integer(f"@wpgen.search: {name}", getattr(self, name), minimum)
        if self.cases not in CASE_SELECTIONS:
            raise ValueError(f"@wpgen.search: cases must be one of {', '.join(CASE_SELECTIONS)}; got {self.cases!r}")


def search(vessel: Any, *, strategy: str | None = None, budget: int | None = None, pop_size: int | None = None,
           seed: int | None = None, cases: str = "front", max_cases: int | None = None) -> Callable:
    """Run a WPgen search on ``vessel`` and call the decorated test once per selected case.

    ``vessel`` is a registered name (``vessels.names()``) or a vessel instance (e.g. your
    own :class:`~pytest_wpgen.vessels.SimulatedVessel`, picklable for worker processes).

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
