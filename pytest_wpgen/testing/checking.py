"""Checking a user's oracle over generated cases (the plugin's core, free of pytest).

An *oracle* is the user's test function applied to one case; it passes when it
returns, and fails when it raises.  Every exception inside the oracle counts as a
failure of that case (the search is never re-run per case).
"""

from __future__ import annotations

import inspect
import shlex
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from .case import CaseUnderTest, waypoints_literal
from ..engine.timelimit import time_limit
from .describe import NUMBERING, missed_waypoint, waypoint_offsets

__all__ = ["CaseFailure", "CaseSkip", "check_case", "check_cases", "select_cases", "closest_failure", "failure_note"]


@dataclass(frozen=True)
class CaseFailure:
    """A case on which the oracle raised ``error``."""

    case: CaseUnderTest
    error: BaseException


def select_cases(result: Any, selection: str, max_cases: int | None = None) -> list[tuple[int, Any]]:
    """``(evaluation index, case)`` pairs of ``result`` chosen by ``selection``.

    ``"front"``: the Pareto front; ``"unstable"``: every case with an unstable leg;
    ``"all"``: every evaluated case.  Duplicated waypoint sets are checked once.  With
    ``max_cases`` only the cases closest to the plan (smallest fit_distWPs) are kept.
    """
    index_of = {id(c): i for i, c in enumerate(result.cases)}
    if selection == "front":
        chosen = list(result.front)
    elif selection == "unstable":
        unclassified = sum(not c.leg_classes for c in result.cases)
        if unclassified:
            raise ValueError(f"selection 'unstable' needs every case's leg classes, but {unclassified} of the "
                             f"{len(result.cases)} cases have none (the search ran with classify_cases='front' "
                             f"or 'none'); search with classify_cases='all'")
        chosen = [c for c in result.cases if "unstable" in c.leg_classes]
    elif selection == "all":
        chosen = list(result.cases)
    else:
        raise ValueError(f"unknown case selection {selection!r}; choose front, unstable or all")
    seen, unique = set(), []
    for c in chosen:
        key = c.waypoints
        if key not in seen:
            seen.add(key)
            unique.append((index_of.get(id(c), -1), c))
    if max_cases is not None:
        unique = sorted(unique, key=lambda pair: pair[1].dist)[:max_cases]
    return unique


@dataclass(frozen=True)
class CaseSkip:
    """A case on which the oracle skipped itself (``pytest.skip``): neither passed nor failed."""

    case: CaseUnderTest
    reason: str


def check_case(oracle: Callable[[CaseUnderTest], Any], case: CaseUnderTest, *,
               failure_types: tuple[type[BaseException], ...] = (),
               skip_types: tuple[type[BaseException], ...] = (),
               timeout: float | None = None, timeout_message: str = "") -> CaseFailure | CaseSkip | None:
    """Call ``oracle`` on one case: None when it passed, else the failure or the skip.

    A failure is any ``Exception`` or one of ``failure_types``; a skip one of
    ``skip_types``.  An oracle that returns an awaitable (an ``async def`` test) has
    not checked anything: that is a failure, never a pass; so is one that returns anything
    but None (``return case.dist < 0.5`` checks nothing), as under Hypothesis' ``@given``.
    ``timeout`` (s) fails a
    case that runs longer with :class:`~pytest_wpgen.engine.timelimit.CaseTimeout`.
    """
    __tracebackhide__ = True                  # pytest: the traceback starts in the oracle
    try:
        with time_limit(timeout, timeout_message):
            outcome = oracle(case)
        if inspect.isawaitable(outcome):
            if hasattr(outcome, "close"):
                outcome.close()                 # no "never awaited" warning: the failure says it
            raise TypeError("the test returned an awaitable (an async def test?): it was never awaited, "
                            "so nothing was checked; write a synchronous test")
        if outcome is not None:
            raise TypeError(f"the test returned {_short_repr(outcome)} instead of None: an oracle checks a "
                            f"case by asserting or raising, and a returned value is never looked at "
                            f"(write 'assert ...' where you wrote 'return ...')")
    except skip_types as skip:
        return CaseSkip(case, str(getattr(skip, "msg", skip)))
    except (Exception, *failure_types) as error:
        return CaseFailure(case, error)
    return None


