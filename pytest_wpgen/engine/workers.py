"""The one reading of ``workers``: how many processes evaluate, or which Dask cluster does.

Every entry point that takes a worker count (``run_search``, ``wpgen search``,
``wpgen experiment``, the campaign backends, ``--wpgen-workers``) parses it here:

* an integer k >= 1 (or its text): k processes (1 is serial, in the calling process);
* ``"auto"``: one process per core this process may use;
* a Dask scheduler address (``tcp://host:8786``, ``host:8786``): that cluster.

and the one rule for a worker process this package starts: it ends with its parent
(:func:`end_with_parent`, the initialiser of every process pool here and in the experiments).

Imports nothing heavy: the pytest plugin uses it while parsing options.
"""

from __future__ import annotations

import os
from typing import Any

from ..validation import integer

__all__ = ["parse_workers", "is_scheduler_address", "available_cores", "end_with_parent", "AUTO"]

AUTO = "auto"


def end_with_parent() -> None:
    """In a worker process (a pool's initialiser): be sent SIGTERM when the parent dies (Linux), so
    that no worker outlives a killed pytest, ``wpgen search``, ``wpgen experiment`` or ``wpgen
    verify`` (orphaned workers kept simulating at full CPU).  The signal follows the death of the
    parent's *thread* that started the worker: a pool must be used from the thread that outlives it."""
    try:
        import ctypes
        import signal

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGTERM))           # PR_SET_PDEATHSIG
    except (OSError, AttributeError):             # not Linux: the pools' owners still end their workers
        pass


def available_cores() -> int:
    """CPU cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def is_scheduler_address(value: Any) -> bool:
    """Whether ``value`` reads as a Dask scheduler address (``proto://host:port`` or ``host:port``)."""
    if not isinstance(value, str) or not value.strip():
        return False
    text = value.strip()
    if "://" in text:
        return bool(text.split("://", 1)[1])
    host, sep, port = text.rpartition(":")
    return bool(sep and host and port.isdigit())


def parse_workers(value: Any, name: str = "workers") -> int | str:
    """``value`` as a worker count (int >= 1), ``"auto"`` or a scheduler address (str).

    ``None`` and ``""`` mean 1 (serial).  Raises ``ValueError`` naming ``name``.
    """
    if value is None or value == "":
        return 1
    if isinstance(value, str):
        text = value.strip()
        if text == AUTO:
            return AUTO
        if is_scheduler_address(text):
            return text
        if text.lstrip("+-").isdigit():
            return integer(name, text, 1, text=True)
        raise ValueError(f"{name} must be an integer, 'auto' or a Dask scheduler address "
                         f"(tcp://host:8786); got {value!r}")
    return integer(name, value, 1)
