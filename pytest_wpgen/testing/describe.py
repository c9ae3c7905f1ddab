"""Words and numbers for a case, shared by the failure report, the recordings and the pictures.

Waypoints are numbered from 1, as MSS and the pictures do: WP1 is the start (the
search never moves it) and leg k runs from WPk to WPk+1.  Offsets are in the NED
frame, metres: Δnorth (x), Δeast (y) and, for a 3-D plan, Δdepth (z, positive down).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..engine.classify import missed_waypoint

__all__ = ["NUMBERING", "WaypointOffset", "waypoint_offsets", "missed_waypoint", "case_label", "LegRow",
           "leg_rows", "format_seconds", "missed_approach", "violation_of"]

#: How every output numbers waypoints and legs.
NUMBERING = "waypoints numbered from 1, WP1 = the start; leg k runs from WPk to WPk+1"


@dataclass(frozen=True)
class WaypointOffset:
    """How far one waypoint of a case lies from its planned position (m, NED)."""

    number: int                 # 1-based waypoint number
    north: float                # Δx (m)
    east: float                 # Δy (m)
    depth: float | None         # Δz (m, positive down); None for a 2-D plan

    @property
    def distance(self) -> float:
        """Euclidean length of the offset (m)."""
        return float(np.hypot(np.hypot(self.north, self.east), self.depth or 0.0))

    def label(self) -> str:
        """The short label the pictures and recordings put at the moved waypoint: ``"WP4 +402 m"``."""
        d = self.distance
        return f"WP{self.number} +{d:.0f} m" if d >= 10.0 else f"WP{self.number} +{d:.1f} m"

    def describe(self) -> str:
        """E.g. ``"WP3 moved 85.2 m: Δnorth +80.0 m, Δeast -29.3 m"``."""
        parts = [f"Δnorth {self.north:+.1f} m", f"Δeast {self.east:+.1f} m"]
        if self.depth is not None:
            parts.append(f"Δdepth {self.depth:+.1f} m")
        return f"WP{self.number} moved {self.distance:.1f} m: " + ", ".join(parts)


def waypoint_offsets(plan, waypoints) -> tuple[WaypointOffset, ...]:
    """The offsets of the waypoints of ``waypoints`` that differ from ``plan`` (same shape, m)."""
    plan = np.asarray(getattr(plan, "array", plan), dtype=float)
    waypoints = np.asarray(getattr(waypoints, "array", waypoints), dtype=float)
    if plan.shape != waypoints.shape:
        raise ValueError(f"a case of shape {waypoints.shape} cannot be compared with a plan of shape {plan.shape}")
    offsets = []
    for i, (p, w) in enumerate(zip(plan, waypoints)):
        if np.array_equal(p, w):
            continue
        d = w - p
        offsets.append(WaypointOffset(i + 1, float(d[0]), float(d[1]), float(d[2]) if d.size == 3 else None))
    return tuple(offsets)


def case_label(leg_classes: Sequence[str], unstable: float, dist: float | None = None) -> str:
    """A short legend label naming each value by its objective: ``"fit_distWPs 153 m, missed WP 2"``
    for a case that lost a waypoint (its fit_unstable then only counts the samples of an unfinished
    leg), else its fit_unstable (``"fit_unstable 14.1"``, which says nothing of a leg's class)."""
    prefix = "" if dist is None else f"fit_distWPs {dist:.0f} m, "
    missed = missed_waypoint(leg_classes)
    if missed is not None:
        return f"{prefix}missed WP {missed}"
    n_unstable = sum(c == "unstable" for c in leg_classes)
    tail = f" ({n_unstable} unstable leg{'s' if n_unstable != 1 else ''})" if n_unstable else ""
    return f"{prefix}fit_unstable {unstable:.3g}{tail}"


@dataclass(frozen=True)
class LegRow:
    """One leg of a run: its class, samples and where it lies in time and space."""

    number: int                 # 1-based leg number (WPk -> WPk+1)
    leg_class: str
    samples: int
    start: float | None         # time (s) of its first sample; None if never started
    end: float | None           # time (s) of its last sample
    length: float               # planned length of the leg (m)

    def times(self) -> str:
        if self.start is None:
            return "never started"
        return f"{format_seconds(self.start)}–{format_seconds(self.end)} s"


def leg_rows(trajectory, leg_classes: Sequence[str]) -> tuple[LegRow, ...]:
    """Per-leg rows of ``trajectory`` (a :class:`~pytest_wpgen.vessels.Trajectory`)."""
    t = np.asarray(trajectory.t, dtype=float)
    leg = np.asarray(trajectory.leg)
    lengths = np.asarray(trajectory.waypoints.leg_lengths, dtype=float)
    rows = []
    for i, cls in enumerate(leg_classes):
        idx = np.flatnonzero(leg == i)
        rows.append(LegRow(i + 1, cls, int(idx.size), float(t[idx[0]]) if idx.size else None,
                           float(t[idx[-1]]) if idx.size else None, float(lengths[i])))
    return tuple(rows)


def format_seconds(t: float) -> str:
    """Seconds as the summaries write them: ``2126.0``."""
    return f"{t:.1f}"


def missed_approach(case):
    """How close ``case`` (a :class:`~pytest_wpgen.testing.case.CaseUnderTest`) came to the first
    waypoint it missed (an :class:`~pytest_wpgen.oracles.Approach`: closest distance against the
    vessel's switching distance, for an AUV the depth reached against the target and the depth
    rating), or None when it reached every waypoint.  Simulates the case if it was not yet."""
    from ..oracles.approach import closest_approach, depth_rating

    missed = missed_waypoint(case.leg_classes)
    if missed is None:
        return None
    vessel = case.vessel
    return closest_approach(case.trajectory, missed, r_switch=getattr(vessel, "r_switch", None),
                            rating=depth_rating(vessel))


def violation_of(error):
    """The :class:`~pytest_wpgen.oracles.Violation` an oracle's exception carries (``OracleFailure.where``,
    from ``Verdict.check()`` or ``fail_at``), or None (a plain ``assert``)."""
    from ..oracles.violation import Violation

    where = getattr(error, "where", None)
    return where if isinstance(where, Violation) else None
