"""How close a run came to a waypoint it never reached.

A vessel switches to the next waypoint when it comes within its switching distance R_switch of
it (the AUVs: a sphere of acceptance of radius R_switch in 3-D; the Mariner: an along-track
distance, drawn as a circle).  When it misses one, the question is *by how much*: the closest
approach, its time, and for an AUV the depth it reached against the waypoint's depth and the
vessel's depth rating.  Positions NED (x north, y east, z down), metres; times in seconds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Approach", "closest_approach", "depth_rating"]


def depth_rating(vessel: Any) -> float | None:
    """The depth rating (m) of ``vessel``'s class (the Remus 100's 100 m), or None.  The class's, not
    the instance's: a profile that searches beyond the rating lifts the instance's limit."""
    rating = getattr(type(vessel), "max_depth", None)
    if rating is None:
        rating = getattr(vessel, "max_depth", None)
    return None if rating is None else float(rating)


@dataclass(frozen=True)
class Approach:
    """The closest approach of a run to waypoint ``waypoint`` (1-based), on the leg that ends there.

    distance : closest distance to the waypoint (m; 3-D for a 3-D plan, horizontal for a 2-D one).
    time : when it came closest (s); ``leg`` the leg it was on then (1-based).
    r_switch : the switching distance (m), or None when not known.
    depth_reached : the deepest z on that leg (m, down), for a 3-D plan; ``target_depth`` the
        waypoint's depth (m, down); ``rating`` the vessel's depth rating (m), or None.
    """

    waypoint: int
    distance: float
    time: float
    leg: int
    r_switch: float | None = None
    depth_reached: float | None = None
    target_depth: float | None = None
    rating: float | None = None

    @property
    def beyond_rating(self) -> bool:
        """Whether the vessel went deeper than its depth rating."""
        return self.rating is not None and self.depth_reached is not None and self.depth_reached > self.rating

    def describe(self) -> str:
        """E.g. ``"closest approach to WP2: 1512.3 m at t = 410.2 s (R_switch 5 m); deepest 1603.1 m
        against a target of 90.0 m (rating 100 m: beyond it)"``."""
        against = f" (R_switch {self.r_switch:g} m)" if self.r_switch is not None else ""
        text = f"closest approach to WP{self.waypoint}: {self.distance:.1f} m at t = {self.time:.1f} s{against}"
        if self.depth_reached is not None:
            text += f"; deepest {self.depth_reached:.1f} m against a target depth of {self.target_depth:.1f} m"
            if self.rating is not None:
                text += f" (depth rating {self.rating:g} m" + (": beyond it)" if self.beyond_rating else ")")
        return text


def closest_approach(trajectory: Any, waypoint: int, *, r_switch: float | None = None,
                     rating: float | None = None) -> Approach:
    """The closest approach of ``trajectory`` (a :class:`~pytest_wpgen.vessels.Trajectory`) to
    waypoint ``waypoint`` (1-based, 2..N), over the samples of the leg that ends there (every
    sample when the run never started that leg).  A ``ValueError`` names a waypoint the plan
    does not have or a run without samples."""
    points = np.asarray(trajectory.waypoints.array, dtype=float)
    n = points.shape[0]
    if isinstance(waypoint, bool) or not 2 <= int(waypoint) <= n:
        raise ValueError(f"waypoint must be one of WP2..WP{n} (WP1 is the start); got {waypoint!r}")
    waypoint = int(waypoint)
    t = np.asarray(trajectory.t, dtype=float)
    if t.size == 0:
        raise ValueError("the run has no samples")
    leg = np.asarray(trajectory.leg)
    position = np.asarray(trajectory.position, dtype=float)
    rows = np.flatnonzero(leg == waypoint - 2)
    if rows.size == 0:
        rows = np.arange(t.size)
    dims = points.shape[1]
    gaps = np.linalg.norm(position[rows, :dims] - points[waypoint - 1], axis=1)
    k = int(rows[int(np.argmin(gaps))])
    three_d = dims == 3
    return Approach(
        waypoint=waypoint, distance=float(np.min(gaps)), time=float(t[k]),
        leg=int(leg[k]) + 1 if leg[k] >= 0 else n - 1, r_switch=None if r_switch is None else float(r_switch),
        depth_reached=float(np.max(position[rows, 2])) if three_d else None,
        target_depth=float(points[waypoint - 1, 2]) if three_d else None,
        rating=None if rating is None or not three_d else float(rating))
