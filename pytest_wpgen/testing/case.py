"""A generated case as a test function sees it: the search's case plus its context.

The search keeps only each case's summary (objectives, per-leg counts, classes);
:attr:`CaseUnderTest.trajectory` re-simulates the waypoints on first use - simulation
is deterministic, so that is exact - and keeps the result for the rest of the test.
"""

from __future__ import annotations

from typing import Any

from .describe import NUMBERING, missed_waypoint, waypoint_offsets
from ..waypoints import Waypoints

__all__ = ["CaseUnderTest", "waypoints_literal"]


def waypoints_literal(waypoints: Waypoints, decimals: int | None = None) -> str:
    """A copyable Python literal that rebuilds ``waypoints`` exactly, or rounded to ``decimals``
    digits (3: the millimetre) where a short message must carry it."""
    def number(c: float) -> str:
        return repr(float(c)) if decimals is None else repr(round(float(c), decimals))

    rows = ", ".join("[" + ", ".join(number(c) for c in p) + "]" for p in waypoints.array)
    return f"Waypoints([{rows}])"


class CaseUnderTest:
    """One case handed to a ``@wpgen.search`` test function.

    Attributes: ``waypoints`` (the modified set), ``dist`` (fit_distWPs, m),
    ``unstable`` (fit_unstable), ``leg_classes``, ``diverged``, ``plan`` (the
    original waypoints), ``vessel``, ``index`` (position in the search's evaluation
    order, or None for a replayed example), ``replayed`` (it came from the example
    database) and ``replay_number`` (1-based, among the test's stored examples),
    ``shrunk_from`` (the failing case this one was shrunk from, if any), ``seed`` (the
    search seed), and ``trajectory`` (re-simulated lazily).
    """

    def __init__(self, case: Any, *, vessel: Any, plan: Waypoints, seed: int | None,
                 index: int | None = None, replayed: bool = False, shrunk_from: "CaseUnderTest | None" = None,
                 replay_number: int | None = None):
        self.case = case
        self.shrunk_from = shrunk_from
        self.vessel = vessel
        self.plan = Waypoints(plan)
        self.seed = seed
        self.index = index
        self.replayed = replayed
        self.replay_number = replay_number
        self._trajectory = None
        self._sealed = True

    def __setattr__(self, name: str, value: Any) -> None:
        # the oracle's case is the one that is stored and recorded: nobody may change it
        if getattr(self, "_sealed", False):
            raise AttributeError(f"a case is read-only: cannot set {name!r} (build a new waypoint set with "
                                 f"Waypoints(...) and simulate it with case.vessel.simulate(...) instead)")
        object.__setattr__(self, name, value)

    # the search's summary
    @property
    def waypoints(self) -> Waypoints:
        return self.case.waypoints

    @property
    def dist(self) -> float:
        return float(self.case.dist)

    @property
    def unstable(self) -> float:
        return float(self.case.unstable)

    @property
    def leg_classes(self) -> tuple[str, ...]:
        return tuple(self.case.leg_classes)

    @property
    def diverged(self) -> bool:
        return bool(self.case.diverged)

    def __getattr__(self, name: str) -> Any:
        # further fields of the search's case (leg counts, switch times, ...)
        if name.startswith("_") or name == "case":
            raise AttributeError(name)
        return getattr(self.case, name)

    @property
    def trajectory(self):
        """The case's :class:`~pytest_wpgen.vessels.Trajectory` (simulated on first access)."""
        if self._trajectory is None:
            object.__setattr__(self, "_trajectory", self.vessel.simulate(self.waypoints))
        return self._trajectory

    @property
    def label(self) -> str:
        """How the report names the case: ``"search case #17"``, ``"replayed example 2"``,
        ``"minimal failing change of search case #17"``."""
        if self.shrunk_from is not None:
            return f"minimal failing change of {self.shrunk_from.label}"
        if self.replayed:
            return "replayed example" + (f" {self.replay_number}" if self.replay_number is not None else "")
        return f"search case #{self.index}" if self.index is not None else "case"

    def offsets(self):
        """The moved waypoints and their offsets from the plan
        (:class:`~pytest_wpgen.testing.describe.WaypointOffset`, m, NED)."""
        return waypoint_offsets(self.plan, self.waypoints)

    def describe(self) -> str:
        """A few lines a tester can act on: which case, which waypoints moved by how much and which
        way, what the vessel did, and the literal that rebuilds it (to the millimetre)."""
        if self.shrunk_from is not None:
            origin = (f"{self.label}, shrunk from fit_distWPs = {self.shrunk_from.dist:.1f} m "
                      f"to {self.dist:.1f} m")
        else:
            origin = self.label
        offsets = self.offsets()
        lines = [f"{self.vessel.name}: {origin}, seed {self.seed}",
                 f"  fit_distWPs = {self.dist:.1f} m from the plan, fit_unstable = {self.unstable:.4g}"]
        if offsets:
            lines.append(f"  moved ({NUMBERING}):")
            lines += [f"    {o.describe()}" for o in offsets]
        else:
            lines.append("  no waypoint moved: this is the plan itself")
        missed = missed_waypoint(self.leg_classes)
        lines.append("  leg classes: " + ", ".join(f"{i + 1} {c}" for i, c in enumerate(self.leg_classes))
                     + (f"; missed WP {missed}" if missed is not None else "")
                     + ("  [simulation diverged]" if self.diverged else ""))
        if self._trajectory is not None:
            traj = self._trajectory
            switches = ", ".join(f"{t:.1f}" for t in traj.switch_times)
            lines.append(("  reached all waypoints" if traj.reached_all else "  did not reach every waypoint")
                         + (f"; waypoint switches at {switches} s" if switches else "; no waypoint switch"))
        lines.append(f"  waypoints = {waypoints_literal(self.waypoints, decimals=3)}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"<CaseUnderTest {self.vessel.name} dist={self.dist:.1f} m classes={self.leg_classes}>"
