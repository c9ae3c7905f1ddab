"""The one compilation policy of the simulators' hot code.

``compiled`` is ``numba.njit`` with

* ``cache=True``: compile once per machine, not once per process;
* ``error_model="numpy"``: IEEE semantics for float division (inf/nan instead of
  ``ZeroDivisionError``).  A closed loop must never raise from inside compiled
  code: a run that produces a non-finite state is stopped and reported as
  diverged by its caller.  It also removes a zero test from every division.
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path

import numba
from numba import njit

__all__ = ["compiled", "refresh_stale_cache"]


def compiled(function=None, **options):
    """Decorator: compile ``function`` with the project's numba options.

    The first use in a process first refreshes a stale cache (:func:`refresh_stale_cache`),
    before numba can load any cached machine code: the refresh happens when the
    simulators are first needed, never when pytest merely loads the plugin.
    """
    _refresh_once()
    options = {"cache": True, "error_model": "numpy", **options}
    if function is None:
        return lambda f: njit(**options)(f)
    return njit(**options)(function)


@functools.cache
def _refresh_once() -> bool:
    return refresh_stale_cache()


def refresh_stale_cache(package_dir: str | os.PathLike | None = None) -> bool:
    """Drop numba's cached machine code of the simulators when any of their sources changed.

    numba invalidates a cached function only when *its own* source file changes, not
    when a compiled function it calls (in another module) does: after editing, say,
    ``guidance.py``, a cached closed loop in ``mariner.py`` would silently keep the old
    guidance.  This keeps a digest of every ``vessels/*.py`` source (with the numba
    version and the vector path of :mod:`.vecmath`) next to the in-tree cache and
    clears the cache when it differs.  Returns True when the cache was cleared.  Nothing is done under ``NUMBA_CACHE_DIR`` (a
    cache you manage yourself) or when the folder is not writable.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False
    from .vecmath import vector_path

    folder = Path(package_dir) if package_dir is not None else Path(__file__).resolve().parent
    digest = hashlib.sha256(numba.__version__.encode())
    digest.update(f"vecmath={vector_path()}".encode())     # kernels differ per vector path
    for source in sorted(folder.glob("*.py")):
        digest.update(source.name.encode())
        digest.update(source.read_bytes())
    stamp = folder / "__pycache__" / "wpgen-kernels.sha256"
    if stamp.exists() and stamp.read_text().strip() == digest.hexdigest():
        return False
    try:
        stamp.parent.mkdir(exist_ok=True)
        for cached in list(stamp.parent.glob("*.nbi")) + list(stamp.parent.glob("*.nbc")):
            cached.unlink(missing_ok=True)
        stamp.write_text(digest.hexdigest())
    except OSError:
        return False
    return True
