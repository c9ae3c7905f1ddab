""":class:`SimulatedVessel`: the base class for a team's own simulator (no numba required).

A subclass describes the vessel for the search and runs one closed loop::

    @dataclass(frozen=True)
    class MyShip(SimulatedVessel):
        name = "myship"            # the registered name (str)
        dim = 2                    # 2: surface vessel (x, y); 3: NED with depth
        h = 0.1                    # sample time (s)
        delta = 50.0               # search half-width around each waypoint (m)
        t_final = 1200.0           # optional: default simulated time (s)
        navigation: MyNavigation = MyNavigation()    # optional, a frozen dataclass

        @property
        def default_waypoints(self) -> Waypoints: ...
        @property
        def r_switch(self) -> float: ...            # switching distance (m)

        def simulate(self, waypoints, t_final=None, stop_at_last_waypoint=True) -> Trajectory:
            ...                                      # your loop
            return Trajectory.from_samples(self, waypoints, self.h, t, position, attitude, leg)

pytest-wpgen wraps the subclass's ``simulate`` so that it always receives a validated
:class:`~pytest_wpgen.waypoints.Waypoints` (the default plan when called without one) and
a ``t_final`` (the class's when not given; None if it has none), and so that what it
returns is checked (:func:`~pytest_wpgen.vessels.contract.check_trajectory`).  An
exception raised inside ``simulate`` is the simulator's: the search records the run as
a diverged case with the message.

Vessels are sent to worker processes and Dask workers by pickling: define the class at
module level in an importable module (not in a test function, not in ``conftest.py``).
"""

from __future__ import annotations

import abc
import copy
import dataclasses
import functools
import math
from collections.abc import Sequence
from typing import Any, Callable, ClassVar

from ..waypoints import Waypoints
from .contract import check_plan, check_trajectory

__all__ = ["SimulatedVessel"]


def _checked_simulate(simulate: Callable) -> Callable:
    """``simulate`` with the plan validated before and the trajectory checked after."""

    @functools.wraps(simulate)
    def run(self, waypoints: Any = None, t_final: float | None = None, stop_at_last_waypoint: bool = True,
            **options: Any):
        plan = self.validate_plan(self.default_waypoints if waypoints is None else waypoints)
        if t_final is None:
            t_final = self.t_final
        if t_final is not None:
            if isinstance(t_final, bool) or not isinstance(t_final, (int, float)) or not math.isfinite(t_final) \
                    or t_final <= 0:
                raise ValueError(f"t_final must be a positive number of seconds; got {t_final!r}")
            t_final = float(t_final)
        result = simulate(self, plan, t_final=t_final, stop_at_last_waypoint=bool(stop_at_last_waypoint), **options)
        return check_trajectory(self, plan, result)

    run.__wpgen_checked__ = True
    return run


class SimulatedVessel(abc.ABC):
    """A vessel whose closed loop is the user's own code.

    Class attributes: ``name`` (str), ``dim`` (2 or 3), ``h`` (s), ``delta`` (m),
    optionally ``max_depth`` (m, for dim 3) and ``t_final`` (s).  Provide
    ``default_waypoints`` and ``r_switch``; implement :meth:`simulate`.  ``navigation``
    (optional) is a frozen dataclass of the navigation parameters under test, changed
    by :meth:`with_navigation` and by the plugin's ``wpgen_navigation`` fixture.
    """

    name: ClassVar[str]
    dim: ClassVar[int]
    h: ClassVar[float]
    delta: ClassVar[float]
    max_depth: ClassVar[float | None] = None
    t_final: ClassVar[float | None] = None
    navigation: Any = None

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        own = cls.__dict__.get("simulate")
        if own is not None and not getattr(own, "__wpgen_checked__", False) \
                and not getattr(own, "__isabstractmethod__", False):
            cls.simulate = _checked_simulate(own)

    # ---- what a subclass provides -------------------------------------------
    @property
    @abc.abstractmethod
    def default_waypoints(self) -> Waypoints:
        """The plan under test (N x dim, m, NED); the search moves waypoints 2..N around it."""

    @property
    @abc.abstractmethod
    def r_switch(self) -> float:
        """Switching distance (m): the guidance makes the next waypoint active within it."""

    @abc.abstractmethod
    def simulate(self, waypoints: Any = None, t_final: float | None = None,
                 stop_at_last_waypoint: bool = True) -> Any:
        """Simulate the closed loop over ``waypoints``; return a :class:`~pytest_wpgen.vessels.Trajectory`.

        ``waypoints`` arrives validated (a ``Waypoints`` of dimension ``dim``);
        ``t_final`` (s) is the call's, else the class's, else None.  With
        ``stop_at_last_waypoint`` the run may end at the first sample on which the
        last waypoint is active (the search needs no later sample).  Build the result
        with :meth:`Trajectory.from_samples <pytest_wpgen.vessels.Trajectory.from_samples>`.
        """

    # ---- shared behaviour ----------------------------------------------------
    @property
    def min_wp_distance(self) -> float:
        """minWPdist (m): smallest gap between consecutive waypoints in the search; R_switch + 1 m."""
        return float(self.r_switch) + 1.0

    def validate_plan(self, waypoints: Any, navigation: Any = None) -> Waypoints:
        """``waypoints`` as :class:`Waypoints`, or ``ValueError`` naming why this vessel cannot follow them."""
        return check_plan(waypoints, name=self.name, dim=self.dim, r_switch=float(self.r_switch),
                          max_depth=self.max_depth)

    def simulate_batch(self, waypoint_sets: Sequence[Any], t_final: float | None = None,
                       stop_at_last_waypoint: bool = True) -> list:
        """:meth:`simulate` over several waypoint sets, in order (one trajectory each)."""
        return [self.simulate(w, t_final=t_final, stop_at_last_waypoint=stop_at_last_waypoint)
                for w in waypoint_sets]

    def with_navigation(self, **changes: Any) -> "SimulatedVessel":
        """A copy of this vessel with some navigation parameters changed."""
        if self.navigation is None:
            raise TypeError(f"vessel {self.name!r} has no navigation parameters to change "
                            f"(give its class a frozen-dataclass 'navigation')")
        if not dataclasses.is_dataclass(self.navigation):
            raise TypeError(f"the navigation of vessel {self.name!r} must be a frozen dataclass; "
                            f"got {type(self.navigation).__name__}")
        return self.replace_navigation(dataclasses.replace(self.navigation, **changes))

    def replace_navigation(self, navigation: Any) -> "SimulatedVessel":
        """A copy of this vessel with ``navigation`` instead of its own."""
        if dataclasses.is_dataclass(self) and any(f.name == "navigation" for f in dataclasses.fields(self)):
            return dataclasses.replace(self, navigation=navigation)
        clone = copy.copy(self)
        object.__setattr__(clone, "navigation", navigation)
        return clone

    def __repr__(self) -> str:          # a dataclass subclass writes its own
        return f"{type(self).__name__}(name={self.name!r}, navigation={self.navigation!r})"
