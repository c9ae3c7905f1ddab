"""What every vessel and every trajectory must satisfy, checked with errors that name the problem.

The search, the oracles, the recordings and the plugin rely on a few facts about a
vessel (its name, dimension, sample time, search half-width, plan and switching
distance) and on the shape of what it simulates (a :class:`~pytest_wpgen.vessels.Trajectory`).
The MSS vessels keep them by construction; a team's own simulator
(:class:`~pytest_wpgen.vessels.SimulatedVessel`) is checked here, where its values
enter pytest-wpgen, so that a mistake is reported as a sentence about the vessel
and not as a traceback from deep inside the search.

* :func:`check_plan`: a plan the vessel can follow (dimension, depth, spacing).
* :func:`check_vessel`: the facts a search needs about a vessel.
* :func:`trajectory_fields`: the fields of a Trajectory built from a user's samples
  (:meth:`Trajectory.from_samples <pytest_wpgen.vessels.Trajectory.from_samples>`).
* :func:`check_trajectory`: what a vessel's ``simulate`` returned.

A violation raises :class:`VesselContractError` (a ``ValueError``).  The search does
not turn it into a diverged case, as it does for an exception of the simulation
itself: a broken contract is a bug of the vessel, not a finding about navigation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from numbers import Real
from types import MappingProxyType
from typing import Any

import numpy as np

from ..frozen import frozen

from ..waypoints import Waypoints

__all__ = ["VesselContractError", "check_plan", "check_vessel", "trajectory_fields", "check_trajectory",
           "track_errors"]


class VesselContractError(ValueError):
    """A vessel, or what its ``simulate`` returned, breaks the documented vessel contract."""


def _is_number(x: Any) -> bool:
    return isinstance(x, Real) and not isinstance(x, bool) and math.isfinite(x)


def _positive(owner: str, name: str, value: Any, unit: str) -> float:
    if not _is_number(value) or value <= 0:
        raise VesselContractError(f"{owner}.{name} must be a positive number ({unit}); got {value!r}")
    return float(value)


# ---- plans ------------------------------------------------------------------------------
def check_plan(waypoints: Any, *, name: str, dim: int, r_switch: float, max_depth: float | None) -> Waypoints:
    """``waypoints`` as :class:`Waypoints`, or ``ValueError`` naming why vessel ``name`` cannot follow it.

    Refused: the wrong dimension (2 = x, y for a surface vessel; 3 = x, y, z down), a
    negative depth or one beyond ``max_depth`` (m), and a leg not longer than the
    switching distance ``r_switch`` (m; the waypoint would be switched past at once).
    """
    plan = Waypoints(waypoints)
    if plan.dim != dim:
        kind = "2-D (x, y) for a surface vessel" if dim == 2 else "3-D (x, y, z down) for an underwater vehicle"
        raise ValueError(f"{name} needs {kind} waypoints; got shape {plan.array.shape}")
    if dim == 3:
        depth = plan.array[:, 2]
        i = int(np.argmin(depth))
        if depth[i] < 0.0:
            raise ValueError(f"waypoint {i} has negative depth z = {depth[i]} m (NED, z down)")
        if max_depth is not None:
            i = int(np.argmax(depth))
            if depth[i] > max_depth:
                raise ValueError(f"waypoint {i} has depth z = {depth[i]} m, beyond the {name} rating of "
                                 f"{max_depth} m")
    legs = plan.leg_lengths
    i = int(np.argmin(legs))
    if legs[i] <= r_switch:
        raise ValueError(f"waypoints {i} and {i + 1} are {legs[i]:.3f} m apart, not more than R_switch = "
                         f"{r_switch} m (the guidance would switch past waypoint {i + 1} at once)")
    return plan


# ---- vessels ----------------------------------------------------------------------------
def check_vessel(vessel: Any) -> Any:
    """Return ``vessel`` if it offers what a search needs, else raise :class:`VesselContractError`.

    Checked: ``name`` (a non-empty str), ``dim`` (2 or 3), ``h`` (s), ``delta`` (m),
    ``r_switch`` (m) and ``min_wp_distance`` (m) positive numbers, ``max_depth`` None or
    positive, ``t_final`` None or positive, a callable ``simulate``, and a
    ``default_waypoints`` plan of dimension ``dim`` whose consecutive waypoints are at
    least ``min_wp_distance`` apart (the search space around a plan closer than that
    would be empty at the plan itself).
    """
    cls = type(vessel).__name__
    name = getattr(vessel, "name", None)
    if not isinstance(name, str) or not name.strip():
        raise VesselContractError(f"{cls}.name must be a non-empty string (the vessel's registered name); "
                                  f"got {name!r}")
    owner = f"vessel {name!r} ({cls})"
    dim = getattr(vessel, "dim", None)
    if dim not in (2, 3) or isinstance(dim, bool):
        raise VesselContractError(f"{owner}: dim must be 2 (surface vessel: x, y) or 3 (NED with depth); "
                                  f"got {dim!r}")
    _positive(owner, "h", getattr(vessel, "h", None), "sample time, s")
    _positive(owner, "delta", getattr(vessel, "delta", None), "search half-width, m")
    for optional, unit in (("max_depth", "m"), ("t_final", "s")):
        value = getattr(vessel, optional, None)
        if value is not None:
            _positive(owner, optional, value, unit)
    if not callable(getattr(vessel, "simulate", None)):
        raise VesselContractError(f"{owner} has no simulate(waypoints, t_final=None, stop_at_last_waypoint=True)")
    r_switch = _positive(owner, "r_switch", getattr(vessel, "r_switch", None), "switching distance, m")
    spacing = getattr(vessel, "min_wp_distance", None)
    if not _is_number(spacing) or spacing < 0:
        raise VesselContractError(f"{owner}: min_wp_distance must be a number >= 0 (m); got {spacing!r}")
    plan = getattr(vessel, "default_waypoints", None)
    if not isinstance(plan, Waypoints):
        raise VesselContractError(f"{owner}: default_waypoints must be a Waypoints (the plan under test); "
                                  f"got {type(plan).__name__}")
    if plan.dim != dim:
        raise VesselContractError(f"{owner}: default_waypoints are {plan.dim}-D but dim = {dim}")
    legs = plan.leg_lengths
    i = int(np.argmin(legs))
    if legs[i] < spacing:
        raise VesselContractError(
            f"{owner}: its plan is closer than its own min_wp_distance: waypoints {i} and {i + 1} of "
            f"default_waypoints are {legs[i]:.3f} m apart, less than min_wp_distance = {spacing} m "
            f"(R_switch = {r_switch} m + 1 m unless overridden); space the plan out or override min_wp_distance")
    try:
        check_plan(plan, name=name, dim=dim, r_switch=r_switch, max_depth=getattr(vessel, "max_depth", None))
    except ValueError as exc:
        raise VesselContractError(f"{owner}: its default_waypoints cannot be followed: {exc}") from None
    return vessel


# ---- trajectories -----------------------------------------------------------------------
def track_errors(plan: Waypoints, position: np.ndarray, leg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cross-track y_e and vertical-track z_e errors (m) of each sample from its active leg.

    ``position`` (K, 3) NED (m), ``leg`` (K,) active leg (-1: the last waypoint is
    active, measured from it along the last leg's bearing, as MSS's guidance does).
    y_e is positive to the right (east of a northbound leg), z_e positive below the
    leg's line; both as MSS's LOS/ALOS guidance define them.  z_e is zero for a 2-D plan.
    """
    wpt = plan.array
    n = plan.n
    k = np.where(leg < 0, n - 1, leg)                       # origin waypoint of the active leg
    bearing_leg = np.minimum(k, n - 2)                      # past the end: the last leg's bearing
    d = np.diff(wpt[:, :2], axis=0)
    pi_h = np.arctan2(d[:, 1], d[:, 0])[bearing_leg]
    dx = position[:, 0] - wpt[k, 0]
    dy = position[:, 1] - wpt[k, 1]
    y_e = -dx * np.sin(pi_h) + dy * np.cos(pi_h)
    if plan.dim == 2:
        return y_e, np.zeros_like(y_e)
    rise = -np.diff(wpt[:, 2])
    run = np.hypot(d[:, 0], d[:, 1])
    pi_v = np.where(k < n - 1, np.arctan2(rise, run)[bearing_leg], 0.0)   # level beyond the last waypoint
    along = np.cos(pi_h) * dx + np.sin(pi_h) * dy
    z_e = np.sin(pi_v) * along + np.cos(pi_v) * (position[:, 2] - wpt[k, 2])
    return y_e, z_e


