"""The one compilation policy of the simulators' hot code.

``compiled`` is ``numba.njit`` with

* ``cache=True``: compile once per machine, not once per process, with the cache files
  written safely by concurrent processes (:class:`SerialisedCacheFile`: pytest-xdist
  workers, a process pool and a campaign's workers all compile the same kernels);
* ``error_model="numpy"``: IEEE semantics for float division (inf/nan instead of
  ``ZeroDivisionError``).  A closed loop must never raise from inside compiled
  code: a run that produces a non-finite state is stopped and reported as
  diverged by its caller.  It also removes a zero test from every division.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import itertools
import os
import re
from collections.abc import Iterable, Iterator
from pathlib import Path

import numba
from numba import njit
from numba.core.caching import IndexDataCacheFile

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: saves are not serialised there
    fcntl = None

__all__ = ["compiled", "ensure_cache_location", "is_cached", "kernel_name", "refresh_stale_cache",
           "SerialisedCacheFile"]


def compiled(function=None, **options):
    """Decorator: compile ``function`` with the project's numba options.

    The first use in a process first refreshes a stale cache (:func:`refresh_stale_cache`),
    before numba can load any cached machine code: the refresh happens when the
    simulators are first needed, never when pytest merely loads the plugin.
    """
    _refresh_once()
    _cache_location_once()
    options = {"cache": True, "error_model": "numpy", **options}
    if function is None:
        return lambda f: _serialised(njit(**options)(_named_apart(f)))
    return _serialised(njit(**options)(_named_apart(function)))


def _named_apart(function):
    """``function`` with a qualified name of its own when it is one of a factory's closures.

    numba names a compiled function's machine code after its qualified name, its
    argument types and a per-process counter.  The closures of one factory (the steps
    of ``_make_step(lean, lanes)``) share a qualified name and argument types, and two
    processes compiling two of them can give both the same counter: the cached closed
    loops of, say, a 1-lane full log and an 8-lane lean log then each hold a step under
    one symbol, and a process loading both links one loop to the other's step (a lane
    computed with another capacity and log layout: wrong results or a crash).  The suffix
    is made of the closure's values and the sources' digest, so it is the same in every
    process of one version of the package and differs between steps and between versions.
    """
    if not function.__closure__ or "<locals>" not in function.__qualname__:
        return function
    function.__qualname__ = kernel_name(function.__qualname__, closure_values(function))
    return function


def closure_values(function) -> tuple:
    """The values ``function`` (a plain function) closes over, in the order of its free variables."""
    return tuple(cell.cell_contents for cell in (function.__closure__ or ()))


def kernel_name(base: str, values: Iterable = ()) -> str:
    """The one naming rule of the kernels a factory builds: ``{base}__{values}__{sources tag}``.

    ``values`` are what tells one build apart from another (a step's closure values: its lane
    capacity, its log); numbers and strings are written as they are, anything else by its
    qualified name.  The tag is the digest of every simulator source (:func:`refresh_stale_cache`):
    a kernel cached by a process running other sources is then never looked up, nor linked.
    """
    parts = []
    for value in values:
        if isinstance(value, (bool, int, float, str)):
            parts.append(str(value))
        else:
            parts.append(getattr(getattr(value, "py_func", value), "__qualname__", type(value).__name__))
    key = re.sub(r"[^A-Za-z0-9_]", "_", "_".join(parts)) or "kernel"
    return f"{base}__{key}__{_sources_digest()[:12]}"


def _serialised(dispatcher):
    """``dispatcher`` with its cache files written by :class:`SerialisedCacheFile`."""
    cache = getattr(dispatcher, "_cache", None)
    plain = getattr(cache, "_cache_file", None)
    if type(plain) is IndexDataCacheFile:
        cache._cache_file = SerialisedCacheFile.like(plain)
    return dispatcher


@contextlib.contextmanager
def _locked(path: str) -> Iterator[None]:
    """An exclusive inter-process lock on the file ``path`` (created), held for the block."""
    if fcntl is None:  # pragma: no cover
        yield
        return
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


class SerialisedCacheFile(IndexDataCacheFile):
    """numba's cache files of one function (an index, a data file per signature), saved
    safely by concurrent processes, with an entry per vector path.

    numba saves a new signature by reading the index, taking the first free data
    file number, writing the index and then the data.  Two processes compiling two
    signatures of one function at once (two xdist workers, say) both take number 1:
    the index one writes then names the data the other wrote, and a later process
    loads machine code compiled for other argument types (a crash, or a wrong
    result).  Here a save holds a lock on ``<index>.lock`` while it re-reads the
    index, and writes the data before the index that names it, so that a reader
    never finds an entry whose data is not yet (or no longer) the entry's.

    ``variant`` joins every key: the vector path of :mod:`.vecmath`, which changes the
    machine code (the vector width, libmvec or libm) but neither the signature nor the
    CPU that numba keys entries by.  Processes on different paths (``WPGEN_VECMATH``)
    then keep separate entries side by side instead of loading each other's code.
    """

    def __init__(self, cache_path, filename_base, source_stamp, variant: str = ""):
        super().__init__(cache_path=cache_path, filename_base=filename_base, source_stamp=source_stamp)
        self._variant = variant

    @classmethod
    def like(cls, plain: IndexDataCacheFile) -> "SerialisedCacheFile":
        """The serialised cache file of the same function as numba's ``plain`` one (this process's vector path)."""
        from .vecmath import vector_path

        return cls(cache_path=plain._cache_path, filename_base=plain._index_name[: -len(".nbi")],
                   source_stamp=plain._source_stamp, variant=f"vecmath={vector_path()}")

    def load(self, key):
        return super().load((key, self._variant))

    def has(self, key) -> bool:
        """Whether the index names machine code for ``key`` on this process's vector path (nothing loaded)."""
        return (key, self._variant) in self._load_index()

    def save(self, key, data) -> None:
        key = (key, self._variant)
        with _locked(self._index_path + ".lock"):
            overloads = self._load_index()
            name = overloads.get(key)
            if name is None:
                used = set(overloads.values())
                name = next(n for n in map(self._data_name, itertools.count(1)) if n not in used)
            self._save_data(name, data)
            overloads[key] = name
            self._save_index(overloads)


