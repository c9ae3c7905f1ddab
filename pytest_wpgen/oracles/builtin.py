"""Ready-made oracles over a simulated run, small and composable.

Each oracle returns a :class:`Verdict` (truthy when it passes) carrying the evidence
a tester needs: which leg, at what time, by how much.  Use it in a test as
``assert verdict, verdict.evidence`` or ``verdict.check()``, and combine several with
:func:`all_of`.  Units: m, rad, s.

The adaptation oracles (:func:`adaptation_fired_within`, :func:`adaptation_legitimate`,
:func:`no_adaptation`) read :attr:`~pytest_wpgen.vessels.Trajectory.adaptations` of a run
simulated with an adaptation callback (``vessel.simulate(plan, adaptation=...)``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..engine.classify import ClassifierSettings, classify_trajectory
from .approach import closest_approach, depth_rating
from .violation import OracleFailure, Violation

__all__ = ["Verdict", "OracleFailure", "Violation", "all_of", "reached_all_waypoints", "bounded_cross_track",
           "attitude_within", "no_sustained_oscillation", "adaptation_fired_within", "adaptation_legitimate",
           "no_adaptation"]


@dataclass(frozen=True)
class Verdict:
    """The outcome of one oracle: ``passed``, the ``evidence`` behind it and, for a failed verdict of a
    ready-made oracle, ``where``: the :class:`~pytest_wpgen.oracles.violation.Violation` (time, leg,
    signal, limit) of its worst violation, where the case's recording opens."""

    oracle: str
    passed: bool
    evidence: str
    where: Violation | None = None

    def __bool__(self) -> bool:
        return self.passed

    def check(self) -> "Verdict":
        """Raise :class:`OracleFailure` with the evidence (and ``where``) when the verdict failed; return
        self otherwise.  Its frame is hidden from pytest's traceback, which ends in the oracle."""
        __tracebackhide__ = True
        if not self.passed:
            raise OracleFailure(f"{self.oracle}: {self.evidence}", self.where)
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
    where = next((v.where for v in failed if v.where is not None), None)      # the first failing one's
    return Verdict("all_of", not failed, "; ".join(f"{v.oracle}: {v.evidence}" for v in shown), where)


def _trajectory(subject: Any):
    return getattr(subject, "trajectory", subject)


def reached_all_waypoints(subject: Any) -> Verdict:
    """The vessel switched to its last waypoint (``subject``: a trajectory or a case).

    A failed verdict says how close the vessel came to the waypoint it missed (against the
    switching distance, when ``subject`` is a case and so knows its vessel), and for an AUV the
    depth it reached against the waypoint's and the vessel's depth rating; its ``where`` is
    the time of that closest approach.
    """
    traj = _trajectory(subject)
    n = traj.waypoints.n
    switches = len(traj.switch_times)
    if traj.reached_all:
        return Verdict("reached_all_waypoints", True, f"all {n} waypoints reached by t = {traj.t[-1]:.1f} s")
    stuck = int(traj.leg[-1]) if traj.leg.size else 0
    evidence = (f"reached {switches + 1} of {n} waypoints; still on leg {stuck + 1} "
                f"(waypoint {stuck + 1} -> {stuck + 2}) at t = {traj.t[-1]:.1f} s"
                + (" (simulation diverged)" if traj.diverged else ""))
    if not traj.t.size or stuck < 0:
        return Verdict("reached_all_waypoints", False, evidence, Violation(leg=stuck + 1 if stuck >= 0 else None))
    vessel = getattr(subject, "vessel", None)
    approach = closest_approach(traj, stuck + 2, r_switch=getattr(vessel, "r_switch", None),
                                rating=depth_rating(vessel) if vessel is not None else None)
    return Verdict("reached_all_waypoints", False, f"{evidence}; {approach.describe()}",
                   Violation(time=approach.time, leg=approach.leg))


