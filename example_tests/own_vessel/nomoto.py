"""A small survey boat written against pytest-wpgen's vessel contract only: an example to copy.

The closed loop, sampled every ``h`` s (NED, metres, radians):

* **model** — a first-order Nomoto yaw model at constant speed U,
  ``T r' + r = K delta``, ``psi' = r``, ``x' = U cos psi``, ``y' = U sin psi``, with a
  rudder that follows its command at a limited rate and stops at +-``rudder_limit``;
* **guidance** — line-of-sight: on the leg from waypoint k to k+1 with bearing pi_k,
  ``psi_d = pi_k - atan(y_e / lookahead)``; the next waypoint becomes active when the
  boat is less than ``r_switch`` short of the active one along the leg;
* **autopilot** — a PID on the heading error, tuned by pole placement on the Nomoto
  model (natural frequency ``wn``, damping ``zeta``), with its integral clamped.

The loop is one ``numba`` function over scalars (about 10 ms for the whole plan);
nothing in pytest-wpgen requires numba: a numpy or plain-Python loop works the same,
just slower.  The class is defined at module level, so that it pickles to worker
processes and Dask workers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from pytest_wpgen import Waypoints
from pytest_wpgen.vessels import SimulatedVessel, Trajectory


@dataclass(frozen=True)
class NomotoModel:
    """The boat: Nomoto gain and time constant, speed, rudder limits."""

    speed: float = 2.0                           # U, m/s
    gain: float = 0.25                           # K, 1/s
    time_constant: float = 5.0                   # T, s
    rudder_limit: float = math.radians(30.0)     # rad
    rudder_rate: float = math.radians(3.0)       # rad/s


@dataclass(frozen=True)
class NomotoNavigation:
    """The navigation under test: LOS guidance and the PID heading autopilot."""

    lookahead: float = 40.0      # LOS look-ahead distance, m
    r_switch: float = 10.0       # switching distance, m
    wn: float = 0.25             # closed-loop natural frequency of the heading loop, rad/s
    zeta: float = 0.8            # its relative damping
    integral_limit: float = 0.5  # clamp of the heading-error integral, rad s


@njit(cache=True)
def _wrap(angle):
    """Angle in [-pi, pi) (rad)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def _closed_loop(wpt, n_steps, h, stop_early, speed, gain, time_constant, rudder_limit, rudder_rate,
                 lookahead, r_switch, kp, kd, ki, integral_limit):
    """Run up to ``n_steps`` samples from the first waypoint, heading along the first leg.

    Returns ``(rows, log, leg)``: the samples written, a (6, n_steps) log of x, y, psi,
    r, rudder angle, rudder command, and the active leg of each sample (-1 once the
    last waypoint is active).  A sample logs the state at its time with the commands
    computed from it; a switch shows on the first sample of the new leg.
    """
    n = wpt.shape[0]
    log = np.empty((6, n_steps))
    leg = np.empty(n_steps, dtype=np.int64)
    x, y = wpt[0, 0], wpt[0, 1]
    psi = math.atan2(wpt[1, 1] - wpt[0, 1], wpt[1, 0] - wpt[0, 0])
    r = 0.0
    rudder = 0.0
    integral = 0.0
    k = 0                                      # active waypoint: the leg runs from k to k + 1
    rows = 0
    for i in range(n_steps):
        # guidance: switch, then steer along the active leg (the last leg's bearing after the end)
        if k < n - 1:
            bearing = math.atan2(wpt[k + 1, 1] - wpt[k, 1], wpt[k + 1, 0] - wpt[k, 0])
            length = math.hypot(wpt[k + 1, 0] - wpt[k, 0], wpt[k + 1, 1] - wpt[k, 1])
            along = (x - wpt[k, 0]) * math.cos(bearing) + (y - wpt[k, 1]) * math.sin(bearing)
            if length - along < r_switch:
                k += 1
        j = min(k, n - 2)
        bearing = math.atan2(wpt[j + 1, 1] - wpt[j, 1], wpt[j + 1, 0] - wpt[j, 0])
        y_e = -(x - wpt[k, 0]) * math.sin(bearing) + (y - wpt[k, 1]) * math.cos(bearing)
        psi_d = bearing - math.atan(y_e / lookahead)
        # autopilot: PID on the heading error, integral clamped
        error = _wrap(psi - psi_d)
        command = -(kp * error + kd * r + ki * integral)
        command = min(max(command, -rudder_limit), rudder_limit)
        log[0, i] = x
        log[1, i] = y
        log[2, i] = psi
        log[3, i] = r
        log[4, i] = rudder
        log[5, i] = command
        leg[i] = k if k < n - 1 else -1
        rows = i + 1
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(psi)):
            break
        if stop_early and k == n - 1:
            break
        integral = min(max(integral + h * error, -integral_limit), integral_limit)
        # rudder servo (rate limited) and Nomoto yaw, integrated by Euler over one sample
        rate = min(max((command - rudder) / h, -rudder_rate), rudder_rate)
        rudder = min(max(rudder + h * rate, -rudder_limit), rudder_limit)
        x += h * speed * math.cos(psi)
        y += h * speed * math.sin(psi)
        psi += h * r
        r += h * (gain * rudder - r) / time_constant
    return rows, log, leg


