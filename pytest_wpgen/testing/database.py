"""The example database: failing waypoint sets kept on disk and replayed first next time.

A directory database, after Hypothesis' ``DirectoryBasedExampleDatabase``.  Under the
database folder (default ``.wpgen/examples``) each test and search configuration has a
folder, named by a readable stem of the test id and a digest of the test id and the
configuration; in it, each failing waypoint set has a file named by a digest of its
waypoints, and a small file with its replay history::

    .wpgen/examples/test_nav.py__test_x-3f9c0e1a2b4d5e6f/
        5d41402abc4b2a76b9719d91.json      {"version": 2, "test": "<node id>", "configuration": {...},
                                            "waypoints": [[x, y(, z)], ...], "first_failed": "<ISO time>"}
        5d41402abc4b2a76b9719d91.history   {"last_failed": "<ISO time>", "passes": 0}

An example file is created once and never rewritten (create-only, :func:`~pytest_wpgen.files.create_once`):
two pytest processes that store failures of one test at the same time keep each other's,
and the folders of two CI jobs merge by copying one into the other.  A history file is
replaced atomically; two runs replaying one example at once may count one pass instead of
two, never lose the example.

Policy (like Hypothesis's database, but visible): a failing case is stored; on the next
run it is replayed before any new search.  A replayed example that fails again has its
``passes`` reset to 0; one that passes has ``passes`` incremented and is dropped after
:data:`KEEP_PASSING_RUNS` consecutive passing runs, so a fix is confirmed a few times
before the evidence is forgotten.  At most :data:`MAX_EXAMPLES` examples are kept per
test and configuration (the most recent failures).  Saving never removes an example it
was not given (another process's).

Each example is validated on its own: a malformed file - deep nesting included - is
reported, set aside as ``*.corrupt`` and skipped; an example of another test is not
replayed.  The single-file layout of version 1 (``<stem>-<digest>-<configuration>.json``)
is still read, and moved into the folder on the next save.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..files import atomic_write_text, create_once, read_json
from ..evidence.recording import safe_file_stem

__all__ = ["ExampleDatabase", "StoredExample", "KEEP_PASSING_RUNS", "MAX_EXAMPLES", "configuration_key"]

KEEP_PASSING_RUNS = 3
MAX_EXAMPLES = 20
_VERSION = 2
_V1 = 1
HISTORY_SUFFIX = ".history"
CORRUPT_SUFFIX = ".corrupt"


def _now() -> str:
    # microseconds: the failures of one run, stored one after the other, replay in that order
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="microseconds")


def _digest(text: str, length: int) -> str:
    return hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:length]


def configuration_key(configuration: Mapping[str, Any]) -> str:
    """A short stable hash of a JSON-able configuration mapping."""
    return _digest(json.dumps(configuration, sort_keys=True, default=str), 12)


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

    @property
    def name(self) -> str:
        """The file name stem: a digest of the waypoints (the same waypoints, the same file)."""
        return _digest(json.dumps([list(p) for p in self.waypoints]), 24)


class ExampleDatabase:
    """Failing examples under ``root``: a folder per test and configuration, a file per example."""

    def __init__(self, root: str | os.PathLike):
        self.root = Path(root)

    def folder_for(self, test_id: str, configuration: Mapping[str, Any]) -> Path:
        """The folder of ``test_id`` under ``configuration``: readable stem, keyed by the full test id."""
        key = _digest(json.dumps([test_id, configuration], sort_keys=True, default=str), 16)
        return self.root / f"{safe_file_stem(test_id, 80)}-{key}"

    def path_for(self, test_id: str, configuration: Mapping[str, Any], example: StoredExample) -> Path:
        """The file of one stored example."""
        return self.folder_for(test_id, configuration) / f"{example.name}.json"

    def _v1_paths(self, test_id: str, configuration: Mapping[str, Any]) -> list[Path]:
        stem, key = safe_file_stem(test_id, 100), configuration_key(configuration)
        return [self.root / f"{stem}-{_digest(test_id, 8)}-{key}.json",     # version 1
                self.root / f"{stem}-{key}.json"]                           # before 0.1.1: ids could share it

    # ---- reading ----------------------------------------------------------------------------
    def load(self, test_id: str, configuration: Mapping[str, Any]) -> tuple[list[StoredExample], list[str]]:
        """The stored examples (oldest failure first) and the problems found (empty if none)."""
        examples: dict[str, StoredExample] = {}
        problems: list[str] = []
        folder = self.folder_for(test_id, configuration)
        for path in sorted(folder.glob("*.json")) if folder.is_dir() else ():
            example, problem = self._read_example(path, test_id)
            if problem:
                problems.append(problem)
            if example is not None:
                examples[example.name] = example
        for path in self._v1_paths(test_id, configuration):
            if path.exists():
                old, old_problems = _read_v1(path, test_id)
                problems += old_problems
                for example in old:
                    examples.setdefault(example.name, example)
        return sorted(examples.values(), key=lambda e: (e.first_failed, e.name)), problems

    def _read_example(self, path: Path, test_id: str) -> tuple[StoredExample | None, str | None]:
        try:
            data = read_json(path)
            if not isinstance(data, dict) or data.get("version") != _VERSION:
                raise ValueError(f"not a pytest-wpgen example file of version {_VERSION}")
            example = _example(data)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            _set_aside(path)
            return None, f"skipped corrupted example file {str(path)!r} (set aside as *{CORRUPT_SUFFIX}): {exc}"
        if data.get("test") != test_id:
            return None, f"skipped example file {str(path)!r}: it belongs to {data.get('test')}, not to {test_id}"
        if path.stem != example.name:            # written or edited by hand: file it under its digest
            history = path.with_suffix(HISTORY_SUFFIX)
            target = path.with_name(f"{example.name}.json")
            if target.exists():
                _remove(path)                         # the same waypoints are stored already
                return None, None
            os.replace(path, target)
            if history.exists():
                os.replace(history, target.with_suffix(HISTORY_SUFFIX))
            path = target
        return _with_history(example, path.with_suffix(HISTORY_SUFFIX)), None

    # ---- writing ----------------------------------------------------------------------------
    def save(self, test_id: str, configuration: Mapping[str, Any], examples: Iterable[StoredExample]) -> Path | None:
        """Store ``examples`` (create-only) with their histories; remove the expired ones and,
        beyond :data:`MAX_EXAMPLES`, the oldest.  Examples not given are left alone.

        Returns the test's folder (None when it holds no example afterwards).
        """
        folder = self.folder_for(test_id, configuration)
        for example in examples:
            path = folder / f"{example.name}.json"
            if example.expired:
                _remove(path)
                continue
            create_once(path, json.dumps({"version": _VERSION, "test": test_id,
                                          "configuration": dict(configuration),
                                          "waypoints": [list(p) for p in example.waypoints],
                                          "first_failed": example.first_failed}, indent=1, default=str) + "\n")
            atomic_write_text(path.with_suffix(HISTORY_SUFFIX),
                              json.dumps({"last_failed": example.last_failed, "passes": example.passes}) + "\n")
        for old in self._v1_paths(test_id, configuration):    # moved into the folder above
            if old.exists() and not _read_v1(old, test_id)[1]:
                old.unlink(missing_ok=True)
        if not folder.is_dir():
            return None
        if len(list(folder.glob("*.json"))) > MAX_EXAMPLES:     # read the histories only when trimming
            kept, _ = self.load(test_id, configuration)
            for example in sorted(kept, key=lambda e: e.last_failed)[:-MAX_EXAMPLES]:
                _remove(folder / f"{example.name}.json")
        if not any(folder.glob("*.json")):
            for leftover in folder.glob(f"*{HISTORY_SUFFIX}"):
                leftover.unlink(missing_ok=True)
            try:
                folder.rmdir()
            except OSError:                       # set-aside files, or another process's example meanwhile
                pass
            return None
        return folder


def _remove(path: Path) -> None:
    path.unlink(missing_ok=True)
    path.with_suffix(HISTORY_SUFFIX).unlink(missing_ok=True)


def _set_aside(path: Path) -> None:
    try:
        os.replace(path, path.with_name(path.name + CORRUPT_SUFFIX))
    except OSError:
        pass


def _with_history(example: StoredExample, path: Path) -> StoredExample:
    """``example`` with the history stored beside it (a missing or bad history: never passed since)."""
    try:
        data = read_json(path)
        passes, last = data["passes"], data["last_failed"]
        if isinstance(passes, bool) or not isinstance(passes, int) or passes < 0 or not isinstance(last, str):
            raise ValueError
    except (OSError, ValueError, KeyError, TypeError):
        return example
    return replace(example, last_failed=last, passes=passes)


def _read_v1(path: Path, test_id: str) -> tuple[list[StoredExample], list[str]]:
    """The examples of a version-1 file (one file per test and configuration)."""
    try:
        data = read_json(path)
        if not isinstance(data, dict) or data.get("version") != _V1 or not isinstance(data.get("examples"), list):
            raise ValueError("not a pytest-wpgen example file of version 1")
    except (OSError, ValueError) as exc:
        return [], [f"skipped corrupted example file {str(path)!r}: {exc}"]
    if data.get("test") != test_id:
        return [], [f"skipped example file {str(path)!r}: it belongs to {data.get('test')}, not to {test_id}"]
    examples, problems = [], []
    for number, item in enumerate(data["examples"], start=1):
        try:
            example = _example(item)
            passes = item.get("passes", 0)
            if isinstance(passes, bool) or not isinstance(passes, int) or passes < 0:
                raise ValueError(f"'passes' must be a non-negative integer; got {passes!r}")
            if not isinstance(item.get("last_failed"), str):
                raise ValueError("'last_failed' is not a time stamp")
            examples.append(replace(example, last_failed=item["last_failed"], passes=passes))
        except ValueError as exc:
            problems.append(f"skipped stored example {number} of {str(path)!r}: {exc}")
    return examples, problems


def _example(item: Any) -> StoredExample:
    """One stored example (its waypoints and first failure) from its JSON; ``ValueError`` saying what is wrong."""
    if not isinstance(item, Mapping):
        raise ValueError(f"expected an object with 'waypoints', got {type(item).__name__}")
    points = item.get("waypoints")
    if not isinstance(points, list) or not points:
        raise ValueError("'waypoints' is not a list of points")
    waypoints = []
    for point in points:
        if not isinstance(point, list) or not point or not all(
                isinstance(c, (int, float)) and not isinstance(c, bool) for c in point):
            raise ValueError(f"'waypoints' must be a list of [x, y(, z)] numbers; found {json.dumps(point)[:80]}")
        waypoints.append(tuple(float(c) for c in point))
    if len({len(p) for p in waypoints}) != 1:
        raise ValueError("its waypoints have different numbers of coordinates")
    if not isinstance(item.get("first_failed"), str):
        raise ValueError("'first_failed' is not a time stamp")
    return StoredExample(tuple(waypoints), item["first_failed"], item["first_failed"], 0)
