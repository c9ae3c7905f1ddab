"""The vessel contract: :class:`Vessel` (what a simulator offers) and :class:`Trajectory`.

A vessel is a frozen dataclass of parameters plus compiled pure functions over
flat float64 arrays (see each vessel module for its state layout).  Python only
validates the plan, prepares arrays, calls one compiled closed-loop function and
packs its log into a :class:`Trajectory`.

The compiled loops are resumable.  Each vessel module provides

* ``_initial_state(wpt, ..., carry)``: fills the carried state, one float64 array
  holding everything a step hands to the next (vessel state first, then the
  guidance, observer, integrator and estimator states; layout in the module);
* ``_closed_loop(wpt, start, stop, ..., carry, log, k_used, k_after, period, hook)``:
  runs steps ``start .. stop - 1`` from ``carry`` (and leaves the state after the
  last step run in it), writing log columns ``start ..``; returns ``(rows, status)``,
  the number of rows now in the log and why it returned (see
  :mod:`~pytest_wpgen.vessels.adaptation`: ran to ``stop``, last waypoint, diverged,
  or stopped by the supervisory ``hook``, called every ``period`` steps, 0 = never).

:meth:`Vessel.simulate` runs the whole plan in one call without an adaptation
callback, and resumes the loop after every navigation change with one.
"""

from __future__ import annotations

import abc
import dataclasses
import math
from collections import namedtuple
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from numbers import Real
from typing import Any, Callable, ClassVar

import numpy as np

from ..waypoints import Waypoints
from .adaptation import (DIVERGED, HOOK_STOP, HOOK_TYPE, NO_HOOK, Adaptation, AdaptationError, Supervisor,
                         adaptation_steps, release_hook)
from .contract import check_plan, trajectory_fields

__all__ = ["Vessel", "Trajectory", "ClosedLoopLog", "record_type", "to_record", "check_parameters",
           "ROW_POSITION", "ROW_ATTITUDE", "ROW_VELOCITY", "ROW_Y_E", "ROW_Z_E", "ROW_SIGNALS",
           "AdaptationError", "Adaptation"]


def record_type(cls: type, name: str) -> type:
    """A namedtuple type mirroring the fields of the frozen dataclass ``cls``.

    Compiled code receives parameters as such a record (numba types namedtuples
    by class, reads fields by name and caches them).  Create it once, at module
    level, under ``name`` in the dataclass's module, so that the compiled cache
    can find it again.
    """
    return namedtuple(name, [f.name for f in dataclasses.fields(cls)], module=cls.__module__)


def to_record(record: type, value: Any):
    """The values of dataclass ``value`` as an instance of ``record`` (floats)."""
    return record(*(float(getattr(value, f)) for f in record._fields))


# The log every compiled loop writes: one column per sample (the state before the
# step, the commands of the step).  Its first 14 rows are laid out as the Trajectory
# fields, so that packing a run costs no copy; vessel-specific signals follow.
ROW_POSITION = 0       # x, y, z (m, NED)
ROW_ATTITUDE = 3       # roll, pitch, yaw (rad)
ROW_VELOCITY = 6       # u, v, w (m/s), p, q, r (rad/s)
ROW_Y_E = 12           # cross-track error (m)
ROW_Z_E = 13           # vertical-track error (m)
ROW_SIGNALS = 14       # first vessel-specific row


def check_parameters(value: Any, positive: tuple[str, ...] = (), non_negative: tuple[str, ...] = ()) -> None:
    """Raise ``ValueError`` naming the first field of dataclass ``value`` that is not a finite
    real number, > 0 for the names in ``positive``, >= 0 for those in ``non_negative``."""
    cls = type(value).__name__
    for names, strict, what in ((positive, True, "a positive number"), (non_negative, False, "a number >= 0")):
        for name in names:
            x = getattr(value, name)
            ok = isinstance(x, Real) and not isinstance(x, bool) and math.isfinite(x) and (x > 0 if strict else x >= 0)
            if not ok:
                raise ValueError(f"{cls}.{name} must be {what}; got {x!r}")


