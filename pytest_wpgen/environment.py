"""The one environment stamp recorded in every result: what produced its numbers.

Search results (``settings["versions"]``), the CI statistics files and a campaign's manifest
all record :func:`versions`.  Results are reproducible bit for bit on one *vector path* (the
width the simulators' transcendentals are vectorised at, :mod:`pytest_wpgen.vessels`), with
the numba that compiled them: both are in the stamp, beside the packages that compute the
search (numpy, scipy, pymoo) and this package's own version.
"""

from __future__ import annotations

import platform
from importlib.metadata import PackageNotFoundError, version

__all__ = ["versions"]

#: The distributions whose versions a result records, by the name it records them under.
_DISTRIBUTIONS = {"pytest_wpgen": "pytest-wpgen", "numpy": "numpy", "scipy": "scipy", "numba": "numba",
                  "pymoo": "pymoo"}


def _version_of(distribution: str) -> str:
    try:
        return version(distribution)
    except PackageNotFoundError:
        return "not installed"


def versions() -> dict[str, str]:
    """``{"pytest_wpgen", "python", "numpy", "scipy", "numba", "pymoo", "vector_path", "platform"}``."""
    from . import __version__
    from .vessels.kernel import vector_path

    stamp = {name: _version_of(dist) for name, dist in _DISTRIBUTIONS.items()}
    stamp["pytest_wpgen"] = __version__             # the imported package's, also when run from a checkout
    return {**stamp, "python": platform.python_version(), "vector_path": vector_path(),
            "platform": platform.platform()}