def is_cached(dispatcher, args: tuple) -> bool:
    """Whether calling ``dispatcher(*args)`` loads machine code instead of compiling it: the
    signature of ``args`` is compiled in this process, or numba's cache on disk holds it.

    Only a question (nothing is compiled or loaded); numba's cache layout is private, so an
    answer it cannot give is False ("may compile"), which only makes a caller announce a
    compilation that then does not take place.
    """
    try:
        signature = tuple(dispatcher.typeof_pyval(a) for a in args)
        if signature in dispatcher.overloads:
            return True
        cache = dispatcher._cache
        key = cache._index_key(signature, dispatcher.targetctx.codegen())
        files = cache._cache_file
        return files.has(key) if isinstance(files, SerialisedCacheFile) else key in files._load_index()
    except Exception:  # noqa: BLE001 - numba's private cache API changed: say "may compile"
        return False


def _vessels_folder() -> Path:
    """The ``vessels`` package folder: every simulator source is under it (this ``kernel``, ``gnc``, the vessels)."""
    return Path(__file__).resolve().parent.parent


@functools.cache
def _sources_digest() -> str:
    """:func:`_digest_of` the package's ``vessels`` sources, once per process."""
    return _digest_of(_vessels_folder())


def _digest_of(folder: Path) -> str:
    """sha256 (hex) of numba's version and every ``*.py`` source under ``folder`` (its subpackages too)."""
    digest = hashlib.sha256(numba.__version__.encode())
    for source in sorted(folder.rglob("*.py")):
        digest.update(source.relative_to(folder).as_posix().encode())
        digest.update(source.read_bytes())
    return digest.hexdigest()


@functools.cache
def _refresh_once() -> bool:
    return refresh_stale_cache()


@functools.cache
def _cache_location_once() -> str | None:
    return ensure_cache_location()


def _probe() -> None:
    """A function of this package for asking numba where it would cache (never compiled)."""


def ensure_cache_location() -> str | None:
    """Make sure numba can cache the simulators; returns the fallback folder it was pointed to, or None.

    numba caches next to the sources (``__pycache__``) or, when the package is read-only,
    in the user's cache (``~/.cache/numba``); with both read-only (a read-only
    site-packages and ``HOME``, as in some CI containers) it raises "no locator
    available" from deep inside the first compilation.  Then the cache goes to a
    per-user folder under the temporary directory instead, with a warning saying how to
    choose one (``NUMBA_CACHE_DIR``); if even that cannot be written, the error says so.
    """
    import tempfile
    import warnings

    from numba.core import config
    from numba.core.caching import FunctionCache

    if os.environ.get("NUMBA_CACHE_DIR") or config.CACHE_DIR:
        return None
    try:
        FunctionCache(_probe)
        return None
    except RuntimeError:
        pass
    folder = Path(tempfile.gettempdir()) / f"pytest-wpgen-numba-{os.getuid() if hasattr(os, 'getuid') else 'user'}"
    try:
        folder.mkdir(mode=0o700, exist_ok=True)
        if hasattr(os, "getuid") and folder.stat().st_uid != os.getuid():
            raise OSError(f"{folder} belongs to another user")
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as exc:
        raise RuntimeError(f"numba cannot cache the compiled simulators: neither the package folder nor the "
                           f"user's cache (HOME) nor {folder} is writable ({exc}); set NUMBA_CACHE_DIR to a "
                           f"writable folder") from None
    config.CACHE_DIR = str(folder)
    warnings.warn(f"pytest-wpgen: numba cannot cache next to the package nor in the user's cache (HOME is not "
                  f"writable); caching the compiled simulators in {folder} (set NUMBA_CACHE_DIR to choose a folder)",
                  RuntimeWarning, stacklevel=2)
    return str(folder)


def refresh_stale_cache(package_dir: str | os.PathLike | None = None) -> bool:
    """Drop numba's cached machine code of the simulators when any of their sources changed.

    numba invalidates a cached function only when *its own* source file changes, not
    when a compiled function it calls (in another module) does: after editing, say,
    ``gnc/guidance.py``, a cached closed loop of ``mariner/step.py`` would silently keep the
    old guidance.  This keeps a digest of every ``vessels/**/*.py`` source (with the numba
    version) in ``vessels/__pycache__`` and clears every ``__pycache__`` under ``vessels``
    of numba's files when it differs.  The vector path of :mod:`.vecmath` is not part of
    that digest: :class:`SerialisedCacheFile` keys every entry by it, so that processes on
    different paths keep their entries side by side.
    Returns True when the cache was cleared.  Nothing is done under ``NUMBA_CACHE_DIR``
    (a cache you manage yourself) or when the folder is not writable.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False
    folder = Path(package_dir) if package_dir is not None else _vessels_folder()
    digest = _digest_of(folder)
    stamp = folder / "__pycache__" / "wpgen-kernels.sha256"
    if stamp.exists() and stamp.read_text().strip() == digest:
        return False
    try:
        stamp.parent.mkdir(exist_ok=True)
        for cached in [*folder.rglob("__pycache__/*.nbi"), *folder.rglob("__pycache__/*.nbc")]:
            cached.unlink(missing_ok=True)
        stamp.write_text(digest)
    except OSError:
        return False
    return True
