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
"""

from __future__ import annotations

import importlib

from .adaptation import Adaptation, AdaptationError, Observation, ObservationWindow
from .base import LeanTrajectory, Trajectory, Vessel
from .jit import refresh_stale_cache

refresh_stale_cache()

__all__ = ["Vessel", "Trajectory", "LeanTrajectory", "get", "names", "Adaptation", "AdaptationError", "Observation",
           "ObservationWindow"]

#: name -> (module, class); modules are imported on first use.
_REGISTRY: tuple[tuple[str, str, str], ...] = (
    ("mariner", "pytest_wpgen.vessels.mariner", "Mariner"),
    ("remus100", "pytest_wpgen.vessels.remus100", "Remus100"),
    ("npsauv", "pytest_wpgen.vessels.npsauv", "NPSAUV"),
)


def names() -> tuple[str, ...]:
    """Names of every registered vessel."""
    return tuple(name for name, _, _ in _REGISTRY)


def get(name: str, **navigation_changes) -> Vessel:
    """The vessel called ``name`` with MSS's navigation (optionally with some parameters changed).

    Raises ``ValueError`` listing the known names for an unknown one.
    """
    for known, module, cls in _REGISTRY:
        if name == known:
            vessel = getattr(importlib.import_module(module), cls)()
            return vessel.with_navigation(**navigation_changes) if navigation_changes else vessel
    raise ValueError(f"unknown vessel {name!r}; known vessels: {', '.join(names())}")