def _readonly(a: np.ndarray) -> np.ndarray:
    """A read-only view of ``a`` (no copy: logs are large)."""
    a = a.view()
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Trajectory:
    """One simulated run, sampled at the vessel's sample time ``h``.

    Row ``i`` holds the state at ``t[i]`` *before* the step, with the commands
    computed at that step (the MSS logging convention).

    Attributes
    ----------
    t : (K,) s.
    position : (K, 3) NED position x north, y east, z down (m); z = 0 for a ship.
    attitude : (K, 3) roll, pitch, yaw (rad); yaw is not wrapped where the model
        integrates it as a state (Mariner, NPS AUV).
    velocity : (K, 6) body velocities u v w (m/s), p q r (rad/s); zeros where the
        model has no such state.  For the Mariner u is the full surge speed U0 + u'.
    leg : (K,) active leg index 0..N-2 used for that row's command; -1 once the
        last waypoint is active.
    cross_track : (K,) horizontal cross-track error y_e of the active leg (m).
    vertical_track : (K,) vertical-track error z_e (m); zeros for a ship.
    switch_times : times (s) of the rows at which the guidance switched waypoint.
    reached_all : the last waypoint became active.
    diverged : the state became non-finite; the run stopped at the last finite row.
    waypoints : the plan that was followed.
    signals : vessel-specific logged signals (commands, references, estimates).
    adaptations : the navigation changes an adaptation callback made, in time order:
        :class:`~pytest_wpgen.vessels.adaptation.Adaptation` records ``(time, before, after)``;
        empty for a run without a callback.
    """

    vessel: str
    waypoints: Waypoints
    h: float
    t: np.ndarray
    position: np.ndarray
    attitude: np.ndarray
    velocity: np.ndarray
    leg: np.ndarray
    cross_track: np.ndarray
    vertical_track: np.ndarray
    switch_times: tuple[float, ...]
    reached_all: bool
    diverged: bool
    signals: Mapping[str, np.ndarray] = field(default_factory=dict)
    adaptations: tuple[Adaptation, ...] = ()

    @classmethod
    def from_samples(cls, vessel: Any, waypoints: Any, h: float, t: Any, position: Any, attitude: Any, leg: Any, *,
                     velocity: Any = None, cross_track: Any = None, vertical_track: Any = None,
                     signals: Mapping[str, Any] | None = None, diverged: bool = False) -> "Trajectory":
        """A Trajectory from the samples of your own simulator's loop (validated, read-only copies).

        vessel : the vessel (or its name) that produced the run.
        waypoints : the plan it followed.
        h : sample time (s); ``t`` (K,) must be h apart (s).
        position : (K, 3) NED x north, y east, z down (m); (K, 2) is accepted for a 2-D plan (z = 0).
        attitude : (K, 3) roll, pitch, yaw (rad; yaw may be unwrapped).
        leg : (K,) active leg of each sample, 0 .. N-2, and -1 once the last waypoint is active;
            legs only advance.  A switch is at the first sample on the new leg: ``switch_times``
            are those samples' times, ``reached_all`` is ``leg[-1] == -1``.
        velocity : (K, 6) body velocities u v w (m/s), p q r (rad/s); zeros if not given.
        cross_track, vertical_track : (K,) y_e, z_e (m); if not given, computed from the plan and
            ``leg`` as MSS's LOS guidance does (z_e zero for a 2-D plan).
        signals : your own logged signals, name -> (K,) array (commands, references, ...).
        diverged : your simulator gave up.  A run is also marked diverged when a position or
            attitude is non-finite; the samples from the first such row on are dropped.

        Raises :class:`~pytest_wpgen.vessels.contract.VesselContractError` (a ``ValueError``)
        naming the array and the shape or value that is wrong.
        """
        return cls(**trajectory_fields(vessel, waypoints, h, t, position, attitude, leg, velocity=velocity,
                                       cross_track=cross_track, vertical_track=vertical_track, signals=signals,
                                       diverged=diverged))

    @property
    def n_legs(self) -> int:
        """Number of legs of the plan (N - 1)."""
        return self.waypoints.n - 1

    def leg_counts(self) -> np.ndarray:
        """(N-1,) number of samples on each leg (the paper's |sp_i|); 0 for a leg never reached."""
        legs = self.leg[self.leg >= 0]
        return np.bincount(legs, minlength=self.n_legs).astype(np.int64)

    def leg_mask(self, leg: int) -> np.ndarray:
        """Boolean (K,) mask of the samples on ``leg``."""
        return self.leg == leg

    @property
    def duration(self) -> float:
        """Simulated time (s) covered by the samples."""
        return float(self.t[-1]) if self.t.size else 0.0

    def __repr__(self) -> str:
        # short on purpose: pytest's assertion introspection prints it, and arrays of 60,000 samples help no one
        ending = "reached all waypoints" if self.reached_all else "did not reach every waypoint"
        return (f"<Trajectory {self.vessel}: {self.t.size} samples over {self.duration:.1f} s, "
                f"{len(self.switch_times)} waypoint switches, {ending}{', diverged' if self.diverged else ''}>")


@dataclass(frozen=True)
class ClosedLoopLog:
    """What a compiled closed loop hands back to Python, before packing."""

    rows: np.ndarray          # float64 log, vessel-specific layout (see the vessel module)
    k_used: np.ndarray        # (K,) int64 active waypoint index used for the row's command
    k_after: np.ndarray       # (K,) int64 index after the guidance call
    diverged: bool


