"""Where a recording opens: the leg and time a tester looks at first.

When the oracle said where it failed (a :class:`~pytest_wpgen.oracles.Violation`: a ready-made
oracle's verdict, or :func:`~pytest_wpgen.oracles.fail_at`), the recording opens on that leg and
marks that time; otherwise (a plain ``assert``) it opens on the first unstable leg, else on the
leg the vessel was on when it missed a waypoint.  A violation that does not fit the run (a leg
the plan does not have, a time outside the run) is set aside with a note saying so, never
drawn somewhere it does not belong.  Times in seconds, legs numbered from 1.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..oracles.violation import Violation

__all__ = ["RecordingFocus", "recording_focus", "focus_leg"]


def focus_leg(leg_classes: Sequence[str]) -> int | None:
    """Index (0-based) of the leg a tester looks at first when the oracle did not say where: the
    first unstable leg, else the first missing one (the leg the vessel was on when it stopped);
    None if all are stable."""
    for wanted in ("unstable", "missing"):
        if wanted in leg_classes:
            return list(leg_classes).index(wanted)
    return None


@dataclass(frozen=True)
class RecordingFocus:
    """What a recording selects and marks.

    leg : the focused leg (1-based), or None.
    span : the time selection (s, start and end), or None for none.
    time : the time marked on every time plot (s), or None.
    violation : the oracle's violation as accepted for this run (its leg and time checked), or None.
    note : why (part of) the oracle's violation was set aside, or None.
    """

    leg: int | None = None
    span: tuple[float, float] | None = None
    time: float | None = None
    violation: Violation | None = None
    note: str | None = None

    @property
    def from_oracle(self) -> bool:
        """Whether the focus is where the oracle said it failed."""
        return self.violation is not None

    def describe(self) -> str:
        """E.g. ``"leg 4 at t = 1828.6 s, where the oracle failed"`` or ``"leg 1 (the first unstable leg)"``."""
        if self.leg is None and self.time is None:
            return "the whole run"
        where = " ".join(p for p in (f"leg {self.leg}" if self.leg is not None else "",
                                     f"at t = {self.time:.1f} s" if self.time is not None else "") if p)
        return where + (", where the oracle failed" if self.from_oracle else "")


def _span(t: np.ndarray, leg: np.ndarray, index: int) -> tuple[float, float] | None:
    on_leg = t[leg == index]
    return (float(on_leg[0]), float(on_leg[-1])) if on_leg.size else None


def recording_focus(t, leg, leg_classes: Sequence[str], where: Violation | None = None) -> RecordingFocus:
    """The focus of a run with sample times ``t`` (s) and active legs ``leg`` (0-based, -1 after
    the last waypoint became active) whose legs are classed ``leg_classes``, given the oracle's
    ``where`` (or None).  See the module docstring for the rules."""
    t = np.asarray(t, dtype=float)
    leg = np.asarray(leg)
    n_legs = len(leg_classes)
    notes: list[str] = []
    if where is not None and t.size:
        time = where.time
        if time is not None and not t[0] - 1e-9 <= time <= t[-1] + 1e-9:
            notes.append(f"the oracle's time t = {time:.1f} s lies outside this run "
                         f"({t[0]:.1f}–{t[-1]:.1f} s) and is not marked")
            time = None
        number = where.leg
        if number is not None and not (1 <= number <= n_legs and np.any(leg == number - 1)):
            reason = (f"this plan has {n_legs} legs" if number > n_legs
                      else "the vessel never sailed it")
            notes.append(f"the oracle named leg {number}, but {reason}; it is not selected")
            number = None
        if number is None and time is not None:
            at = int(leg[min(int(np.searchsorted(t, time)), t.size - 1)])
            number = at + 1 if at >= 0 else None
        if number is not None or time is not None:
            span = _span(t, leg, number - 1) if number is not None else None
            if time is not None:
                half = 0.05 * float(t[-1] - t[0])
                low, high = span if span is not None else (time - half, time + half)
                span = (max(float(t[0]), min(low, time)), min(float(t[-1]), max(high, time)))
            accepted = Violation(time=time, leg=number, signal=where.signal, value=where.value, limit=where.limit)
            return RecordingFocus(number, span, time, accepted, "; ".join(notes) or None)
    index = focus_leg(leg_classes)
    span = _span(t, leg, index) if index is not None else None
    return RecordingFocus(index + 1 if span is not None else None, span, None, None, "; ".join(notes) or None)
