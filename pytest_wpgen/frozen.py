"""Arrays that user code cannot make writable again.

``a.setflags(write=False)`` is a request anyone may take back with
``a.setflags(write=True)``: numpy grants it while the memory's final owner is a
writable array.  An array whose memory is exported through a *read-only* buffer
(``memoryview(...).toreadonly()``) cannot be made writable: numpy asks that buffer
for write access, and it refuses.  Every array pytest-wpgen hands to a user's oracle -
waypoints, a plan, a trajectory's signals - is such an array (or a view of one), so
that no test can change what the next test, the example database or a recording sees.

No data is copied for a C-contiguous array: the read-only buffer exports the same
memory, which only pytest-wpgen holds otherwise.  (Code that digs the exporter out of
``a.base.obj`` on purpose could still write; this guards against an oracle that
"just" lifts the flag, as ctypes would against anything.)
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["frozen", "is_frozen"]


def is_frozen(array: np.ndarray) -> bool:
    """Whether ``setflags(write=True)`` is refused for ``array`` (and so for any view of it)."""
    probe = array.view()
    try:
        probe.setflags(write=True)
    except ValueError:
        return True
    return False


def frozen(values: Any, dtype: Any = None) -> np.ndarray:
    """``values`` (as ``dtype``) as an array that ``setflags(write=True)`` cannot make writable.

    A view of memory that is frozen already stays a view; any other array is made
    C-contiguous (a copy only if it is not) and exported read-only, without a copy.
    """
    array = np.asarray(values, dtype=dtype)
    if is_frozen(array):
        view = array.view()
        view.setflags(write=False)
        return view
    array = np.ascontiguousarray(array)
    if array.size == 0:
        return np.frombuffer(b"", dtype=array.dtype).reshape(array.shape)
    return np.frombuffer(memoryview(array.reshape(-1)).toreadonly(), dtype=array.dtype).reshape(array.shape)
