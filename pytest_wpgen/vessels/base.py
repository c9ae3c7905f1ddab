"""The vessel contract: :class:`Vessel` (what a simulator offers) and :class:`Trajectory`.

A vessel is a frozen dataclass of parameters plus compiled pure functions over
flat float64 arrays (see each vessel module for its state layout).  Python only
validates the plan, prepares arrays, calls one compiled closed-loop function and
packs its log into a :class:`Trajectory`.

Every vessel runs lockstep batches (:mod:`.kernel.lockstep`): its module provides

* ``_initial_lanes(wpt, n_wpt, navigation, carry)``: fills the carried state, a
  (n_carry, L) float64 array holding everything a step hands to the next, one
  column per lane (vessel state first, then the guidance, observer, integrator and
  estimator states; layout in the module);
* ``_lockstep(lean, wpt, n_wpt, noise, navigation)``: the compiled, resumable
  closed loop (:func:`.kernel.lockstep.make_closed_loop` or its block form) writing the
  full or lean log, and its arguments.

:meth:`Vessel.simulate` is a batch of one; with an adaptation callback the loop is
resumed after every navigation change (:meth:`Vessel._run_adapted`).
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

from ..frozen import frozen
from ..waypoints import Waypoints
from .adaptation import (DIVERGED, HOOK_STOP, HOOK_TYPE, NO_HOOK, Adaptation, AdaptationError, Supervisor,
                         adaptation_steps, release_hook)
from .contract import check_plan, trajectory_fields
from .kernel.lockstep import MAX_LANES, RUNNING, lane_capacity
from .kernel.logs import (LEAN_NAMES, LEG_DTYPE, ROW_ATTITUDE, ROW_POSITION, ROW_SIGNALS, ROW_VELOCITY, ROW_Y_E,
                          ROW_Z_E, LaneLayout, lean_rows)

__all__ = ["Vessel", "Trajectory", "LeanTrajectory", "ClosedLoopLog", "record_type", "to_record", "check_parameters",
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


def leg_counts(leg: np.ndarray, n_legs: int) -> np.ndarray:
    """(n_legs,) int64 samples per leg of a per-sample leg index (K,) (-1: past the last leg, not counted)."""
    return np.bincount(np.asarray(leg, dtype=np.int64) + 1, minlength=n_legs + 1)[1:n_legs + 1]


def _readonly(a: np.ndarray) -> np.ndarray:
    """``a`` as an array that ``setflags(write=True)`` cannot make writable again
    (:func:`~pytest_wpgen.frozen.frozen`, no copy): what a :class:`Trajectory` holds."""
    return frozen(a)


def _read_only_view(a: np.ndarray) -> np.ndarray:
    """A read-only view of ``a`` (no copy: the search reads thousands of lean logs)."""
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
        return leg_counts(self.leg, self.n_legs)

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


@dataclass(frozen=True, eq=False)
class LeanTrajectory:
    """What the search reads of one run (``simulate_batch(..., log="lean")``): a few signals per sample.

    The same values as the :class:`Trajectory` of the same run, for the fields the
    objectives and the sub-path classification read.  Attributes (K samples at ``h`` s;
    read-only arrays):

    leg : (K,) active leg 0..N-2 of each sample, -1 once the last waypoint is active.
    x, y, z : (K,) NED position (m); z = 0 for a ship.
    roll, pitch, yaw : (K,) rad (zeros where the model has no such state).
    surge, sway : (K,) body speeds u, v (m/s); for the Mariner u is the full speed U0 + u'.
    switch_times, reached_all, diverged : as :class:`Trajectory`.
    """

    vessel: str
    waypoints: Waypoints
    h: float
    leg: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    yaw: np.ndarray
    surge: np.ndarray
    sway: np.ndarray
    switch_times: tuple[float, ...]
    reached_all: bool
    diverged: bool

    @classmethod
    def from_trajectory(cls, trajectory: "Trajectory") -> "LeanTrajectory":
        """The lean record of a full trajectory (views, no copies)."""
        tr = trajectory
        return cls(vessel=tr.vessel, waypoints=tr.waypoints, h=tr.h, leg=tr.leg,
                   x=tr.position[:, 0], y=tr.position[:, 1], z=tr.position[:, 2],
                   roll=tr.attitude[:, 0], pitch=tr.attitude[:, 1], yaw=tr.attitude[:, 2],
                   surge=tr.velocity[:, 0], sway=tr.velocity[:, 1], switch_times=tr.switch_times,
                   reached_all=tr.reached_all, diverged=tr.diverged)

    @property
    def n_samples(self) -> int:
        return int(self.leg.shape[0])

    @property
    def t(self) -> np.ndarray:
        """(K,) s."""
        return _readonly(np.arange(self.n_samples) * self.h)

    @property
    def position(self) -> np.ndarray:
        """(K, 3) NED position (m) (a new array)."""
        return _readonly(np.column_stack((self.x, self.y, self.z)))

    @property
    def attitude(self) -> np.ndarray:
        """(K, 3) roll, pitch, yaw (rad) (a new array)."""
        return _readonly(np.column_stack((self.roll, self.pitch, self.yaw)))

    @property
    def n_legs(self) -> int:
        return self.waypoints.n - 1

    def leg_counts(self) -> np.ndarray:
        """(N-1,) number of samples on each leg (the paper's |sp_i|); 0 for a leg never reached."""
        return leg_counts(self.leg, self.n_legs)

    @property
    def duration(self) -> float:
        return float((self.n_samples - 1) * self.h) if self.n_samples else 0.0


@dataclass(frozen=True)
class ClosedLoopLog:
    """What a compiled closed loop hands back to Python, before packing."""

    rows: np.ndarray          # float64 log, vessel-specific layout (see the vessel module)
    k_used: np.ndarray        # (K,) int64 active waypoint index used for the row's command
    k_after: np.ndarray       # (K,) int64 index after the guidance call
    diverged: bool


@dataclass(eq=False)
class _Lanes:
    """The arrays of one lockstep run (lane-last layout) and its compiled loop with the vessel's arguments."""

    n_lanes: int
    n_steps: int
    wpt: np.ndarray
    n_wpt: np.ndarray
    noise: np.ndarray
    has_noise: bool
    carry: np.ndarray
    log: np.ndarray
    legs: np.ndarray
    status: np.ndarray
    rows: np.ndarray
    k_end: np.ndarray
    stop_early: bool
    loop: Any
    args: tuple

    def call(self, start: int, period: int, hook: Any, args: tuple) -> tuple:
        """The loop's arguments: run from step ``start``, calling ``hook`` every ``period`` steps (0: never)."""
        return (start, self.n_steps, period, hook, self.n_lanes, self.carry, self.log, self.legs, self.n_wpt,
                self.stop_early, self.has_noise, self.status, self.rows, self.k_end, args)


class Vessel(abc.ABC):
    """A simulated vessel with its MSS navigation (guidance + autopilots).

    Subclasses are frozen dataclasses whose fields are the model parameters and
    the navigation parameters (``navigation``); class attributes describe the
    vessel for the search: ``name``, ``dim`` (2 or 3), ``h`` (s), ``t_final`` (s),
    ``delta`` (search half-width, m), ``max_depth`` (m, None for a ship), ``compile_seconds``
    (about how long compiling one of its closed loops takes, once per machine: s, measured
    on a quiet 2-core machine).
    """

    name: ClassVar[str]
    dim: ClassVar[int]
    h: ClassVar[float]
    t_final: ClassVar[float]
    delta: ClassVar[float]
    max_depth: ClassVar[float | None] = None
    compile_seconds: ClassVar[float] = 30.0
    navigation: Any

    # ---- what subclasses provide -----------------------------------------
    #: a lockstep kernel's rows: its carried state, its full and lean logs (:class:`.kernel.logs.LaneLayout`)
    _layout: ClassVar[LaneLayout]

    @property
    @abc.abstractmethod
    def default_waypoints(self) -> Waypoints:
        """The MSS script's default plan."""

    #: lanes per ``simulate_batch`` call that a search groups a large batch into (at least two
    #: vectors): a call's cost per step is its lanes plus a fixed part (the skeleton's stop
    #: checks, the step call, shared phases), which a larger call spreads over more lanes.
    #: Measured per kernel (``benchmarks/bench_search.py``); a vessel whose kernel does not gain
    #: from it states a smaller number.
    call_lanes: ClassVar[int] = 16

    def _initial_lanes(self, wpt: np.ndarray, n_wpt: np.ndarray, navigation: Any, carry: np.ndarray) -> None:
        """Fill ``carry`` (``_layout.n_carry``, B) with the state of step 0 of each lane (lockstep kernels)."""
        raise NotImplementedError

    def _lockstep(self, lean: bool, wpt: np.ndarray, n_wpt: np.ndarray, noise: np.ndarray,
                  navigation: Any) -> tuple[Callable, tuple]:
        """``(closed_loop, args)``: the compiled :func:`.kernel.lockstep.make_closed_loop` loop writing the
        full (or ``lean``) log, and its ``args`` for ``navigation`` (lockstep kernels)."""
        raise NotImplementedError

    @abc.abstractmethod
    def _state_fields(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position (3,), attitude (3,), velocity (6,)) of a raw state, as a log row holds them."""

    def _pack(self, plan: Waypoints, log: ClosedLoopLog, t: np.ndarray) -> dict[str, Any]:
        """The Trajectory fields as views of the log rows (the shared layout, ``ROW_*``)."""
        rows = log.rows
        return {
            "position": rows[ROW_POSITION:ROW_POSITION + 3].T,
            "attitude": rows[ROW_ATTITUDE:ROW_ATTITUDE + 3].T,
            "velocity": rows[ROW_VELOCITY:ROW_VELOCITY + 6].T,
            "cross_track": rows[ROW_Y_E],
            "vertical_track": rows[ROW_Z_E],
            "signals": {name: rows[ROW_SIGNALS + j] for j, name in enumerate(self._layout.signals)},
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
        nav, period, t_final = self._check_run(navigation, adaptation, adaptation_period, t_final)
        plan = self.validate_plan(waypoints, nav)
        n_steps = int(round(t_final / self.h)) + 1
        return self._run_lanes([plan], n_steps, stop_at_last_waypoint, [noise_seed], nav, False,
                               adaptation, period)[0]

    def _check_run(self, navigation: Any, adaptation: Any, adaptation_period: Any, t_final: Any):
        """``(navigation, adaptation period in steps, t_final)`` checked, or the error naming the bad one."""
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
        if t_final is None:
            t_final = self.t_final
        try:
            t_final = float(t_final)
        except (TypeError, ValueError):
            raise ValueError(f"t_final must be a positive number of seconds; got {t_final!r}") from None
        if not math.isfinite(t_final) or t_final <= 0.0:
            raise ValueError(f"t_final must be a positive number of seconds; got {t_final}")
        return nav, period, t_final

    def simulate_batch(self, plans: Any, t_final: float | None = None, stop_at_last_waypoint: bool = True,
                       noise_seeds: Any = None, navigation: Any = None,
                       adaptation: Callable[[Any], Any] | None = None, adaptation_period: float = 1.0,
                       log: str = "full") -> list:
        """Simulate several plans (a sequence of waypoint sets) with one navigation.

        Returns one result per plan, in order: a :class:`Trajectory` (``log="full"``),
        exactly what :meth:`simulate` gives for that plan, or a :class:`LeanTrajectory`
        (``log="lean"``: only what the search reads, a fraction of the memory).
        ``noise_seeds`` is None or one seed (int or None) per plan.  Vessels with a
        lockstep kernel run the plans side by side on the vector units; a lane's
        result never depends on the other plans of the batch.  With an ``adaptation``
        callback the plans run one after the other (B = 1; the callback sees one run
        at a time), as they do for a vessel whose class overrides :meth:`simulate` (the
        batch then means what its ``simulate`` means).  Other arguments as :meth:`simulate`.
        """
        if log not in ("full", "lean"):
            raise ValueError(f"log must be 'full' or 'lean'; got {log!r}")
        if isinstance(plans, (str, bytes)) or not hasattr(plans, "__len__"):
            raise TypeError(f"simulate_batch needs a sequence of waypoint sets; got {type(plans).__name__}")
        plans = list(plans)
        if noise_seeds is None:
            noise_seeds = [None] * len(plans)
        else:
            noise_seeds = list(noise_seeds)
            if len(noise_seeds) != len(plans):
                raise ValueError(f"noise_seeds has {len(noise_seeds)} entries for {len(plans)} plans")
        given_t_final = t_final
        nav, period, t_final = self._check_run(navigation, adaptation, adaptation_period, t_final)
        checked = []
        for j, plan in enumerate(plans):
            try:
                checked.append(self.validate_plan(plan, nav))
            except (ValueError, TypeError) as exc:
                raise type(exc)(f"plan {j}: {exc}") from exc
        lean = log == "lean"
        if not checked:
            return []
        own_simulate = type(self).simulate is not Vessel.simulate      # a subclass's simulate() keeps its meaning
        if adaptation is not None or own_simulate:
            options = dict(t_final=given_t_final, stop_at_last_waypoint=stop_at_last_waypoint, navigation=navigation)
            if adaptation is not None:
                options.update(adaptation=adaptation, adaptation_period=adaptation_period)
            results = [self.simulate(plan, noise_seed=seed, **options) for plan, seed in zip(checked, noise_seeds)]
            return [LeanTrajectory.from_trajectory(r) for r in results] if lean else results
        n_steps = int(round(t_final / self.h)) + 1
        return self._run_lanes(checked, n_steps, stop_at_last_waypoint, noise_seeds, nav, lean, None, 0)

    def _run_lanes(self, plans: list, n_steps: int, stop_at_last_waypoint: bool, noise_seeds: list,
                   nav: Any, lean: bool, adaptation: Callable | None, period: int) -> list:
        """Run validated ``plans`` in lockstep (one lane each, chunks of ``MAX_LANES``); one result per lane."""
        if len(plans) > MAX_LANES:
            return [result for j in range(0, len(plans), MAX_LANES)
                    for result in self._run_lanes(plans[j:j + MAX_LANES], n_steps, stop_at_last_waypoint,
                                                  noise_seeds[j:j + MAX_LANES], nav, lean, adaptation, period)]
        lanes = self._lanes(plans, n_steps, stop_at_last_waypoint, noise_seeds, nav, lean)
        carry, log, legs, status, rows, k_end = lanes.carry, lanes.log, lanes.legs, lanes.status, lanes.rows, lanes.k_end

        def run(start, period, hook, args):
            lanes.loop(*lanes.call(start, period, hook, args))

        adaptations: tuple = ()
        if adaptation is None:
            run(0, 0, NO_HOOK, lanes.args)
        else:
            adaptations = self._run_adapted(plans[0], nav, adaptation, period, log, legs, carry, status, rows,
                                            k_end, run, lanes.wpt, lanes.n_wpt, lanes.noise)
        if not lean:            # full trajectories reach oracles: their views must stay read-only (no copy)
            log, legs = frozen(log), frozen(legs)
        results = []
        for b, plan in enumerate(plans):
            r = int(rows[b])
            lane_legs = legs[:r, b]
            switched = np.flatnonzero(np.diff(lane_legs.astype(np.int64)) > 0)
            t_switch = [float(i) * self.h for i in switched]
            if r > 0 and k_end[b] > lane_legs[-1]:
                t_switch.append((r - 1) * self.h)
            leg = np.where(lane_legs < plan.n - 1, lane_legs, -1).astype(np.int64)
            common = dict(vessel=self.name, waypoints=plan, h=self.h,
                          leg=(_read_only_view if lean else _readonly)(leg),
                          switch_times=tuple(t_switch), reached_all=bool(r > 0 and k_end[b] == plan.n - 1),
                          diverged=bool(status[b] == DIVERGED))
            lane = log[:r, :, b].T                       # (rows, samples) views
            if lean:
                index = lean_rows(self._layout.lean)
                zeros = _read_only_view(np.zeros(r))
                fields = {name: (_read_only_view(lane[index[name]]) if name in index else zeros)
                          for name in LEAN_NAMES}
                results.append(LeanTrajectory(**common, **fields))
            else:
                closed = ClosedLoopLog(lane, lane_legs, lane_legs, common["diverged"])
                t = np.arange(r) * self.h
                packed = self._pack(plan, closed, t)
                signals = packed.pop("signals", {})
                results.append(Trajectory(
                    t=_readonly(t), adaptations=adaptations,
                    signals=MappingProxyType({key: _readonly(v) for key, v in signals.items()}),
                    **common, **{key: _readonly(v) for key, v in packed.items()}))
        return results

    def _lanes(self, plans: list, n_steps: int, stop_at_last_waypoint: bool, noise_seeds: list, nav: Any,
               lean: bool) -> "_Lanes":
        """The arrays and the compiled loop of one lockstep run of validated ``plans`` (at most ``MAX_LANES``)."""
        n_lanes = len(plans)
        capacity = lane_capacity(n_lanes)
        n_max = max(plan.n for plan in plans)
        wpt = np.empty((capacity, n_max, self.dim))
        n_wpt = np.empty(capacity, dtype=np.int64)
        for b in range(capacity):
            plan = plans[b] if b < n_lanes else plans[0]     # spare lanes hold a valid plan, never run
            wpt[b, :plan.n] = plan.array
            wpt[b, plan.n:] = plan.array[-1]                # padding, never read
            n_wpt[b] = plan.n
        has_noise = any(seed is not None for seed in noise_seeds)
        n_noise = self._noise(np.random.default_rng(0), 1).shape[1]
        noise = np.zeros((n_steps if has_noise else 1, n_noise, capacity))
        for b, seed in enumerate(noise_seeds):
            if seed is not None:
                noise[:, :, b] = self._noise(np.random.default_rng(seed), n_steps)
        n_rows = len(self._layout.lean) if lean else self._layout.n_rows
        carry = np.empty((self._layout.n_carry, capacity))
        self._initial_lanes(wpt, n_wpt, nav, carry)
        loop, args = self._lockstep(lean, wpt, n_wpt, noise, nav)
        return _Lanes(n_lanes=n_lanes, n_steps=n_steps, wpt=wpt, n_wpt=n_wpt, noise=noise, has_noise=has_noise,
                      carry=carry, log=np.empty((n_steps, n_rows, capacity)),
                      legs=np.empty((n_steps, capacity), dtype=LEG_DTYPE),
                      status=np.full(capacity, RUNNING, dtype=np.int64), rows=np.zeros(capacity, dtype=np.int64),
                      k_end=np.zeros(capacity, dtype=np.int64), stop_early=bool(stop_at_last_waypoint),
                      loop=loop, args=args)

    def kernel_ready(self, lanes: int = 1, log: str = "lean") -> bool:
        """Whether a batch of ``lanes`` plans (``log`` as in :meth:`simulate_batch`) runs without compiling:
        its compiled closed loop is loaded in this process or in numba's cache on disk.

        False means the next such batch first compiles the simulator (tens of seconds, once
        per machine); callers say so before they start.  A vessel that simulates in Python
        (its class overrides :meth:`simulate`) has nothing to compile.
        """
        from .kernel import is_cached

        if type(self).simulate is not Vessel.simulate:
            return True
        plan = self.validate_plan(self.default_waypoints, self.navigation)
        count = min(max(int(lanes), 1), MAX_LANES)
        run = self._lanes([plan] * count, 2, True, [None] * count, self.navigation, log == "lean")
        return is_cached(run.loop, run.call(0, 0, NO_HOOK, run.args))

    def _run_adapted(self, plan, nav, adaptation, period, log, legs, carry, status, rows, k_end, run,
                     wpt, n_wpt, noise) -> tuple:
        """One lane (B = 1) under an adaptation callback: resume the loop after every change."""
        n_steps = log.shape[0]
        t = np.arange(n_steps) * self.h
        supervisor = Supervisor(adaptation, self, plan, nav, log[:, :, 0].T, legs[:, 0], None, carry[:, 0], t,
                                k_row=self._layout.row_k)
        hook = HOOK_TYPE(supervisor)
        start = 0
        args = None
        try:
            while True:
                if args is None:
                    args = self._lockstep(False, wpt, n_wpt, noise, supervisor.navigation)[1]
                run(start, period, hook, args)
                done = int(rows[0])
                supervisor.rows_done = done
                if status[0] != HOOK_STOP:
                    break
                if supervisor.error is not None:
                    partial = self._lane_trajectory_for_error(plan, log, legs, carry, done, supervisor)
                    raise supervisor.failure(partial)
                after = supervisor.pending
                supervisor.adaptations.append(Adaptation(done * self.h, supervisor.navigation, after))
                supervisor.navigation, supervisor.pending = after, None
                args = None
                status[0] = RUNNING
                start = done
        finally:
            release_hook(hook)
        return tuple(supervisor.adaptations)

    def _lane_trajectory_for_error(self, plan, log, legs, carry, rows, supervisor) -> Trajectory:
        """The run so far of an adapted lane whose callback failed (for ``AdaptationError.trajectory``)."""
        lane_legs = legs[:rows, 0]
        k_after = np.append(lane_legs[1:], int(carry[self._layout.row_k, 0])).astype(np.int64) if rows else lane_legs
        return self._trajectory(plan, log[:, :, 0].T, lane_legs.astype(np.int64), k_after, rows, False,
                                tuple(supervisor.adaptations))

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
