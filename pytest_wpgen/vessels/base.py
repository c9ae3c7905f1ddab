"""The vessel contract: :class:`Vessel` (what a simulator offers) and :class:`Trajectory`.

A vessel is a frozen dataclass of parameters plus compiled pure functions over
flat float64 arrays (see each vessel module for its state layout).  Python only
validates the plan, prepares arrays, calls one compiled closed-loop function and
packs its log into a :class:`Trajectory`.
"""

from __future__ import annotations

import abc
import dataclasses
import math
from collections import namedtuple
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from ..waypoints import Waypoints

__all__ = ["Vessel", "Trajectory", "ClosedLoopLog", "record_type", "to_record"]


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
    @property
    @abc.abstractmethod
    def default_waypoints(self) -> Waypoints:
        """The MSS script's default plan."""

    @abc.abstractmethod
    def _run(self, wpt: np.ndarray, n_steps: int, stop_at_last_waypoint: bool,
             noise: np.ndarray, navigation: Any) -> ClosedLoopLog:
        """Run the compiled closed loop (see the vessel module for the log columns)."""

    @abc.abstractmethod
    def _pack(self, plan: Waypoints, log: ClosedLoopLog, t: np.ndarray) -> dict[str, Any]:
        """Map log columns to the Trajectory fields position/attitude/velocity/..."""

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
        plan = Waypoints(waypoints)
        nav = self.navigation if navigation is None else navigation
        if plan.dim != self.dim:
            kind = "2-D (x, y) for a surface vessel" if self.dim == 2 else "3-D (x, y, z down) for an underwater vehicle"
            raise ValueError(f"{self.name} needs {kind} waypoints; got shape {plan.array.shape}")
        if self.dim == 3:
            depth = plan.array[:, 2]
            i = int(np.argmin(depth))
            if depth[i] < 0.0:
                raise ValueError(f"waypoint {i} has negative depth z = {depth[i]} m (NED, z down)")
            if self.max_depth is not None:
                i = int(np.argmax(depth))
                if depth[i] > self.max_depth:
                    raise ValueError(
                        f"waypoint {i} has depth z = {depth[i]} m, beyond the {self.name} rating of "
                        f"{self.max_depth} m"
                    )
        legs = plan.leg_lengths
        i = int(np.argmin(legs))
        if legs[i] <= nav.r_switch:
            raise ValueError(
                f"waypoints {i} and {i + 1} are {legs[i]:.3f} m apart, not more than R_switch = "
                f"{nav.r_switch} m (MSS refuses such a plan)"
            )
        return plan

    def simulate(self, waypoints: Any = None, t_final: float | None = None,
                 stop_at_last_waypoint: bool = True, noise_seed: int | None = None,
                 navigation: Any = None) -> Trajectory:
        """Simulate the closed loop over ``waypoints`` (default: the MSS plan).

        ``t_final`` (s) defaults to the MSS script's; with ``stop_at_last_waypoint``
        the run ends at the row where the last waypoint becomes active (no later
        row belongs to a leg, so per-leg sample counts are unchanged).  With a
        ``noise_seed`` the MSS measurement noise is switched on, reproducibly.
        ``navigation`` replaces the vessel's navigation parameters for this run.
        """
        if waypoints is None:
            waypoints = self.default_waypoints
        nav = self.navigation if navigation is None else navigation
        if not isinstance(nav, type(self.navigation)):
            raise TypeError(
                f"navigation for {self.name} must be a {type(self.navigation).__name__}, "
                f"got {type(nav).__name__}"
            )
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
        log = self._run(np.ascontiguousarray(plan.array), n_steps, bool(stop_at_last_waypoint), noise, nav)
        k = log.k_used.shape[0]
        t = np.arange(k) * self.h
        n = plan.n
        leg = np.where(log.k_used < n - 1, log.k_used, -1).astype(np.int64)
        switched = np.flatnonzero(log.k_after > log.k_used)
        packed = self._pack(plan, log, t)
        signals = packed.pop("signals", {})
        return Trajectory(
            vessel=self.name,
            waypoints=plan,
            h=self.h,
            t=_readonly(t),
            leg=_readonly(leg),
            switch_times=tuple(float(x) for x in t[switched]),
            reached_all=bool(k > 0 and log.k_after[-1] == n - 1),
            diverged=bool(log.diverged),
            signals=MappingProxyType({key: _readonly(v) for key, v in signals.items()}),
            **{key: _readonly(v) for key, v in packed.items()},
        )

    def with_navigation(self, **changes: Any) -> "Vessel":
        """A copy of this vessel with some navigation parameters changed."""
        return dataclasses.replace(self, navigation=dataclasses.replace(self.navigation, **changes))
