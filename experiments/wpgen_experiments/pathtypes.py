"""RQ3 metrics over the path types of a Pareto front.

A case's *path type* is the tuple of its N - 1 sub-path (leg) classes, each
``"stable"``, ``"unstable"`` or ``"missing"``.  Per run the paper reports

* the share of stable / unstable / missing sub-paths among all sub-paths of
  all solutions on the front (:func:`subpath_shares`), and
* the number of distinct path types on the front as a percentage of the
  paper's count of possible types, ``2**(N-1) + 2*(N-2)`` (:func:`max_path_types`,
  :func:`unique_path_percentage`),

each then averaged over the runs of an approach.

Note on the count: our classifier marks every leg after the first unreached
waypoint as missing, so the reachable types are a stable/unstable prefix
followed by missing legs, ``2**N - 1`` of them; the paper's denominator is used
as specified, so a percentage above 100 is possible in principle.

>>> max_path_types(6), max_path_types(7)
(40, 74)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["LEG_CLASSES", "PATH_CATEGORIES", "SubpathShares", "max_path_types", "subpath_shares",
           "unique_path_percentage", "mean_shares", "path_category", "short_path_type", "typical_case"]

#: The sub-path classes, in the order of the paper's table.
LEG_CLASSES = ("stable", "unstable", "missing")


def max_path_types(n_waypoints: int) -> int:
    """The paper's number of possible path types of an N-waypoint plan, ``2**(N-1) + 2*(N-2)``."""
    n = int(n_waypoints)
    if n < 2:
        raise ValueError(f"a plan needs at least 2 waypoints; got {n}")
    return 2 ** (n - 1) + 2 * (n - 2)


@dataclass(frozen=True)
class SubpathShares:
    """Percentages (0-100) of stable / unstable / missing sub-paths; they sum to 100."""

    stable: float
    unstable: float
    missing: float

    def as_tuple(self) -> tuple[float, float, float]:
        """``(stable, unstable, missing)``."""
        return (self.stable, self.unstable, self.missing)


def _check(path_types: Sequence[Sequence[str]]) -> list[tuple[str, ...]]:
    types = [tuple(t) for t in path_types]
    if not types:
        raise ValueError("the front is empty: no path types to count")
    bad = sorted({c for t in types for c in t if c not in LEG_CLASSES})
    if bad:
        raise ValueError(f"unknown sub-path class(es) {bad}; known: {', '.join(LEG_CLASSES)}")
    return types


def subpath_shares(path_types: Sequence[Sequence[str]]) -> SubpathShares:
    """Shares of the classes among all sub-paths of all ``path_types`` (one per front solution)."""
    types = _check(path_types)
    legs = [c for t in types for c in t]
    if not legs:
        raise ValueError("the path types have no sub-paths")
    n = len(legs)
    return SubpathShares(*(100.0 * legs.count(c) / n for c in LEG_CLASSES))


def unique_path_percentage(path_types: Sequence[Sequence[str]], n_waypoints: int) -> float:
    """Distinct path types among ``path_types`` as a percentage of :func:`max_path_types`."""
    types = _check(path_types)
    return 100.0 * len(set(types)) / max_path_types(n_waypoints)


def mean_shares(shares: Sequence[SubpathShares]) -> SubpathShares:
    """The per-class mean of several runs' shares (the paper's "average across runs")."""
    if not shares:
        raise ValueError("no runs to average")
    m = np.mean([s.as_tuple() for s in shares], axis=0)
    return SubpathShares(float(m[0]), float(m[1]), float(m[2]))


# ---- typical cases (for pictures) ---------------------------------------------------------
#: Categories of whole paths, for picking example cases.
PATH_CATEGORIES = ("stable", "unstable", "missing")


def path_category(path_type: Sequence[str]) -> str:
    """``"missing"`` if any sub-path is missing, else ``"unstable"`` if any is unstable, else ``"stable"``."""
    types = _check([path_type])[0]
    if "missing" in types:
        return "missing"
    if "unstable" in types:
        return "unstable"
    return "stable"


def short_path_type(path_type: Sequence[str]) -> str:
    """``("stable", "unstable", "missing")`` -> ``"SUM"``."""
    return "".join(c[0].upper() for c in path_type)


def typical_case(cases: Sequence, category: str):
    """A typical case of ``category`` among ``cases`` (objects with leg_classes and unstable), or None.

    Typical: of the most frequent path type in the category (ties: the first in
    sorted order), the case with the median fit_unstable (the lower middle one;
    ties by position in ``cases``).  Deterministic.
    """
    if category not in PATH_CATEGORIES:
        raise ValueError(f"unknown path category {category!r}; known: {', '.join(PATH_CATEGORIES)}")
    members = [c for c in cases if path_category(c.leg_classes) == category]
    if not members:
        return None
    counts: dict[tuple[str, ...], int] = {}
    for c in members:
        counts[tuple(c.leg_classes)] = counts.get(tuple(c.leg_classes), 0) + 1
    best = max(counts.values())
    common = min(t for t, n in counts.items() if n == best)
    chosen = [c for c in members if tuple(c.leg_classes) == common]
    order = sorted(range(len(chosen)), key=lambda i: (chosen[i].unstable, i))
    return chosen[order[(len(order) - 1) // 2]]
