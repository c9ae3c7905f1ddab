"""Hypothesis strategies for property-testing your own monitors and oracles.

>>> from hypothesis import given
>>> from pytest_wpgen import vessels
>>> from pytest_wpgen.strategies import waypoint_sets
>>> @given(waypoint_sets(vessels.get("mariner")))
... def test_my_monitor_never_crashes(waypoints): ...

Drawn sets are feasible points of the vessel's search space (the same box of
+-delta around the plan, depth in [0, max_depth], consecutive waypoints at least
``min_wp_distance`` apart) and shrink towards the plan itself.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import strategies as st

from .engine import SearchSpace
from .waypoints import Waypoints

__all__ = ["waypoint_sets"]


def waypoint_sets(vessel: Any, plan: Any = None, delta: float | None = None) -> st.SearchStrategy[Waypoints]:
    """Feasible modified waypoint sets for ``vessel`` (a Vessel or a registered name).

    ``plan`` defaults to the vessel's MSS plan, ``delta`` to its search half-width.
    Each searched coordinate is the plan's plus an offset in [-delta, delta] that
    Hypothesis shrinks towards 0, clipped to the space's bounds (depth).
    """
    if isinstance(vessel, str):
        from . import vessels

        vessel = vessels.get(vessel)
    space = SearchSpace.for_vessel(vessel, plan=plan, delta=delta)
    offsets = st.lists(st.floats(-space.delta, space.delta, allow_nan=False, allow_infinity=False),
                       min_size=space.n_var, max_size=space.n_var)

    def to_individual(values: list[float]) -> np.ndarray:
        return space.clip(space.origin + np.asarray(values))

    return (offsets.map(to_individual)
            .filter(lambda x: bool(space.feasible(x)[0]))
            .map(space.decode))