@dataclass(frozen=True)
class NomotoShip(SimulatedVessel):
    """A 6 m survey boat: Nomoto yaw model, LOS guidance, PID heading autopilot."""

    name = "nomoto"
    dim = 2                  # surface vessel: waypoints (x north, y east)
    h = 0.1                  # s
    delta = 40.0             # search half-width, m
    t_final = 1500.0         # s

    model: NomotoModel = NomotoModel()
    navigation: NomotoNavigation = NomotoNavigation()

    @property
    def default_waypoints(self) -> Waypoints:
        """A survey pattern: out, across and back, ~1.1 km."""
        return Waypoints([[0.0, 0.0], [250.0, 0.0], [250.0, 150.0], [50.0, 200.0], [50.0, 400.0],
                          [250.0, 600.0]])

    @property
    def r_switch(self) -> float:
        return self.navigation.r_switch

    def pid_gains(self) -> tuple[float, float, float]:
        """(kp, kd, ki) placing the heading loop's poles at ``wn``, ``zeta`` (Fossen 2021, 15.3)."""
        m = self.model.time_constant / self.model.gain         # Nomoto "inertia" T / K
        d = 1.0 / self.model.gain
        nav = self.navigation
        kp = m * nav.wn ** 2
        kd = 2.0 * nav.zeta * nav.wn * m - d
        return kp, kd, nav.wn / 10.0 * kp

    def simulate(self, waypoints=None, t_final=None, stop_at_last_waypoint=True) -> Trajectory:
        n_steps = int(round(t_final / self.h)) + 1
        kp, kd, ki = self.pid_gains()
        m, nav = self.model, self.navigation
        rows, log, leg = _closed_loop(
            np.ascontiguousarray(waypoints.array), n_steps, self.h, stop_at_last_waypoint, m.speed, m.gain,
            m.time_constant, m.rudder_limit, m.rudder_rate, nav.lookahead, nav.r_switch, kp, kd, ki,
            nav.integral_limit)
        log = log[:, :rows]
        zeros = np.zeros(rows)
        return Trajectory.from_samples(
            self, waypoints, self.h,
            t=np.arange(rows) * self.h,
            position=np.column_stack([log[0], log[1], zeros]),
            attitude=np.column_stack([zeros, zeros, log[2]]),
            leg=leg[:rows],
            velocity=np.column_stack([np.full(rows, m.speed), zeros, zeros, zeros, zeros, log[3]]),
            signals={"rudder": log[4], "rudder_command": log[5]},
        )
