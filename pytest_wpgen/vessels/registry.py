"""The vessel registry: names -> factories, from three sources.

* **built in**: the MSS ports (``mariner``, ``remus100``, ``npsauv``);
* **installed**: entry points of the group ``pytest_wpgen.vessels`` in any installed
  distribution (``myship = "my_package.vessels:make_ship"`` under
  ``[project.entry-points."pytest_wpgen.vessels"]``), found on the first lookup,
  imported when the vessel is first asked for;
* **registered**: :meth:`VesselRegistry.register` calls, e.g. in a ``conftest.py``.

A factory is a callable without arguments that returns the vessel.  The
registry checks what it returns (a vessel, of the name it was registered under,
keeping :func:`~pytest_wpgen.vessels.contract.check_vessel`) every time a vessel is
created, and refuses a name taken twice, naming both sources.

The package holds one registry (``pytest_wpgen.vessels.register/names/get``): like
pytest's plugin manager it is process-wide by nature, so that a vessel registered in
a ``conftest.py`` is known to the marker, the fixtures and the search alike.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

from .base import Vessel
from .contract import VesselContractError, check_vessel
from .simulated import SimulatedVessel

__all__ = ["ENTRY_POINT_GROUP", "VesselRegistry", "VesselRegistryError", "is_vessel"]

#: The entry-point group an installed package adds vessels under.
ENTRY_POINT_GROUP = "pytest_wpgen.vessels"


class VesselRegistryError(ValueError):
    """A vessel name taken twice, a factory that cannot be loaded or does not return a vessel."""


def is_vessel(value: Any) -> bool:
    """Whether ``value`` is a vessel pytest-wpgen can search: an MSS :class:`Vessel` or a :class:`SimulatedVessel`."""
    return isinstance(value, (Vessel, SimulatedVessel))


def _load_target(target: str) -> Callable[[], Any]:
    """The object named by ``"package.module:attribute"``."""
    module, _, attribute = target.partition(":")
    value: Any = importlib.import_module(module)
    for part in attribute.split("."):
        value = getattr(value, part)
    return value


@dataclass(frozen=True)
class _Source:
    """Where the factory of one name comes from."""

    name: str
    origin: str                                   # for messages: "built in", "entry point '...' of dist 1.0", ...
    target: str | None = None                     # "module:attribute", imported when asked for
    factory: Callable[[], Any] | None = field(default=None, repr=False)     # a registered callable

    def load(self) -> Callable[[], Any]:
        """The factory.  A target is looked up in ``sys.modules`` every time, never kept here, so
        that a module imported again (pytester's runs restore ``sys.modules``) gives its new classes."""
        if self.factory is not None:
            return self.factory
        try:
            factory = _load_target(self.target)
        except Exception as exc:  # noqa: BLE001 -- any import-time failure of a user's package
            raise VesselRegistryError(f"cannot load vessel {self.name!r} from {self.origin}: "
                                      f"{type(exc).__name__}: {exc}") from exc
        if not callable(factory):
            raise VesselRegistryError(f"vessel {self.name!r} ({self.origin}) names "
                                      f"{type(factory).__name__}, not a callable factory")
        return factory


def _same_factory(a: Any, b: Any) -> bool:
    """The same factory, or the same definition imported again (a re-imported conftest, a re-run cell)."""
    if a is b:
        return True
    key = (lambda f: (getattr(f, "__module__", None), getattr(f, "__qualname__", None)))
    return key(a) == key(b) and key(a)[1] is not None


def _check_name(name: Any) -> str:
    if not isinstance(name, str) or not name or not all(ch.isalnum() or ch in "_-." for ch in name):
        raise VesselRegistryError(f"a vessel name must be a non-empty string of letters, digits, '_', '-' and "
                                  f"'.'; got {name!r}")
    return name


class VesselRegistry:
    """Vessel names -> factories: built-in vessels, installed entry points, registrations.

    ``builtin`` is a sequence of ``(name, "module:factory")``; ``group`` the entry-point
    group searched on the first lookup (None: none).
    """

    def __init__(self, builtin: Iterable[tuple[str, str]], group: str | None = ENTRY_POINT_GROUP):
        self._builtin = {name: _Source(name, "built in", target) for name, target in builtin}
        self._group = group
        self._installed: dict[str, _Source] | None = None
        self._registered: dict[str, _Source] = {}

    # ---- sources -------------------------------------------------------------------
    def _discover(self) -> dict[str, _Source]:
        """The installed entry points (looked up once; their packages are not imported here)."""
        if self._installed is None:
            found: dict[str, _Source] = {}
            if self._group is not None:
                from importlib.metadata import entry_points

                for ep in entry_points(group=self._group):
                    dist = getattr(ep, "dist", None)
                    where = f" of {dist.name} {dist.version}" if dist is not None else ""
                    source = _Source(ep.name, f"entry point '{ep.name} = {ep.value}'{where}", ep.value)
                    known = found.get(ep.name) or self._builtin.get(ep.name)
                    if known is not None and known.target == ep.value and known.origin == source.origin:
                        continue                        # one distribution seen twice on sys.path
                    if known is not None:
                        raise VesselRegistryError(f"vessel name {ep.name!r} registered twice: {known.origin} "
                                                  f"and {source.origin}")
                    found[ep.name] = source
            self._installed = found
        return self._installed

    def _sources(self) -> dict[str, _Source]:
        return {**self._builtin, **self._discover(), **self._registered}

    # ---- the public operations ---------------------------------------------------------
    def register(self, name: str, factory: Callable[[], Any]) -> None:
        """Make ``factory()`` the vessel called ``name`` (e.g. in ``conftest.py``).

        Raises :class:`VesselRegistryError` for a bad name, a factory that is not callable,
        or a name that is taken (built in, installed, or registered with another factory;
        registering the same factory again, as a re-imported module does, is allowed).
        """
        name = _check_name(name)
        if not callable(factory):
            raise VesselRegistryError(f"the factory for vessel {name!r} must be a callable returning the vessel "
                                      f"(e.g. the vessel class); got {factory!r}")
        origin = f"registered with {getattr(factory, '__module__', '?')}.{getattr(factory, '__qualname__', factory)!s}"
        taken = self._builtin.get(name) or self._discover().get(name)
        if taken is None and name in self._registered and not _same_factory(self._registered[name].factory, factory):
            taken = self._registered[name]
        if taken is not None:
            raise VesselRegistryError(f"vessel name {name!r} registered twice: {taken.origin}, and now {origin}")
        self._registered[name] = _Source(name, origin, factory=factory)

    def names(self) -> tuple[str, ...]:
        """Every known vessel name: built in, then installed, then registered (in that order)."""
        installed = self._discover()
        return (*self._builtin, *sorted(installed), *self._registered)

    def get(self, name: str, **navigation_changes: Any) -> Any:
        """A new instance of the vessel called ``name`` (optionally with navigation parameters changed).

        Raises ``ValueError`` listing the known names for an unknown one, and
        :class:`VesselRegistryError` when the factory fails to load or does not return a
        vessel of that name that keeps the vessel contract.
        """
        sources = self._sources()
        if name not in sources:
            raise ValueError(f"unknown vessel {name!r}; known vessels: {', '.join(self.names())}")
        source = sources[name]
        vessel = source.load()()
        if not is_vessel(vessel):
            raise VesselRegistryError(
                f"the factory of vessel {name!r} ({source.origin}) returned {type(vessel).__name__}, not a vessel "
                f"(an instance of pytest_wpgen.vessels.SimulatedVessel)")
        if vessel.name != name:
            raise VesselRegistryError(f"the factory of vessel {name!r} ({source.origin}) returned a vessel named "
                                      f"{vessel.name!r}")
        try:
            check_vessel(vessel)
        except VesselContractError as exc:
            raise VesselRegistryError(f"{exc} [{source.origin}]") from None
        return vessel.with_navigation(**navigation_changes) if navigation_changes else vessel
