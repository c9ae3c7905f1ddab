"""``@wpgen.search(...)``: make a test function an oracle over generated cases.

The decorator validates its arguments when the test module is imported (a bad
argument is a collection error naming it), wraps the function in the test pytest
runs - as Hypothesis' ``@given`` does - and attaches a ``wpgen_search`` pytest mark
carrying a :class:`SearchSpec`.  pytest calls the wrapper through its own machinery
(fixtures, warnings filters, ``-W error``, its return-value and async checks, other
plugins' ``pytest_pyfunc_call``); the wrapper runs the search and calls the user's
function once per case (:func:`pytest_wpgen.plugin.hooks.run_marked_test`).  pytest is
imported only when the decorator is applied, i.e. inside a test module: the core
package never imports it.
"""

from __future__ import annotations

import functools
import inspect
from dataclasses import dataclass
from typing import Any, Callable

from ..engine import approaches
from ..validation import integer
from .tracebacks import without_lineless_entries

__all__ = ["SearchSpec", "search", "oracle_of", "CASE_SELECTIONS", "MARK_NAME"]

MARK_NAME = "wpgen_search"
CASE_SELECTIONS = ("front", "unstable", "all")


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
        from .. import vessels

        return vessels.get(self.vessel) if isinstance(self.vessel, str) else self.vessel

    def __post_init__(self):
        from .. import vessels

        if isinstance(self.vessel, str):
            if self.vessel not in vessels.names():
                raise ValueError(f"@wpgen.search: unknown vessel {self.vessel!r}; known vessels: "
                                 f"{', '.join(vessels.names())}")
        elif vessels.is_vessel(self.vessel):
            try:
                vessels.check_vessel(self.vessel)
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
    function takes a ``case`` argument (:class:`~pytest_wpgen.testing.case.CaseUnderTest`).
    """
    spec = SearchSpec(vessel=vessel, strategy=strategy, budget=budget, pop_size=pop_size, seed=seed,
                      cases=cases, max_cases=max_cases)

    def decorate(function: Any) -> Any:
        import pytest

        if not callable(function):
            raise TypeError("@wpgen.search(...) decorates a test function")
        mark = getattr(pytest.mark, MARK_NAME)(spec)
        if oracle_of(function) is not None:      # stacked markers: one test, one search per marker
            return mark(function)
        return mark(_searching_test(function))

    return decorate


def oracle_of(test: Any) -> Callable | None:
    """The user's function inside a test that ``@wpgen.search`` made (None for any other)."""
    return getattr(test, "_wpgen_oracle", None)


def _searching_test(oracle: Callable) -> Callable:
    """The test pytest runs for ``oracle``: the same fixtures, plus pytest's ``request`` (for
    the item being run), calling the oracle once per case and returning None."""
    signature = inspect.signature(oracle)
    parameters = list(signature.parameters.values())
    added_request = "request" not in signature.parameters
    if added_request:
        position = next((i for i, p in enumerate(parameters) if p.kind is inspect.Parameter.VAR_KEYWORD),
                        len(parameters))
        parameters.insert(position, inspect.Parameter("request", inspect.Parameter.KEYWORD_ONLY))

    @functools.wraps(oracle)
    def searching_test(*args: Any, **kwargs: Any) -> None:
        __tracebackhide__ = True              # a failure's traceback starts in the user's function
        from .hooks import run_marked_test

        request = kwargs.pop("request") if added_request else kwargs["request"]
        try:
            run_marked_test(request.node, oracle, args, kwargs)
        except BaseException as error:         # a timeout's alarm may land on a line-less instruction
            without_lineless_entries(error)
            raise

    # inspect and pytest read this signature (``__wrapped__`` still gives the test's file and line)
    searching_test.__signature__ = signature.replace(parameters=parameters)
    searching_test._wpgen_oracle = oracle
    return searching_test
