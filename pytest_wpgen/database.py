"""The example database: failing waypoint sets kept on disk and replayed first next time.

One JSON file per (test id, search configuration) under the database folder
(default ``.wpgen/examples``)::

    {"version": 1, "test": "<node id>", "configuration": {...},
     "examples": [{"waypoints": [[x, y(, z)], ...], "first_failed": "<ISO time>",
                   "last_failed": "<ISO time>", "passes": 0}, ...]}

Policy (like Hypothesis's database, but visible): a failing case is stored; on the
next run it is replayed before any new search.  A replayed example that fails again
has its ``passes`` reset to 0; one that passes has ``passes`` incremented and is
dropped after :data:`KEEP_PASSING_RUNS` consecutive passing runs, so a fix is
confirmed a few times before the evidence is forgotten.  At most
:data:`MAX_EXAMPLES` examples are kept per key (the most recent failures).

Writes are atomic (temporary file + ``os.replace``).  A corrupted or foreign file is
reported and skipped - renamed to ``*.corrupt`` when it is next written - never fatal.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from .files import atomic_write_text
from .recording import safe_file_stem

__all__ = ["ExampleDatabase", "StoredExample", "KEEP_PASSING_RUNS", "MAX_EXAMPLES", "configuration_key"]

KEEP_PASSING_RUNS = 3
MAX_EXAMPLES = 20
_VERSION = 1


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def configuration_key(configuration: Mapping[str, Any]) -> str:
    """A short stable hash of a JSON-able configuration mapping."""
    text = json.dumps(configuration, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class StoredExample:
    """A failing waypoint set and its replay history."""

    waypoints: tuple[tuple[float, ...], ...]
    first_failed: str
    last_failed: str
    passes: int = 0

    @classmethod
    def new(cls, waypoints) -> "StoredExample":
        now = _now()
        return cls(tuple(tuple(float(c) for c in p) for p in waypoints), now, now, 0)

    def failed_again(self) -> "StoredExample":
        return replace(self, last_failed=_now(), passes=0)

    def passed(self) -> "StoredExample":
        return replace(self, passes=self.passes + 1)

    @property
    def expired(self) -> bool:
        return self.passes >= KEEP_PASSING_RUNS


class ExampleDatabase:
    """Failing examples under ``root``, one JSON file per test and configuration."""

    def __init__(self, root: str | os.PathLike):
        self.root = Path(root)

    def path_for(self, test_id: str, configuration: Mapping[str, Any]) -> Path:
        return self.root / f"{safe_file_stem(test_id, 100)}-{configuration_key(configuration)}.json"

    def load(self, test_id: str, configuration: Mapping[str, Any]) -> tuple[list[StoredExample], list[str]]:
        """The stored examples (oldest first) and a list of problems found (empty if none)."""
        path = self.path_for(test_id, configuration)
        if not path.exists():
            return [], []
        try:
            data = json.loads(path.read_text())
            if not isinstance(data, dict) or data.get("version") != _VERSION:
                raise ValueError("not a pytest-wpgen example file of version 1")
            examples = []
            for item in data["examples"]:
                examples.append(StoredExample(
                    waypoints=tuple(tuple(float(c) for c in p) for p in item["waypoints"]),
                    first_failed=str(item["first_failed"]), last_failed=str(item["last_failed"]),
                    passes=int(item.get("passes", 0))))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            return [], [f"skipped corrupted example file {str(path)!r}: {exc}"]
        return examples, []

    def save(self, test_id: str, configuration: Mapping[str, Any], examples: Iterable[StoredExample]) -> Path | None:
        """Write the examples atomically (removing the file when none is left)."""
        path = self.path_for(test_id, configuration)
        kept = [e for e in examples if not e.expired]
        kept = sorted(kept, key=lambda e: e.last_failed)[-MAX_EXAMPLES:]
        if not kept:
            if path.exists():
                path.unlink()
            return None
        self.root.mkdir(parents=True, exist_ok=True)
        if path.exists():
            _, problems = self.load(test_id, configuration)
            if problems:
                os.replace(path, path.with_suffix(".json.corrupt"))
        payload = {"version": _VERSION, "test": test_id, "configuration": dict(configuration),
                   "examples": [asdict(e) for e in kept]}
        return atomic_write_text(path, json.dumps(payload, indent=1, default=str))
