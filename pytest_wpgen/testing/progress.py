"""Progress of one marked test, phase by phase, for the terminal and for CI logs (pytest-free).

A marked test may first announce ``compiling`` (its vessel's simulator is compiled before
the search, once per machine: always shown, it explains a long silence), then goes
through four phases: ``search`` (k of N evaluations), ``checking``
(i of M cases the oracle was called on), ``shrinking`` (simulations spent moving the
closest failing case toward the plan) and ``recording`` (recordings written).  Each
step is a :class:`TestProgress`; a :class:`Throttle` decides which ones a person sees:
on a terminal one line redrawn at most twice a second, otherwise (a pipe, a CI log,
an xdist worker) a plain line when a phase starts or ends and at most every 10 s
in between, and nothing for a test done within 2 s.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from typing import Any

__all__ = ["PHASES", "TestProgress", "Throttle"]

PHASES = ("compiling", "search", "checking", "shrinking", "recording")


@dataclass(frozen=True)
class TestProgress:
    """Where one marked test is.

    test_id : the test's id.
    phase : one of :data:`PHASES`.
    done / total : steps of the phase done and planned (total None: not known).
    failures : failing cases found so far.
    elapsed : seconds since the test began (its search included).
    detail : a few words on the phase ("front 8, best unstable 13.4").
    worker : the xdist worker it runs on ("gw0"), or "" in the controller.
    """

    __test__ = False      # not a test class, despite its name

    test_id: str
    phase: str
    done: int
    total: int | None
    failures: int
    elapsed: float
    detail: str = ""
    worker: str = ""

    def __post_init__(self) -> None:
        if self.phase not in PHASES:
            raise ValueError(f"unknown phase {self.phase!r}; known: {', '.join(PHASES)}")

    @property
    def phase_done(self) -> bool:
        return self.total is not None and self.done >= self.total

    def line(self) -> str:
        """One line: ``[gw0] wpgen test_x: checking 3/8 cases, 1 failure so far, 12 s``."""
        prefix = f"[{self.worker}] " if self.worker else ""
        if self.phase == "compiling":
            return f"{prefix}wpgen {self.test_id}: {self.detail}"
        unit = {"search": " evaluations", "checking": " cases", "shrinking": " simulations",
                "recording": " recordings"}[self.phase]
        count = f"{self.done}/{self.total}" if self.total is not None else f"{self.done}"
        failures = f"{self.failures} failure{'s' if self.failures != 1 else ''} so far"
        detail = f" ({self.detail})" if self.detail else ""
        return f"{prefix}wpgen {self.test_id}: {self.phase} {count}{unit}{detail}, {failures}, {self.elapsed:.0f} s"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "TestProgress":
        return cls(**dict(data))


class Throttle:
    """Chooses the progress events to show (see the module docstring).

    ``tty``: the output is a terminal (one line redrawn); ``clock`` gives seconds.
    """

    def __init__(self, tty: bool, *, quiet_start: float = 2.0, tty_interval: float = 0.5,
                 plain_interval: float = 10.0, clock: Callable[[], float] = time.monotonic):
        self.tty = tty
        self.quiet_start = quiet_start
        self.interval = tty_interval if tty else plain_interval
        self.clock = clock
        self._last_shown = float("-inf")
        self._last_phase: tuple[str, str] | None = None

    def __call__(self, progress: TestProgress) -> bool:
        if progress.phase == "compiling":
            self._last_phase = (progress.test_id, progress.phase)
            self._last_shown = self.clock()
            return True
        if progress.elapsed < self.quiet_start:
            return False
        now = self.clock()
        key = (progress.test_id, progress.phase)
        boundary = key != self._last_phase or progress.phase_done
        if boundary or now - self._last_shown >= self.interval:
            self._last_shown = now
            self._last_phase = key
            return True
        return False