def bounded_cross_track(subject: Any, limit: float, settle_time: float = 0.0,
                        vertical_limit: float | None = None) -> Verdict:
    """On every leg, |cross-track error| <= ``limit`` (m) once ``settle_time`` (s) has passed since the leg began.

    The settle time excludes the transient right after a waypoint switch, where the
    error jumps by design.  ``vertical_limit`` bounds |z_e| the same way (AUVs).
    """
    traj = _trajectory(subject)
    worst = (0.0, -1, -1, "y_e")              # (excess m, leg index, sample index, signal)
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
                worst = (float(excess[j]), leg, int(settled[j]), name)
    if worst[1] < 0:
        return Verdict("bounded_cross_track", True,
                       f"|y_e| <= {limit} m" + (f", |z_e| <= {vertical_limit} m" if vertical_limit else "")
                       + f" on every leg after {settle_time} s")
    excess, leg, k, name = worst
    t = float(traj.t[k])
    bound = limit if name == "y_e" else vertical_limit
    signal = "cross_track" if name == "y_e" else "vertical_track"
    value = float(np.asarray(getattr(traj, signal))[k])
    return Verdict("bounded_cross_track", False,
                   f"|{name}| = {bound + excess:.2f} m > {bound} m on leg {leg + 1} at t = {t:.1f} s "
                   f"({t - traj.t[traj.leg == leg][0]:.1f} s into the leg)",
                   Violation(time=t, leg=leg + 1, signal=signal, value=value, limit=bound))


def attitude_within(subject: Any, roll: float | None = None, pitch: float | None = None) -> Verdict:
    """|roll| <= ``roll`` and |pitch| <= ``pitch`` (rad) over the whole run."""
    traj = _trajectory(subject)
    for j, (name, bound) in enumerate((("roll", roll), ("pitch", pitch))):
        if bound is None:
            continue
        values = np.abs(traj.attitude[:, j])
        k = int(np.argmax(values))
        if values[k] > bound:
            leg = int(traj.leg[k]) + 1
            where = f"leg {leg}" if leg > 0 else f"after the last waypoint WP{traj.waypoints.n}"
            return Verdict("attitude_within", False,
                           f"|{name}| = {math.degrees(values[k]):.1f} deg > {math.degrees(bound):.1f} deg "
                           f"at t = {traj.t[k]:.1f} s ({where})",
                           Violation(time=float(traj.t[k]), leg=leg if leg > 0 else None, signal=name,
                                     value=float(traj.attitude[k, j]), limit=float(bound)))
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
                       f"attitude oscillates on leg(s) {unstable} (classes: {', '.join(classes)})",
                       Violation(leg=unstable[0]))
    return Verdict("no_sustained_oscillation", True, f"no unstable leg (classes: {', '.join(classes)})")


# ---------------------------------------------------------------------------
# adaptation
# ---------------------------------------------------------------------------
def _time(value: float) -> str:
    return f"{float(value):.1f}"


def _adaptations(traj: Any) -> tuple:
    return tuple(getattr(traj, "adaptations", ()) or ())


def _changes(adaptation: Any) -> str:
    describe = getattr(adaptation, "describe", None)
    if describe is None:
        return "navigation changed"
    return describe().split(": ", 1)[-1]


def _finite(name: str, value: Any, minimum: float | None = None) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number of seconds; got {value!r}") from None
    if not math.isfinite(x) or (minimum is not None and x < minimum):
        raise ValueError(f"{name} must be a finite number of seconds{' >= 0' if minimum is not None else ''}; "
                         f"got {value!r}")
    return x


def adaptation_fired_within(trajectory: Any, start_time: float, within: float) -> Verdict:
    """An adaptation took effect between ``start_time`` and ``start_time + within`` (s).

    Typical use: ``start_time`` is when an unstable leg began, ``within`` how fast the
    self-adaptive navigation must react.  The evidence gives the delay and the change.
    """
    traj = _trajectory(trajectory)
    start = _finite("start_time", start_time)
    delay = _finite("within", within, minimum=0.0)
    adaptations = _adaptations(traj)
    for a in adaptations:
        if start <= a.time <= start + delay:
            return Verdict("adaptation_fired_within", True,
                           f"adapted at t = {_time(a.time)} s, {a.time - start:.1f} s after t = {_time(start)} s "
                           f"(limit {delay:g} s): {_changes(a)}")
    if adaptations:
        seen = ", ".join(_time(a.time) for a in adaptations[:5]) + (", ..." if len(adaptations) > 5 else "")
        others = f"adaptations at t = {seen} s"
    else:
        others = "no adaptation at all"
    end = f"; the run ended at t = {_time(traj.duration)} s" if traj.duration < start + delay else ""
    deadline = min(start + delay, float(traj.duration))
    return Verdict("adaptation_fired_within", False,
                   f"no adaptation within {delay:g} s of t = {_time(start)} s "
                   f"(window {_time(start)} .. {_time(start + delay)} s); {others}{end}",
                   Violation(time=deadline) if 0.0 <= deadline else None)