def _readonly(a: np.ndarray) -> np.ndarray:
    return frozen(a)              # a user vessel's trajectory: no oracle may make it writable (no copy)


def _samples(what: str, value: Any, k: int, columns: int | None, dtype=np.float64) -> np.ndarray:
    """``value`` as a (k,) or (k, columns) array, or an error naming ``what`` and the shape expected."""
    try:
        array = np.array(value, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise VesselContractError(f"Trajectory.from_samples: {what} must be numbers: {exc}") from None
    expected = (k,) if columns is None else (k, columns)
    if array.shape != expected:
        shape = "(K,)" if columns is None else f"(K, {columns})"
        raise VesselContractError(f"Trajectory.from_samples: {what} must have shape {shape} = {expected} "
                                  f"(one row per sample of t); got {array.shape}")
    return array


def trajectory_fields(vessel: Any, waypoints: Any, h: Any, t: Any, position: Any, attitude: Any, leg: Any, *,
                      velocity: Any = None, cross_track: Any = None, vertical_track: Any = None,
                      signals: Mapping[str, Any] | None = None, diverged: bool = False) -> dict[str, Any]:
    """The validated fields of a :class:`~pytest_wpgen.vessels.Trajectory` from a user's samples.

    See :meth:`Trajectory.from_samples <pytest_wpgen.vessels.Trajectory.from_samples>` for the
    meaning of the arguments.  Samples from the first non-finite position or attitude on
    are dropped and the run is marked diverged (the MSS vessels' rule).
    """
    name = vessel if isinstance(vessel, str) else getattr(vessel, "name", None)
    if not isinstance(name, str) or not name:
        raise VesselContractError(f"Trajectory.from_samples: vessel must be a vessel or its name; got {vessel!r}")
    try:
        plan = Waypoints(waypoints)
    except ValueError as exc:
        raise VesselContractError(f"Trajectory.from_samples: waypoints: {exc}") from None
    if not _is_number(h) or h <= 0:
        raise VesselContractError(f"Trajectory.from_samples: h must be the sample time, a positive number of "
                                  f"seconds; got {h!r}")
    h = float(h)
    t = np.array(t, dtype=np.float64) if not isinstance(t, np.ndarray) else t.astype(np.float64)
    if t.ndim != 1 or t.size == 0:
        raise VesselContractError(f"Trajectory.from_samples: t must be a non-empty (K,) array of times (s); "
                                  f"got shape {t.shape}")
    k = t.shape[0]
    if not np.all(np.isfinite(t)):
        raise VesselContractError("Trajectory.from_samples: t has non-finite times")
    if k > 1:
        steps = np.diff(t)
        i = int(np.argmax(np.abs(steps - h)))
        if abs(steps[i] - h) > 1e-6 * h:
            raise VesselContractError(
                f"Trajectory.from_samples: samples must be h = {h} s apart (sample counts per leg are the "
                f"paper's sub-path lengths); t[{i + 1}] - t[{i}] = {float(steps[i])!r} s")
    position = np.array(position, dtype=np.float64)
    if plan.dim == 2 and position.ndim == 2 and position.shape[1] == 2:
        position = np.column_stack([position, np.zeros(position.shape[0])])      # a ship: z = 0
    position = _samples("position (x north, y east, z down; m)", position, k, 3)
    attitude = _samples("attitude (roll, pitch, yaw; rad)", attitude, k, 3)
    leg_values = np.asarray(leg)
    if leg_values.shape != (k,):
        raise VesselContractError(f"Trajectory.from_samples: leg must have shape (K,) = ({k},) (the active leg "
                                  f"of each sample of t); got {leg_values.shape}")
    if leg_values.size and not np.all(np.equal(np.mod(leg_values, 1), 0)):
        raise VesselContractError("Trajectory.from_samples: leg must hold integer leg indices")
    leg_values = leg_values.astype(np.int64)
    n_legs = plan.n - 1
    bad = (leg_values < -1) | (leg_values >= n_legs)
    if bad.any():
        i = int(np.argmax(bad))
        raise VesselContractError(f"Trajectory.from_samples: leg[{i}] = {leg_values[i]} is not a leg of a plan "
                                  f"with {plan.n} waypoints (0 .. {n_legs - 1}, or -1 once the last waypoint "
                                  f"is active)")
    active = np.where(leg_values < 0, n_legs, leg_values)
    back = np.flatnonzero(np.diff(active) < 0)
    if back.size:
        i = int(back[0]) + 1
        raise VesselContractError(f"Trajectory.from_samples: the active leg goes back from {leg_values[i - 1]} to "
                                  f"{leg_values[i]} at t = {t[i]} s; legs only advance (-1, the last waypoint "
                                  f"active, comes last)")
    velocity = np.zeros((k, 6)) if velocity is None else _samples("velocity (u, v, w m/s; p, q, r rad/s)",
                                                                 velocity, k, 6)
    computed_y_e, computed_z_e = track_errors(plan, position, leg_values)
    cross_track = computed_y_e if cross_track is None else _samples("cross_track (m)", cross_track, k, None)
    vertical_track = computed_z_e if vertical_track is None else _samples("vertical_track (m)",
                                                                          vertical_track, k, None)
    extra = {}
    for key, value in dict(signals or {}).items():
        if not isinstance(key, str):
            raise VesselContractError(f"Trajectory.from_samples: signal names must be strings; got {key!r}")
        extra[key] = _samples(f"signal {key!r}", value, k, None)

    # the state became non-finite: keep the finite samples before it, as the MSS vessels do
    finite = np.isfinite(position).all(axis=1) & np.isfinite(attitude).all(axis=1)
    rows = k if finite.all() else int(np.argmin(finite))
    roll_pitch = np.abs(attitude[:rows, :2])
    if roll_pitch.size and roll_pitch.max() > math.pi:
        i, j = np.unravel_index(int(np.argmax(roll_pitch)), roll_pitch.shape)
        raise VesselContractError(
            f"Trajectory.from_samples: attitude is in radians; {('roll', 'pitch')[j]} reaches "
            f"{float(attitude[i, j])!r} at t = {float(t[i])} s (degrees?)")
    diverged = bool(diverged) or rows < k
    cut = slice(0, rows)
    t, leg_values = t[cut], leg_values[cut]
    # a switch is the first sample on the new leg; a sample that passes two waypoints counts twice
    switch_times = tuple(np.repeat(t[1:], np.diff(active[cut])).tolist())
    return {
        "vessel": name,
        "waypoints": plan,
        "h": h,
        "t": _readonly(t),
        "position": _readonly(position[cut]),
        "attitude": _readonly(attitude[cut]),
        "velocity": _readonly(velocity[cut]),
        "leg": _readonly(leg_values),
        "cross_track": _readonly(cross_track[cut]),
        "vertical_track": _readonly(vertical_track[cut]),
        "switch_times": switch_times,
        "reached_all": bool(rows > 0 and leg_values[-1] == -1),
        "diverged": diverged,
        "signals": MappingProxyType({key: _readonly(v[cut]) for key, v in extra.items()}),
    }


def check_trajectory(vessel: Any, plan: Waypoints, result: Any) -> Any:
    """``result`` if it is a Trajectory of ``vessel`` over ``plan``, else :class:`VesselContractError`."""
    from .base import Trajectory

    owner = f"{type(vessel).__name__}.simulate (vessel {getattr(vessel, 'name', '?')!r})"
    if not isinstance(result, Trajectory):
        raise VesselContractError(f"{owner} returned {type(result).__name__}, not a Trajectory; build one from "
                                  f"your samples with Trajectory.from_samples(...)")
    if result.vessel != vessel.name:
        raise VesselContractError(f"{owner} returned a trajectory of vessel {result.vessel!r}")
    if result.waypoints != plan:
        raise VesselContractError(f"{owner} returned a trajectory over other waypoints than it was given")
    if result.h != vessel.h:
        raise VesselContractError(f"{owner} returned samples h = {result.h} s apart; the vessel's h is {vessel.h} s")
    k = np.shape(result.t)[0]
    for field_name, columns in (("position", 3), ("attitude", 3), ("velocity", 6), ("leg", None),
                                ("cross_track", None), ("vertical_track", None)):
        expected = (k,) if columns is None else (k, columns)
        if np.shape(getattr(result, field_name)) != expected:
            raise VesselContractError(f"{owner} returned {field_name} of shape "
                                      f"{np.shape(getattr(result, field_name))}; expected {expected} "
                                      f"(build trajectories with Trajectory.from_samples)")
    if not result.diverged and not np.all(np.isfinite(result.position)):
        raise VesselContractError(f"{owner} returned non-finite positions in a run not marked diverged "
                                  f"(Trajectory.from_samples marks such a run diverged)")
    return result
