"""Progress of a campaign: the event a runner emits and a text progress bar with ETA.

The ETA is ``elapsed / finished * remaining`` over the tasks run in this session
(tasks skipped because their result file already existed cost nothing and are
not counted), so it already accounts for how many tasks run in parallel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TextIO

__all__ = ["CampaignProgress", "CampaignProgressBar", "format_duration"]


@dataclass(frozen=True)
class CampaignProgress:
    """The state of a campaign after a task finished (or at the start).

    total : tasks in the campaign.
    skipped : tasks whose result file existed when this session started.
    finished : tasks finished in this session (successfully or not).
    failed : of ``finished``, those that raised.
    elapsed : wall-clock seconds since this session started.
    last : key of the task that just finished ("" at the start).
    last_wall : its own wall-clock time (s; nan at the start or on failure).
    """

    total: int
    skipped: int
    finished: int
    failed: int
    elapsed: float
    last: str = ""
    last_wall: float = math.nan

    @property
    def done(self) -> int:
        """Tasks with a result file (skipped + finished successfully)."""
        return self.skipped + self.finished - self.failed

    @property
    def remaining(self) -> int:
        """Tasks not yet attempted in this session."""
        return self.total - self.skipped - self.finished

    @property
    def eta(self) -> float:
        """Estimated seconds until every task was attempted (nan before the first finishes)."""
        if self.finished == 0:
            return math.nan if self.remaining else 0.0
        return self.elapsed / self.finished * self.remaining


def format_duration(seconds: float) -> str:
    """``"1h02m"``, ``"3m05s"``, ``"42s"`` or ``"?"`` for nan."""
    if not math.isfinite(seconds):
        return "?"
    s = int(round(seconds))
    if s >= 3600:
        return f"{s // 3600}h{(s % 3600) // 60:02d}m"
    if s >= 60:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s}s"


class CampaignProgressBar:
    """A progress callback that writes to ``stream`` (stderr for the CLI).

    On a terminal it redraws one line; otherwise it writes one plain line per
    finished task (good for log files of a ``nohup`` run).
    """

    def __init__(self, stream: TextIO, width: int = 30):
        self.stream = stream
        self.width = width
        self.tty = bool(getattr(stream, "isatty", lambda: False)())

    def __call__(self, p: CampaignProgress) -> None:
        frac = (p.skipped + p.finished) / p.total if p.total else 1.0
        text = (f"{p.skipped + p.finished}/{p.total} tasks ({p.skipped} already done, {p.failed} failed), "
                f"{format_duration(p.elapsed)} elapsed, ETA {format_duration(p.eta)}")
        if p.last:
            wall = "" if not math.isfinite(p.last_wall) else f" in {format_duration(p.last_wall)}"
            text += f"; last {p.last}{wall}"
        if self.tty:
            filled = int(round(self.width * frac))
            self.stream.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {text}\033[K")
            if p.remaining == 0:
                self.stream.write("\n")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
