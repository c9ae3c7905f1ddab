"""The numba machinery of the simulators, and the only package that touches numba's internals.

* :mod:`.jit` — the one compilation policy (``compiled``: cached, IEEE division), the cache
  files written safely by concurrent processes with an entry per vector path, the stale-cache
  refresh, and the one naming function of generated kernels (``kernel_name``);
* :mod:`.vecmath` — ``sin``, ``cos``, ``atan2``, ... that LLVM vectorises (glibc's libmvec), and
  the vector path of this process;
* :mod:`.intrinsics` — LLVM-level helpers the lane loops need (fixed shapes, non-aliasing
  per-lane helpers, the RK4 stage operations on register tuples);
* :mod:`.integrate` — the one RK4 step (MSS ``rk4``);
* :mod:`.lockstep` — the closed-loop skeleton every vessel's step runs in;
* :mod:`.logs` — the layouts of the full and the lean logs.

The rest of the package imports from here only what it needs to know about compiled code:

>>> from pytest_wpgen.vessels.kernel import compiled, vector_path, supported_paths   # doctest: +SKIP
"""

from __future__ import annotations

from .jit import compiled, is_cached, refresh_stale_cache
from .vecmath import supported_paths, vector_path, vector_width

__all__ = ["compiled", "is_cached", "refresh_stale_cache", "vector_path", "vector_width", "supported_paths"]