def adaptation_legitimate(trajectory: Any, bounds: Mapping[str, tuple[float | None, float | None]]) -> Verdict:
    """Every adaptation set navigation parameters within ``bounds`` (the MAPLE-K "Legitimate" check).

    ``bounds`` maps a parameter of the vessel's navigation (a field such as
    ``"delta_h"``, or a derived gain such as ``"kp"``) to ``(low, high)``, either side
    None for unbounded.  The navigation *after* each adaptation is checked.
    """
    traj = _trajectory(trajectory)
    checked: dict[str, tuple[float, float]] = {}
    for name, pair in dict(bounds).items():
        try:
            low, high = pair
        except (TypeError, ValueError):
            raise ValueError(f"bounds[{name!r}] must be a pair (low, high); got {pair!r}") from None
        low = -math.inf if low is None else float(low)
        high = math.inf if high is None else float(high)
        if math.isnan(low) or math.isnan(high) or low > high:
            raise ValueError(f"bounds[{name!r}] = {pair!r} is not an interval low <= high")
        checked[name] = (low, high)
    adaptations = _adaptations(traj)
    violations, first_time = [], None
    for a in adaptations:
        for name, (low, high) in checked.items():
            if not hasattr(a.after, name):
                known = [f.name for f in dataclasses.fields(a.after)]
                raise ValueError(f"bounds name {name!r}, which {type(a.after).__name__} does not have; "
                                 f"its parameters: {', '.join(known)}")
            value = float(getattr(a.after, name))
            if not low <= value <= high:
                first_time = float(a.time) if first_time is None else first_time
                violations.append(f"adaptation at t = {_time(a.time)} s set {name} = {value:.6g}, "
                                  f"outside [{low:g}, {high:g}]")
    limits = ", ".join(f"{name} in [{low:g}, {high:g}]" for name, (low, high) in checked.items())
    if violations:
        more = f" (and {len(violations) - 3} more)" if len(violations) > 3 else ""
        return Verdict("adaptation_legitimate", False, "; ".join(violations[:3]) + more,
                       Violation(time=max(first_time, 0.0), leg=_leg_at(traj, first_time) + 1 or None))
    if not adaptations:
        return Verdict("adaptation_legitimate", True, "no adaptation made")
    return Verdict("adaptation_legitimate", True, f"all {len(adaptations)} adaptation(s) kept {limits}")


def no_adaptation(trajectory: Any, start_time: float = 0.0, end_time: float | None = None) -> Verdict:
    """No adaptation took effect between ``start_time`` and ``end_time`` (s; default: the whole run).

    The false-alarm oracle: on a plan the navigation follows well, a self-adaptive
    navigation should leave its parameters alone.
    """
    traj = _trajectory(trajectory)
    start = _finite("start_time", start_time)
    end = math.inf if end_time is None else _finite("end_time", end_time)
    hits = [a for a in _adaptations(traj) if start <= a.time <= end]
    window = "the run" if end_time is None and start <= 0.0 else f"t = {_time(start)} .. " + (
        "the end" if end_time is None else f"{_time(end)} s")
    if hits:
        first = hits[0]
        leg = int(_leg_at(traj, first.time)) + 1
        return Verdict("no_adaptation", False,
                       f"{len(hits)} adaptation(s) during {window}; the first at t = {_time(first.time)} s "
                       f"(leg {leg}): {_changes(first)}",
                       Violation(time=max(float(first.time), 0.0), leg=leg if leg > 0 else None))
    return Verdict("no_adaptation", True, f"no adaptation during {window}")


def _leg_at(traj: Any, t: float) -> int:
    if not traj.t.size:
        return 0
    i = min(int(np.searchsorted(traj.t, t - 1e-9)), traj.t.size - 1)
    return int(traj.leg[i])