def _short_repr(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def check_cases(oracle: Callable[[CaseUnderTest], Any], cases: Sequence[CaseUnderTest],
                failure_types: tuple[type[BaseException], ...] = (),
                on_checked: Callable[[int, int], Any] | None = None) -> list[CaseFailure]:
    """Call ``oracle`` on every case; collect the failures (``Exception`` and ``failure_types``).

    ``on_checked(i, n_failures)`` is called after the i-th case (1-based).
    """
    failures = []
    for i, case in enumerate(cases, start=1):
        outcome = check_case(oracle, case, failure_types=failure_types)
        if isinstance(outcome, CaseFailure):
            failures.append(outcome)
        if on_checked is not None:
            on_checked(i, len(failures))
    return failures


def closest_failure(failures: Sequence[CaseFailure]) -> CaseFailure:
    """The failure whose case is closest to the plan (smallest fit_distWPs); replayed first on ties."""
    return min(failures, key=lambda f: (f.case.dist, not f.case.replayed))


def failure_note(failures: Sequence[CaseFailure], n_checked: int, *, test_id: str, settings: str,
                 recording: str | None, recording_problem: str | None = None,
                 recordings: Sequence[tuple[str, str]] = (), shrinking: str | None = None,
                 n_skipped: int = 0, approach: Any = None) -> str:
    """wpgen's report of a failed test: counts, the minimal failing change (or the closest failing
    case) with each moved waypoint's offset, the literal that rebuilds it, and where to look.

    ``failures`` are the checked cases' failures and the minimal failing change (if any);
    ``recordings`` are (path, what it shows) pairs (paths as the tester should read them, e.g.
    relative to the rootdir), ``recording`` the closest case's when ``recordings`` is empty;
    ``shrinking`` says why no minimal failing change is reported (could not shrink, switched off);
    ``n_skipped`` cases on which the oracle skipped itself; ``approach`` how close the reported case
    came to the waypoint it missed (an :class:`~pytest_wpgen.oracles.Approach`), or None.
    The literal is rounded to the millimetre (the example database keeps the exact values).
    """
    worst = closest_failure(failures)
    case = worst.case
    shrunk = [f for f in failures if f.case.shrunk_from is not None]
    checked_failures = len(failures) - len(shrunk)
    skipped = f", {n_skipped} skipped" if n_skipped else ""
    lines = [f"wpgen: {checked_failures} of {n_checked} checked cases failed{skipped} ({settings})."]
    if case.shrunk_from is not None:
        lines.append(f"Minimal failing change: {case.shrunk_from.label} shrunk from fit_distWPs = "
                     f"{case.shrunk_from.dist:.1f} m to {case.dist:.1f} m ({NUMBERING}):")
    else:
        lines.append(f"Closest failing case: {case.label}, fit_distWPs = {case.dist:.1f} m ({NUMBERING}):")
    offsets = waypoint_offsets(case.plan, case.waypoints)
    lines += [f"    {o.describe()}" for o in offsets] or ["    no waypoint moved: the plan itself fails"]
    missed = missed_waypoint(case.leg_classes)
    lines.append(f"  fit_unstable = {case.unstable:.4g}; leg classes: "
                 + ", ".join(f"{i + 1} {c}" for i, c in enumerate(case.leg_classes))
                 + (f"; missed WP {missed}" if missed is not None else ""))
    if approach is not None:
        lines.append(f"  {approach.describe()}")
    lines.append(f"  waypoints = {waypoints_literal(case.waypoints, decimals=3)}")
    if case.shrunk_from is None and shrinking:
        lines.append(shrinking)
    shown = list(recordings) or ([(recording, case.label)] if recording else [])
    if len(shown) == 1:
        lines.append(f"Recording: {shown[0][0]} ({shown[0][1]})")
    elif shown:
        lines.append("Recordings:")
        lines += [f"    {path} ({what})" for path, what in shown]
    if shown:
        lines.append(f"Open {'it' if len(shown) == 1 else 'one'} with: rerun {shlex.quote(str(shown[0][0]))}")
    if recording_problem:
        lines.append(f"Recording not written: {recording_problem}")
    lines.append(f"Failing cases are stored and replayed first: pytest {shlex.quote(str(test_id))}")
    return "\n".join(lines)
