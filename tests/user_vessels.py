"""User vessels that break the contract in one way each (module-level, so they pickle to workers).

Each is the worked example's boat (``example_tests/own_vessel/nomoto.py``) with one mistake.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from nomoto import NomotoShip

from pytest_wpgen import Waypoints
from pytest_wpgen.vessels import Trajectory


@dataclass(frozen=True)
class ReturnsArrays(NomotoShip):
    """``simulate`` returns its raw samples instead of a Trajectory."""

    name = "returns-arrays"

    def simulate(self, waypoints=None, t_final=None, stop_at_last_waypoint=True):
        run = super().simulate(waypoints, t_final, stop_at_last_waypoint)
        return {"t": run.t, "position": run.position}


@dataclass(frozen=True)
class DropsASample(NomotoShip):
    """Logs one attitude sample fewer than it has times."""

    name = "drops-a-sample"

    def simulate(self, waypoints=None, t_final=None, stop_at_last_waypoint=True):
        run = super().simulate(waypoints, t_final, stop_at_last_waypoint)
        return Trajectory.from_samples(self, waypoints, self.h, run.t, run.position, run.attitude[:-1], run.leg)


@dataclass(frozen=True)
class BlowsUp(NomotoShip):
    """Its state becomes NaN 100 s into the run when the second waypoint is moved east."""

    name = "blows-up"

    def simulate(self, waypoints=None, t_final=None, stop_at_last_waypoint=True):
        run = super().simulate(waypoints, t_final, stop_at_last_waypoint)
        if waypoints.array[1, 1] <= self.default_waypoints.array[1, 1]:
            return run
        position = np.array(run.position)
        position[int(100.0 / self.h):] = np.nan
        return Trajectory.from_samples(self, waypoints, self.h, run.t, position, run.attitude, run.leg)


@dataclass(frozen=True)
class SolverFails(NomotoShip):
    """Raises inside ``simulate`` when the second waypoint is moved east."""

    name = "solver-fails"

    def simulate(self, waypoints=None, t_final=None, stop_at_last_waypoint=True):
        if waypoints.array[1, 1] > self.default_waypoints.array[1, 1]:
            raise RuntimeError("rudder solver did not converge at t = 12.3 s")
        return super().simulate(waypoints, t_final, stop_at_last_waypoint)


@dataclass(frozen=True)
class CrampedPlan(NomotoShip):
    """A plan with two waypoints 10.5 m apart, closer than its min_wp_distance (R_switch + 1 = 11 m)."""

    name = "cramped-plan"

    @property
    def default_waypoints(self) -> Waypoints:
        return Waypoints([[0.0, 0.0], [250.0, 0.0], [260.5, 0.0], [260.5, 200.0]])


def not_a_vessel():
    """A factory that returns the wrong thing."""
    return "nomoto"


def misnamed():
    """A factory whose vessel calls itself something else than its registered name."""
    return NomotoShip()


@dataclass(frozen=True)
class BuildsItsOwnTrajectory(NomotoShip):
    """Builds the Trajectory itself (not with from_samples) and gets one array's length wrong."""

    name = "builds-its-own"

    def simulate(self, waypoints=None, t_final=None, stop_at_last_waypoint=True):
        run = super().simulate(waypoints, t_final, stop_at_last_waypoint)
        return dataclasses.replace(run, cross_track=run.cross_track[:-1])


@dataclass(frozen=True)
class NoTimeLimit(NomotoShip):
    """Has no t_final of its own: simulates until the last waypoint or 2000 s."""

    name = "no-time-limit"
    t_final = None

    def simulate(self, waypoints=None, t_final=None, stop_at_last_waypoint=True):
        return super().simulate(waypoints, 2000.0 if t_final is None else t_final, stop_at_last_waypoint)


@dataclass(frozen=True)
class HangsOffPlan(NomotoShip):
    """Loops forever (in Python) on any waypoint set but its own plan."""

    name = "hangs-off-plan"

    def simulate(self, waypoints=None, t_final=None, stop_at_last_waypoint=True):
        if waypoints is not None and Waypoints(waypoints) != self.default_waypoints:
            while True:
                pass
        return super().simulate(waypoints, t_final, stop_at_last_waypoint)


class DiesInWorkers(NomotoShip):
    """Ends its process abruptly when simulated in a worker process (as the operating system might)."""

    name = "dies-in-workers"

    def simulate(self, waypoints=None, t_final=None, stop_at_last_waypoint=True):
        import multiprocessing
        import os

        if multiprocessing.parent_process() is not None:
            os._exit(3)
        return super().simulate(waypoints, t_final, stop_at_last_waypoint)


def _keep(observation):
    return None


@dataclass(frozen=True)
class CarriesALambda(NomotoShip):
    """Holds a lambda in a field: it cannot be sent to worker processes."""

    name = "carries-a-lambda"
    on_step: object = dataclasses.field(default=lambda state: state)
