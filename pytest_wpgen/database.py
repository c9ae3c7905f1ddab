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

The file name holds a readable stem of the test id and a digest of the full id, so
ids that sanitise alike (``"a b"``, ``"a_b"``) never share a file; the stored
``test`` field is checked on load.  Examples are validated one by one: a malformed
one is reported and skipped, the others are replayed and kept.  Writes are atomic
(temporary file + ``os.replace``); the plugin writes after every failing case, so an
interrupt loses nothing.  A file that is not an example file at all is reported and
skipped - renamed to ``*.corrupt`` when it is next written - never fatal.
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

from .files import atomic_write_text, read_json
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
        """The file of ``test_id`` under ``configuration``: readable stem, keyed by the full test id."""
        return self.root / (f"{safe_file_stem(test_id, 100)}-{_digest(test_id)}-"
                            f"{configuration_key(configuration)}.json")

    def _legacy_path_for(self, test_id: str, configuration: Mapping[str, Any]) -> Path:
        # before 0.1.1 the name had no digest of the test id: ids that sanitise alike shared a file
        return self.root / f"{safe_file_stem(test_id, 100)}-{configuration_key(configuration)}.json"

    def load(self, test_id: str, configuration: Mapping[str, Any]) -> tuple[list[StoredExample], list[str]]:
        """The stored examples (oldest first) and a list of problems found (empty if none).

        Each example is validated on its own: a malformed one is reported and skipped,
        the others are kept.  A file whose ``test`` field names another test is not replayed.
        """
        path = self.path_for(test_id, configuration)
        if not path.exists():
            legacy = self._legacy_path_for(test_id, configuration)
            if not legacy.exists():
                return [], []
            examples, problems = self._read(legacy, test_id)
            return ([], []) if problems else (examples, [])        # another test's legacy file: not ours
        return self._read(path, test_id)

    def _read(self, path: Path, test_id: str) -> tuple[list[StoredExample], list[str]]:
        try:
            data = read_json(path)
            if not isinstance(data, dict) or data.get("version") != _VERSION:
                raise ValueError("not a pytest-wpgen example file of version 1")
            items = data["examples"]
            if not isinstance(items, list):
                raise ValueError("'examples' is not a list")
        except (OSError, ValueError, KeyError, TypeError) as exc:
            return [], [f"skipped corrupted example file {str(path)!r}: {exc}"]
        if data.get("test") != test_id:
            return [], [f"skipped example file {str(path)!r}: it belongs to {data.get('test')}, not to {test_id}"]
        examples, problems = [], []
        for number, item in enumerate(items, start=1):
            try:
                examples.append(_example(item))
            except ValueError as exc:
                problems.append(f"skipped stored example {number} of {str(path)!r}: {exc}")
        return examples, problems

    def save(self, test_id: str, configuration: Mapping[str, Any], examples: Iterable[StoredExample]) -> Path | None:
        """Write the examples atomically (removing the file when none is left)."""
        path = self.path_for(test_id, configuration)
        legacy = self._legacy_path_for(test_id, configuration)
        if legacy.exists() and not self._read(legacy, test_id)[1]:
            legacy.unlink()                     # this test's legacy file: its examples are in ``examples``
        kept = [e for e in examples if not e.expired]
        kept = sorted(kept, key=lambda e: e.last_failed)[-MAX_EXAMPLES:]
        if not kept:
            if path.exists():
                path.unlink()
            return None
        self.root.mkdir(parents=True, exist_ok=True)
        if path.exists():
            _, problems = self._read(path, test_id)
            if problems and not self._readable_examples(path):
                os.replace(path, path.with_suffix(".json.corrupt"))
        payload = {"version": _VERSION, "test": test_id, "configuration": dict(configuration),
                   "examples": [asdict(e) for e in kept]}
        return atomic_write_text(path, json.dumps(payload, indent=1, default=str))

    @staticmethod
    def _readable_examples(path: Path) -> bool:
        """Whether ``path`` is an example file at all (a file with bad entries is one; garbage is not)."""
        try:
            data = read_json(path)
        except (OSError, ValueError):
            return False
        return isinstance(data, dict) and data.get("version") == _VERSION and isinstance(data.get("examples"), list)


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def _example(item: Any) -> StoredExample:
    """One stored example from its JSON; ``ValueError`` saying what is wrong with it."""
    if not isinstance(item, Mapping):
        raise ValueError(f"expected an object with 'waypoints', got {type(item).__name__}")
    points = item.get("waypoints")
    if not isinstance(points, list) or not points:
        raise ValueError("'waypoints' is not a list of points")
    waypoints = []
    for point in points:
        if not isinstance(point, list) or not point or not all(
                isinstance(c, (int, float)) and not isinstance(c, bool) for c in point):
            raise ValueError(f"'waypoints' must be a list of [x, y(, z)] numbers; found {json.dumps(point)}")
        waypoints.append(tuple(float(c) for c in point))
    if len({len(p) for p in waypoints}) != 1:
        raise ValueError("its waypoints have different numbers of coordinates")
    for key in ("first_failed", "last_failed"):
        if not isinstance(item.get(key), str):
            raise ValueError(f"'{key}' is not a time stamp")
    passes = item.get("passes", 0)
    if isinstance(passes, bool) or not isinstance(passes, int) or passes < 0:
        raise ValueError(f"'passes' must be a non-negative integer; got {passes!r}")
    return StoredExample(tuple(waypoints), item["first_failed"], item["last_failed"], passes)
