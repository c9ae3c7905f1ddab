"""The vessels pytest-wpgen can test: ports of Fossen's MSS with their navigation.

>>> from pytest_wpgen import vessels
>>> vessels.names()
('mariner', 'remus100', 'npsauv')
>>> ship = vessels.get("mariner")
>>> traj = ship.simulate(ship.default_waypoints)

A self-adaptive navigation under test is a callback (see :mod:`.adaptation`):

>>> def keep(observation):
...     return None                       # or a new navigation, e.g. ship.navigation with delta_h=800
>>> traj = ship.simulate(adaptation=keep, adaptation_period=1.0)
>>> traj.adaptations
()

A team's own simulator is a :class:`SimulatedVessel` subclass, registered by name
(``vessels.register("myship", MyShip)`` in ``conftest.py``, or an entry point of the
group ``pytest_wpgen.vessels`` in an installed package); see ``example_tests/own_vessel``.
"""

from __future__ import annotations

from typing import Any, Callable

from .adaptation import Adaptation, AdaptationError, Observation, ObservationWindow
from .base import LeanTrajectory, Trajectory, Vessel
from .contract import VesselContractError, check_vessel
from .registry import ENTRY_POINT_GROUP, VesselRegistry, VesselRegistryError, is_vessel
from .simulated import SimulatedVessel

__all__ = ["Vessel", "SimulatedVessel", "Trajectory", "LeanTrajectory", "get", "names", "register", "is_vessel",
           "compile_notice", "VesselContractError", "check_vessel", "VesselRegistryError", "ENTRY_POINT_GROUP",
           "Adaptation", "AdaptationError", "Observation", "ObservationWindow"]

#: The process-wide registry: the MSS vessels, installed entry points, registrations.
_REGISTRY = VesselRegistry((
    ("mariner", "pytest_wpgen.vessels.mariner:Mariner"),
    ("remus100", "pytest_wpgen.vessels.remus100:Remus100"),
    ("npsauv", "pytest_wpgen.vessels.npsauv:NPSAUV"),
))


def names() -> tuple[str, ...]:
    """Names of every known vessel: the MSS ones, installed entry points, registrations."""
    return _REGISTRY.names()


def get(name: str, **navigation_changes: Any) -> Any:
    """The vessel called ``name`` with its own navigation (optionally with some parameters changed).

    Raises ``ValueError`` listing the known names for an unknown one.
    """
    return _REGISTRY.get(name, **navigation_changes)


def register(name: str, factory: Callable[[], Any]) -> None:
    """Make ``factory()`` (e.g. your :class:`SimulatedVessel` subclass) the vessel called ``name``.

    Call it in ``conftest.py`` (or let an installed package declare an entry point in
    the group ``pytest_wpgen.vessels``).  A name registered twice with different
    factories is a :class:`VesselRegistryError`.
    """
    _REGISTRY.register(name, factory)


def compile_notice(vessel: Any, *batches: tuple[int, str]) -> str | None:
    """What to tell a person before ``vessel`` runs ``batches`` (``(lanes, log)`` pairs, as
    :meth:`Vessel.simulate_batch` takes them) when one of them compiles its simulator first;
    None when every one loads compiled code (or the vessel has nothing to compile).

    >>> compile_notice(get("mariner"), (10, "lean"), (1, "full"))     # doctest: +SKIP
    'compiling the mariner simulator (once per machine, ~10 s)'
    """
    ready = getattr(vessel, "kernel_ready", None)
    to_compile = 0 if ready is None else sum(not ready(lanes, log) for lanes, log in set(batches))
    if not to_compile:
        return None
    return (f"compiling the {vessel.name} simulator (once per machine, "
            f"~{to_compile * vessel.compile_seconds:.0f} s)")
