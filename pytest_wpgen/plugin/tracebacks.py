"""Tracebacks that pytest can always report.

CPython (3.11 and later) executes some instructions that belong to no source line: the
jump back of a ``for`` loop whose body ends in ``continue`` is one (``dis`` finds 42 in this
package under 3.11).  An asynchronous exception raised there -- pytest-timeout's ``signal``
method, a ``KeyboardInterrupt`` -- has a traceback entry whose ``tb_lineno`` is None, and
pytest's failure report computes ``lineno - 1`` on it: ``TypeError``, an INTERNALERROR, and the
marked test's report is lost.  Where the alarm lands is chance, so a marked test's exception
leaves the test only after :func:`without_lineless_entries`.
"""

from __future__ import annotations

from types import TracebackType

__all__ = ["without_lineless_entries"]


def without_lineless_entries(error: BaseException) -> BaseException:
    """``error`` with every traceback entry that names no source line taken out of its
    traceback and those of its causes and contexts (in place; returns ``error``).

    The entry's caller and callee stay linked, so the report still goes from the test to
    the frame that raised; only a frame that has no line to show is left out.
    """
    seen: set[int] = set()
    pending: list[BaseException | None] = [error]
    while pending:
        current = pending.pop()
        if current is None or id(current) in seen:
            continue
        seen.add(id(current))
        current.__traceback__ = _lined(current.__traceback__)
        pending.extend((current.__cause__, current.__context__))
    return error


def _lined(traceback: TracebackType | None) -> TracebackType | None:
    """The chain of ``traceback`` without its entries whose ``tb_lineno`` is None."""
    head: TracebackType | None = None
    last: TracebackType | None = None
    entry = traceback
    while entry is not None:
        following = entry.tb_next
        if entry.tb_lineno is not None:
            if last is None:
                head = entry
            else:
                last.tb_next = entry
            last = entry
        entry = following
    if last is not None:
        last.tb_next = None
    return head
