"""A generated case as a test function sees it: the search's case plus its context.

The search keeps only each case's summary (objectives, per-leg counts, classes);
:attr:`CaseUnderTest.trajectory` re-simulates the waypoints on first use - simulation
is deterministic, so that is exact - and keeps the result for the rest of the test.
"""

from __future__ import annotations

from typing import Any

from .waypoints import Waypoints

__all__ = ["CaseUnderTest", "waypoints_literal"]


def waypoints_literal(waypoints: Waypoints) -> str:
    """A copyable Python literal that rebuilds ``waypoints`` exactly."""
    rows = ", ".join("[" + ", ".join(repr(float(c)) for c in p) + "]" for p in waypoints.array)
    return f"Waypoints([{rows}])"


class CaseUnderTest:
    """One case handed to a ``@wpgen.search`` test function.

    Attributes: ``waypoints`` (the modified set), ``dist`` (fit_distWPs, m),
    ``unstable`` (fit_unstable), ``leg_classes``, ``diverged``, ``plan`` (the
    original waypoints), ``vessel``, ``index`` (position in the search's evaluation
    order, or None for a replayed example), ``replayed`` (it came from the example
    database), ``shrunk_from`` (the failing case this one was shrunk from, if any),
    ``seed`` (the search seed), and ``trajectory`` (re-simulated lazily).
    """

    def __init__(self, case: Any, *, vessel: Any, plan: Waypoints, seed: int | None,
                 index: int | None = None, replayed: bool = False, shrunk_from: "CaseUnderTest | None" = None):
        self.case = case
        self.shrunk_from = shrunk_from
        self.vessel = vessel
        self.plan = Waypoints(plan)
        self.seed = seed
        self.index = index
        self.replayed = replayed
        self._trajectory = None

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
            self._trajectory = self.vessel.simulate(self.waypoints)
        return self._trajectory

    def describe(self) -> str:
        """A few lines a tester can act on: where the case is, what it did, how to rebuild it."""
        moved = [i + 1 for i, (a, b) in enumerate(zip(self.plan.array, self.waypoints.array)) if (a != b).any()]
        if self.shrunk_from is not None:
            origin = (f"minimal failing change, shrunk from fit_distWPs = {self.shrunk_from.dist:.1f} m "
                      f"({'replayed case' if self.shrunk_from.replayed else f'search case #{self.shrunk_from.index}'})")
        elif self.replayed:
            origin = "replayed from the example database"
        else:
            origin = f"search case #{self.index}" if self.index is not None else "case"
        lines = [
            f"{self.vessel.name}: {origin}, seed {self.seed}",
            f"  fit_distWPs = {self.dist:.1f} m from the plan (moved waypoints: {moved or 'none'}), "
            f"fit_unstable = {self.unstable:.4g}",
            f"  leg classes: {', '.join(self.leg_classes)}" + ("  [simulation diverged]" if self.diverged else ""),
        ]
        if self._trajectory is not None:
            traj = self._trajectory
            lines.append(f"  reached all waypoints: {traj.reached_all}; switches at "
                         f"{', '.join(f'{t:.1f}' for t in traj.switch_times) or 'none'} s")
        lines.append(f"  waypoints = {waypoints_literal(self.waypoints)}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"<CaseUnderTest {self.vessel.name} dist={self.dist:.1f} m classes={self.leg_classes}>"
