"""Where an oracle failed: the time, the leg and the limit of its worst violation.

A ready-made oracle's failed :class:`~pytest_wpgen.oracles.Verdict` carries a :class:`Violation`;
:meth:`Verdict.check` raises an :class:`OracleFailure` that carries it on, and the recording of
the case opens on that leg, marks that time on every time plot and draws the limit.  A user's
own oracle says where it failed the same way, with :func:`fail_at`::

    i = int(np.argmax(np.abs(traj.cross_track)))
    if abs(traj.cross_track[i]) > 150.0:
        fail_at(f"|y_e| = {abs(traj.cross_track[i]):.1f} m", time=traj.t[i], leg=int(traj.leg[i]) + 1,
                signal="cross_track", value=traj.cross_track[i], limit=150.0)

A plain ``assert`` says nothing about where: its recording opens on the first unstable leg,
else on the leg the vessel was on when it missed a waypoint.  Times are seconds since the start
of the run, legs numbered from 1 (leg k runs from WPk to WPk+1), values and limits in the
signal's unit (m for tracking errors and depth, rad for attitude).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NoReturn

__all__ = ["Violation", "OracleFailure", "fail_at", "SIGNALS"]

#: The signals a violation may name, with the unit of their values and limits.  A limit on one of
#: them is drawn as ±limit on its time plot of the recording.
SIGNALS: dict[str, str] = {
    "cross_track": "m",         # y_e, the horizontal cross-track error
    "vertical_track": "m",      # z_e, the vertical-track error (AUVs)
    "depth": "m",               # z, positive down (AUVs)
    "roll": "rad",
    "pitch": "rad",
    "yaw": "rad",
}


def _number(name: str, value: Any, *, minimum: float | None = None) -> float | None:
    if value is None:
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"Violation {name} must be a number; got {value!r}") from None
    if not math.isfinite(x) or (minimum is not None and x < minimum):
        bound = f" >= {minimum:g}" if minimum is not None else ""
        raise ValueError(f"Violation {name} must be a finite number{bound}; got {value!r}")
    return x


@dataclass(frozen=True)
class Violation:
    """Where an oracle found its worst violation (every field optional).

    time : seconds since the start of the run.
    leg : the leg, numbered from 1 (leg k runs from WPk to WPk+1).
    signal : the signal that broke its limit, one of :data:`SIGNALS` (its time plot gets the limit).
    value : the signal's value there (m or rad, as :data:`SIGNALS` says).
    limit : the bound the oracle checked, ``|signal| <= limit`` (same unit), drawn as ±limit.

    Bad values are a ``ValueError`` naming the field; whether the time and the leg lie in a run is
    checked where the run is known (a recording names a violation outside its run and ignores it).
    """

    time: float | None = None
    leg: int | None = None
    signal: str | None = None
    value: float | None = None
    limit: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "time", _number("time", self.time, minimum=0.0))
        object.__setattr__(self, "value", _number("value", self.value))
        object.__setattr__(self, "limit", _number("limit", self.limit, minimum=0.0))
        if self.leg is not None:
            if isinstance(self.leg, bool) or not float(self.leg).is_integer() or int(self.leg) < 1:
                raise ValueError(f"Violation leg must be a leg number >= 1 (leg k runs from WPk to WPk+1); "
                                 f"got {self.leg!r}")
            object.__setattr__(self, "leg", int(self.leg))
        if self.signal is not None and self.signal not in SIGNALS:
            raise ValueError(f"Violation signal must be one of {', '.join(SIGNALS)}; got {self.signal!r}")

    @property
    def unit(self) -> str:
        """The unit of ``value`` and ``limit`` (m or rad; m when no signal is named)."""
        return SIGNALS.get(self.signal or "", "m")

    def describe(self) -> str:
        """E.g. ``"leg 4 at t = 1828.6 s: cross_track = -150.07 m, limit ±150 m"``."""
        where = " ".join(part for part in (f"leg {self.leg}" if self.leg is not None else "",
                                           f"at t = {self.time:.1f} s" if self.time is not None else "") if part)
        what = []
        if self.value is not None:
            what.append(f"{self.signal or 'value'} = {self.value:.4g} {self.unit}")
        if self.limit is not None:
            what.append(f"limit ±{self.limit:g} {self.unit}")
        return (where or "somewhere in the run") + (": " + ", ".join(what) if what else "")


class OracleFailure(AssertionError):
    """An oracle's failure (an ``AssertionError``, so pytest shows it as one), with where it failed.

    ``where`` is a :class:`Violation` or None; raised by :meth:`Verdict.check` and :func:`fail_at`.
    """

    def __init__(self, message: str = "", where: Violation | None = None):
        super().__init__(message)
        if where is not None and not isinstance(where, Violation):
            raise TypeError(f"OracleFailure where must be a Violation or None; got {type(where).__name__}")
        self.where = where


OracleFailure.__module__ = "pytest_wpgen.oracles"        # how tracebacks name it: where users import it from


def fail_at(message: str, *, time: float | None = None, leg: int | None = None, signal: str | None = None,
            value: float | None = None, limit: float | None = None) -> NoReturn:
    """Fail the oracle with ``message``, saying where (see :class:`Violation` for the fields and units)."""
    __tracebackhide__ = True
    raise OracleFailure(message, Violation(time=time, leg=leg, signal=signal, value=value, limit=limit))
