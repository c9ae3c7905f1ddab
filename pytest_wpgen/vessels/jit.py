"""The one compilation policy of the simulators' hot code.

``compiled`` is ``numba.njit`` with

* ``cache=True``: compile once per machine, not once per process;
* ``error_model="numpy"``: IEEE semantics for float division (inf/nan instead of
  ``ZeroDivisionError``).  A closed loop must never raise from inside compiled
  code: a run that produces a non-finite state is stopped and reported as
  diverged by its caller.  It also removes a zero test from every division.
"""

from __future__ import annotations

from numba import njit

__all__ = ["compiled"]


def compiled(function=None, **options):
    """Decorator: compile ``function`` with the project's numba options."""
    options = {"cache": True, "error_model": "numpy", **options}
    if function is None:
        return lambda f: njit(**options)(f)
    return njit(**options)(function)