class Vessel(abc.ABC):
    """A simulated vessel with its MSS navigation (guidance + autopilots).

    Subclasses are frozen dataclasses whose fields are the model parameters and
    the navigation parameters (``navigation``); class attributes describe the
    vessel for the search: ``name``, ``dim`` (2 or 3), ``h`` (s), ``t_final`` (s),
    ``delta`` (search half-width, m), ``max_depth`` (m, None for a ship).
    """

    name: ClassVar[str]
    dim: ClassVar[int]
    h: ClassVar[float]
    t_final: ClassVar[float]
    delta: ClassVar[float]
    max_depth: ClassVar[float | None] = None
    navigation: Any

    # ---- what subclasses provide -----------------------------------------
    #: rows of the compiled loop's log, length of its carried state, of the vessel state in it
    _n_rows: ClassVar[int]
    _n_carry: ClassVar[int]
    _n_state: ClassVar[int]

    @property
    @abc.abstractmethod
    def default_waypoints(self) -> Waypoints:
        """The MSS script's default plan."""

    @abc.abstractmethod
    def _initial_state(self, wpt: np.ndarray, navigation: Any, carry: np.ndarray) -> None:
        """Fill ``carry`` (``_n_carry``,) with the state of step 0."""

    @abc.abstractmethod
    def _loop(self, wpt: np.ndarray, stop_at_last_waypoint: bool, noise: np.ndarray, navigation: Any,
              log: np.ndarray, k_used: np.ndarray, k_after: np.ndarray,
              carry: np.ndarray) -> Callable[[int, int, int, Any], tuple[int, int]]:
        """``run(start, stop, period, hook) -> (rows, status)``: the compiled loop with ``navigation``."""

    @abc.abstractmethod
    def _state_fields(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position (3,), attitude (3,), velocity (6,)) of a raw state, as a log row holds them."""

    #: names of the vessel-specific log rows from ``ROW_SIGNALS`` on
    _signals: ClassVar[tuple[str, ...]]

    def _pack(self, plan: Waypoints, log: ClosedLoopLog, t: np.ndarray) -> dict[str, Any]:
        """The Trajectory fields as views of the log rows (the shared layout, ``ROW_*``)."""
        rows = log.rows
        return {
            "position": rows[ROW_POSITION:ROW_POSITION + 3].T,
            "attitude": rows[ROW_ATTITUDE:ROW_ATTITUDE + 3].T,
            "velocity": rows[ROW_VELOCITY:ROW_VELOCITY + 6].T,
            "cross_track": rows[ROW_Y_E],
            "vertical_track": rows[ROW_Z_E],
            "signals": {name: rows[ROW_SIGNALS + j] for j, name in enumerate(self._signals)},
        }

    @abc.abstractmethod
    def _noise(self, rng: np.random.Generator, n_steps: int) -> np.ndarray:
        """Measurement/disturbance noise as MSS draws it, (n_steps, m)."""

    # ---- shared behaviour ------------------------------------------------
    @property
    def r_switch(self) -> float:
        """Switching distance (m) of the vessel's guidance."""
        return float(self.navigation.r_switch)

    @property
    def min_wp_distance(self) -> float:
        """minWPdist (m): the smallest allowed gap between consecutive waypoints in the search.

        As in the authors' code, R_switch + 1 m (401 m ship, 6 m AUVs).
        """
        return self.r_switch + 1.0

    def validate_plan(self, waypoints: Any, navigation: Any = None) -> Waypoints:
        """Return ``waypoints`` as :class:`Waypoints` or raise ``ValueError`` naming the problem."""
        nav = self.navigation if navigation is None else navigation
        return check_plan(waypoints, name=self.name, dim=self.dim, r_switch=nav.r_switch, max_depth=self.max_depth)

    def simulate(self, waypoints: Any = None, t_final: float | None = None,
                 stop_at_last_waypoint: bool = True, noise_seed: int | None = None,
                 navigation: Any = None, adaptation: Callable[[Any], Any] | None = None,
                 adaptation_period: float = 1.0) -> Trajectory:
        """Simulate the closed loop over ``waypoints`` (default: the MSS plan).

        ``t_final`` (s) defaults to the MSS script's; with ``stop_at_last_waypoint``
        the run ends at the row where the last waypoint becomes active (no later
        row belongs to a leg, so per-leg sample counts are unchanged).  With a
        ``noise_seed`` the MSS measurement noise is switched on, reproducibly.
        ``navigation`` replaces the vessel's navigation parameters for this run.

        ``adaptation`` is a self-adaptive navigation under test: a callable given an
        :class:`~pytest_wpgen.vessels.adaptation.Observation` every
        ``adaptation_period`` s of simulated time (a multiple of ``h``; first call at
        ``t = adaptation_period``), returning None (keep the navigation) or a new
        navigation of this vessel, in effect from the observation's time on.  The
        changes are in :attr:`Trajectory.adaptations`.  A callback that raises or
        returns something unusable stops the run with an
        :class:`~pytest_wpgen.vessels.adaptation.AdaptationError` (with the run so
        far in its ``trajectory``).
        """
        if waypoints is None:
            waypoints = self.default_waypoints
        nav = self.navigation if navigation is None else navigation
        if not isinstance(nav, type(self.navigation)):
            raise TypeError(
                f"navigation for {self.name} must be a {type(self.navigation).__name__}, "
                f"got {type(nav).__name__}"
            )
        if adaptation is not None and not callable(adaptation):
            raise TypeError(f"adaptation must be a callable (observation -> navigation or None); "
                            f"got {type(adaptation).__name__}")
        period = adaptation_steps(adaptation_period, self.h)
        plan = self.validate_plan(waypoints, nav)
        if t_final is None:
            t_final = self.t_final
        t_final = float(t_final)
        if not math.isfinite(t_final) or t_final <= 0.0:
            raise ValueError(f"t_final must be a positive number of seconds; got {t_final}")
        n_steps = int(round(t_final / self.h)) + 1
        if noise_seed is None:
            noise = np.zeros((0, 0))
        else:
            noise = np.ascontiguousarray(self._noise(np.random.default_rng(noise_seed), n_steps))
        wpt = np.ascontiguousarray(plan.array)
        stop_early = bool(stop_at_last_waypoint)
        log = np.empty((self._n_rows, n_steps))
        k_used = np.empty(n_steps, dtype=np.int64)
        k_after = np.empty(n_steps, dtype=np.int64)
        carry = np.empty(self._n_carry)
        self._initial_state(wpt, nav, carry)
        run = self._loop(wpt, stop_early, noise, nav, log, k_used, k_after, carry)
        if adaptation is None:
            rows, status = run(0, n_steps, 0, NO_HOOK)
            return self._trajectory(plan, log, k_used, k_after, rows, status == DIVERGED)

        t = np.arange(n_steps) * self.h
        supervisor = Supervisor(adaptation, self, plan, nav, log, k_used, k_after, carry, t)
        hook = HOOK_TYPE(supervisor)
        start = 0
        try:
            while True:
                rows, status = run(start, n_steps, period, hook)
                supervisor.rows_done = rows
                if status != HOOK_STOP:
                    break
                if supervisor.error is not None:
                    partial = self._trajectory(plan, log, k_used, k_after, rows, False,
                                               tuple(supervisor.adaptations), t)
                    raise supervisor.failure(partial)
                after = supervisor.pending
                supervisor.adaptations.append(Adaptation(rows * self.h, supervisor.navigation, after))
                supervisor.navigation, supervisor.pending = after, None
                run = self._loop(wpt, stop_early, noise, after, log, k_used, k_after, carry)
                start = rows
        finally:
            release_hook(hook)
        return self._trajectory(plan, log, k_used, k_after, rows, status == DIVERGED,
                                tuple(supervisor.adaptations), t)

    def _trajectory(self, plan: Waypoints, log: np.ndarray, k_used: np.ndarray, k_after: np.ndarray,
                    rows: int, diverged: bool, adaptations: tuple = (), t: np.ndarray | None = None) -> Trajectory:
        """Pack the first ``rows`` log columns as a :class:`Trajectory` (views, no copies)."""
        closed = ClosedLoopLog(log[:, :rows], k_used[:rows], k_after[:rows], bool(diverged))
        t = np.arange(rows) * self.h if t is None else t[:rows]
        n = plan.n
        leg = np.where(closed.k_used < n - 1, closed.k_used, -1).astype(np.int64)
        switched = np.flatnonzero(closed.k_after > closed.k_used)
        packed = self._pack(plan, closed, t)
        signals = packed.pop("signals", {})
        return Trajectory(
            vessel=self.name,
            waypoints=plan,
            h=self.h,
            t=_readonly(t),
            leg=_readonly(leg),
            switch_times=tuple(float(x) for x in t[switched]),
            reached_all=bool(rows > 0 and closed.k_after[-1] == n - 1),
            diverged=closed.diverged,
            signals=MappingProxyType({key: _readonly(v) for key, v in signals.items()}),
            adaptations=adaptations,
            **{key: _readonly(v) for key, v in packed.items()},
        )

    def with_navigation(self, **changes: Any) -> "Vessel":
        """A copy of this vessel with some navigation parameters changed."""
        return dataclasses.replace(self, navigation=dataclasses.replace(self.navigation, **changes))
