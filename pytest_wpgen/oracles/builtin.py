"""Ready-made oracles over a simulated run, small and composable.

Each oracle returns a :class:`Verdict` (truthy when it passes) carrying the evidence
a tester needs: which leg, at what time, by how much.  Use it in a test as
``assert verdict, verdict.evidence`` or ``verdict.check()``, and combine several with
:func:`all_of`.  Units: m, rad, s.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .classify import ClassifierSettings, classify_trajectory

__all__ = ["Verdict", "OracleFailure", "all_of", "reached_all_waypoints", "bounded_cross_track",
           "attitude_within", "no_sustained_oscillation"]


class OracleFailure(AssertionError):
    """Raised by :meth:`Verdict.check` for a failed verdict (an ``AssertionError``, so pytest shows it as one)."""


@dataclass(frozen=True)
class Verdict:
    """The outcome of one oracle: ``passed`` and the ``evidence`` behind it."""

    oracle: str
    passed: bool
    evidence: str

    def __bool__(self) -> bool:
        return self.passed

    def check(self) -> "Verdict":
        """Raise :class:`OracleFailure` with the evidence when the verdict failed; return self otherwise."""
        if not self.passed:
            raise OracleFailure(f"{self.oracle}: {self.evidence}")
        return self

    def __str__(self) -> str:
        return f"{self.oracle}: {'pass' if self.passed else 'FAIL'} - {self.evidence}"


def all_of(*verdicts: Verdict | Iterable[Verdict]) -> Verdict:
    """One verdict that passes when all pass; its evidence lists the failing ones (or all)."""
    flat: list[Verdict] = []
    for v in verdicts:
        flat.extend([v] if isinstance(v, Verdict) else list(v))
    failed = [v for v in flat if not v.passed]
    shown = failed or flat
    return Verdict("all_of", not failed, "; ".join(f"{v.oracle}: {v.evidence}" for v in shown))


def _trajectory(subject: Any):
    return getattr(subject, "trajectory", subject)


def reached_all_waypoints(subject: Any) -> Verdict:
    """The vessel switched to its last waypoint (``subject``: a trajectory or a case)."""
    traj = _trajectory(subject)
    n = traj.waypoints.n
    switches = len(traj.switch_times)
    if traj.reached_all:
        return Verdict("reached_all_waypoints", True, f"all {n} waypoints reached by t = {traj.t[-1]:.1f} s")
    stuck = int(traj.leg[-1]) if traj.leg.size else 0
    return Verdict("reached_all_waypoints", False,
                   f"reached {switches + 1} of {n} waypoints; still on leg {stuck + 1} "
                   f"(waypoint {stuck + 1} -> {stuck + 2}) at t = {traj.t[-1]:.1f} s"
                   + (" (simulation diverged)" if traj.diverged else ""))


def bounded_cross_track(subject: Any, limit: float, settle_time: float = 0.0,
                        vertical_limit: float | None = None) -> Verdict:
    """On every leg, |cross-track error| <= ``limit`` (m) once ``settle_time`` (s) has passed since the leg began.

    The settle time excludes the transient right after a waypoint switch, where the
    error jumps by design.  ``vertical_limit`` bounds |z_e| the same way (AUVs).
    """
    traj = _trajectory(subject)
    worst = (0.0, -1, math.nan, "y_e")
    for leg in range(traj.n_legs):
        idx = np.flatnonzero(traj.leg == leg)
        if idx.size == 0:
            continue
        settled = idx[traj.t[idx] - traj.t[idx[0]] >= settle_time]
        for name, values, bound in (("y_e", traj.cross_track, limit), ("z_e", traj.vertical_track, vertical_limit)):
            if bound is None or settled.size == 0:
                continue
            excess = np.abs(values[settled]) - bound
            j = int(np.argmax(excess))
            if excess[j] > worst[0]:
                worst = (float(excess[j]), leg, float(traj.t[settled[j]]), name)
    if worst[1] < 0:
        return Verdict("bounded_cross_track", True,
                       f"|y_e| <= {limit} m" + (f", |z_e| <= {vertical_limit} m" if vertical_limit else "")
                       + f" on every leg after {settle_time} s")
    excess, leg, t, name = worst
    bound = limit if name == "y_e" else vertical_limit
    return Verdict("bounded_cross_track", False,
                   f"|{name}| = {bound + excess:.2f} m > {bound} m on leg {leg + 1} at t = {t:.1f} s "
                   f"({t - traj.t[traj.leg == leg][0]:.1f} s into the leg)")


def attitude_within(subject: Any, roll: float | None = None, pitch: float | None = None) -> Verdict:
    """|roll| <= ``roll`` and |pitch| <= ``pitch`` (rad) over the whole run."""
    traj = _trajectory(subject)
    for j, (name, bound) in enumerate((("roll", roll), ("pitch", pitch))):
        if bound is None:
            continue
        values = np.abs(traj.attitude[:, j])
        k = int(np.argmax(values))
        if values[k] > bound:
            return Verdict("attitude_within", False,
                           f"|{name}| = {math.degrees(values[k]):.1f} deg > {math.degrees(bound):.1f} deg "
                           f"at t = {traj.t[k]:.1f} s (leg {int(traj.leg[k]) + 1})")
    return Verdict("attitude_within", True, "attitude within limits")


def no_sustained_oscillation(subject: Any, settings: ClassifierSettings | None = None) -> Verdict:
    """No leg is classified unstable (the paper's autocorrelation-peak test on the attitude).

    With a case that carries ``leg_classes`` (the search's classification) those are
    used; otherwise the trajectory is classified with ``settings``.
    """
    classes = getattr(subject, "leg_classes", None) if settings is None else None
    if classes is None:
        classes = classify_trajectory(_trajectory(subject), settings or ClassifierSettings())
    unstable = [i + 1 for i, c in enumerate(classes) if c == "unstable"]
    if unstable:
        return Verdict("no_sustained_oscillation", False,
                       f"attitude oscillates on leg(s) {unstable} (classes: {', '.join(classes)})")
    return Verdict("no_sustained_oscillation", True, f"no unstable leg (classes: {', '.join(classes)})")
