"""A time limit on one call, by ``SIGALRM``, that leaves an outer limit (pytest-timeout's) working.

:func:`time_limit` raises :class:`CaseTimeout` in the calling (main) thread when the
call runs longer than ``seconds``.  An interval timer another tool set before (the
``signal`` method of pytest-timeout arms one for the whole test) keeps its deadline:
when it is due first ours is not armed at all, otherwise its handler and remaining
time are put back when the call returns.

Time spent compiling (numba's compiler lock held by this thread) or importing (the
import lock held) is not the limited code's own: a limit that runs out there waits until
it is done (re-armed every :data:`DEFER_SECONDS`).  An exception thrown into numba's
compiler or a half-done import would break them (under Python 3.13 a simulation's first
call failed with "generator raised StopIteration"), and the next call would compile again.
"""

from __future__ import annotations

import _imp
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["CaseTimeout", "time_limit", "supported", "timer_armed", "outer_deadline_passed"]


#: Seconds between two looks at whether the compiling or importing that holds up a due limit is done.
DEFER_SECONDS = 0.1


class CaseTimeout(Exception):
    """A simulation or the oracle ran longer than its per-case time limit."""


def _compiling_or_importing() -> bool:
    """Whether this thread is inside numba's compiler or an import (not the limited code itself)."""
    lock = getattr(sys.modules.get("numba.core.compiler_lock"), "global_compiler_lock", None)
    return bool(lock is not None and lock.is_locked()) or _imp.lock_held()


def supported() -> bool:
    """Whether this platform and thread can interrupt a call (``SIGALRM`` in the main thread)."""
    return hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()


def timer_armed() -> bool:
    """Whether an interval timer (e.g. pytest-timeout's ``signal`` method) is counting down now."""
    return hasattr(signal, "getitimer") and signal.getitimer(signal.ITIMER_REAL)[0] > 0.0


def outer_deadline_passed(armed_before: bool) -> bool:
    """Whether an interval timer armed before (``armed_before``) has run out since."""
    return armed_before and hasattr(signal, "getitimer") and signal.getitimer(signal.ITIMER_REAL)[0] == 0.0


@contextmanager
def time_limit(seconds: float | None, message: str) -> Iterator[None]:
    """Raise ``CaseTimeout(message)`` inside the block once it ran ``seconds`` (None: no limit)."""
    if seconds is None or not supported():
        yield
        return
    outer_remaining, outer_interval = signal.getitimer(signal.ITIMER_REAL)
    if outer_remaining and outer_remaining <= seconds:
        yield                                   # the outer limit comes first: leave it alone
        return
    started = time.monotonic()

    def expired(signum, frame):
        __tracebackhide__ = True                # pytest: show the user's frame, not this one
        if _compiling_or_importing():
            signal.setitimer(signal.ITIMER_REAL, DEFER_SECONDS)
            return
        raise CaseTimeout(message)

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        if outer_remaining:
            left = outer_remaining - (time.monotonic() - started)
            signal.setitimer(signal.ITIMER_REAL, max(left, 1e-6), outer_interval)
