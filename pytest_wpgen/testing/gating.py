"""CI gating: per-test search statistics saved under a name and compared with a later run.

``--wpgen-save=NAME`` stores, for every ``@wpgen.search`` test, the statistics of its
search (evaluations, front size, hypervolume of the front with a fixed reference,
failing cases, leg-class counts) as ``.wpgen/stats/NAME.json``.
``--wpgen-compare=NAME --wpgen-compare-fail=hv:5%,failures:0`` compares the current
run with it and fails the session when the navigation got worse:

* ``hv:X%`` - the front's hypervolume grew by more than X percent (``hv:X``: by more
  than X absolute).  A larger hypervolume means the search found more unstable
  cases closer to the plan: the navigation is easier to break.
* ``failures:N`` - more than N additional failing cases.

The hypervolume uses fixed normalisation (:func:`~pytest_wpgen.engine.hypervolume.normalised_objectives`):
fit_distWPs over the search space's largest distance, fit_unstable over the plan's
own value under the vessel's MSS navigation, reference point (1, 0), so a baseline and
a new run (with another navigation) are on one scale.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import re
from collections.abc import Mapping
from dataclasses import MISSING, asdict, dataclass, field
from pathlib import Path
from typing import Any

from ..environment import versions
from ..files import atomic_write_text, read_json
from ..validation import integer

__all__ = ["SearchStatistics", "FailCriterion", "ComparisonRow", "parse_fail_criteria", "save_statistics",
           "load_statistics", "compare_statistics", "STATS_DIR"]

STATS_DIR = Path(".wpgen") / "stats"
_NAME = re.compile(r"^[A-Za-z0-9._-]+$")


@dataclass(frozen=True)
class SearchStatistics:
    """What one ``@wpgen.search`` test's search and oracle run produced."""

    test_id: str
    vessel: str
    strategy: str
    budget: int
    seed: int
    evaluations: int
    wall_time: float
    front_size: int
    hypervolume: float
    cases_checked: int
    failing_cases: int
    replayed_cases: int
    class_counts: Mapping[str, int] = field(default_factory=dict)
    skipped_cases: int = 0
    #: which front ``front_size``, ``hypervolume`` and ``class_counts`` are of: the profile's
    #: (:data:`pytest_wpgen.profiles.FRONTS`); files written before it was recorded used the archive's
    front: str = "archive"

    def __post_init__(self) -> None:
        for name in ("test_id", "vessel", "strategy", "front"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(f"{name} must be a string; got {getattr(self, name)!r}")
        for name in ("budget", "evaluations", "front_size", "cases_checked", "failing_cases", "replayed_cases",
                     "skipped_cases", "seed"):
            integer(name, getattr(self, name), 0)
        for name in ("wall_time", "hypervolume"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number; got {value!r}")
        if not isinstance(self.class_counts, Mapping) or not all(
                isinstance(k, str) for k in self.class_counts):
            raise ValueError(f"class_counts must map leg classes to counts; got {self.class_counts!r}")
        for key, count in self.class_counts.items():
            integer(f"class_counts[{key!r}]", count, 0)

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["class_counts"] = dict(self.class_counts)
        return data

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "SearchStatistics":
        """The statistics in ``data``; ``ValueError`` naming the first missing or malformed field."""
        if not isinstance(data, Mapping):
            raise ValueError(f"expected an object of statistics, got {type(data).__name__}")
        values = {}
        for name, f in cls.__dataclass_fields__.items():
            if name in data:
                values[name] = data[name]
            elif f.default is MISSING and f.default_factory is MISSING:
                raise ValueError(f"the field {name!r} is missing")
        return cls(**values)

    def class_percentages(self) -> dict[str, float]:
        total = sum(self.class_counts.values())
        return {k: (100.0 * v / total if total else 0.0) for k, v in self.class_counts.items()}


@dataclass(frozen=True)
class FailCriterion:
    """``metric`` may worsen by at most ``threshold`` (relative when ``relative``)."""

    metric: str          # "hv" | "failures"
    threshold: float
    relative: bool

    def __str__(self) -> str:
        return f"{self.metric}:{self.threshold:g}{'%' if self.relative else ''}"


def parse_fail_criteria(text: str) -> tuple[FailCriterion, ...]:
    """Parse ``"hv:5%,failures:0"``; raises ``ValueError`` with a message a person understands."""
    criteria = []
    for part in filter(None, (p.strip() for p in text.split(","))):
        match = re.fullmatch(r"(hv|failures):([0-9]*\.?[0-9]+)(%?)", part)
        if not match:
            raise ValueError(
                f"cannot read the gate {part!r}: expected 'hv:<number>[%]' or 'failures:<number>', e.g. hv:5%,failures:0")
        metric, number, percent = match.groups()
        criteria.append(FailCriterion(metric, float(number), bool(percent)))
    if not criteria:
        raise ValueError("no gate given: expected e.g. hv:5% or failures:0")
    return tuple(criteria)


def check_name(name: str) -> str:
    if not _NAME.match(name):
        raise ValueError(f"statistics name {name!r} may only contain letters, digits, '.', '_' and '-'")
    return name


def save_statistics(root: str | os.PathLike, name: str, stats: Mapping[str, SearchStatistics]) -> Path:
    """Write the statistics atomically as ``root/.wpgen/stats/NAME.json``; returns the path."""
    folder = Path(root) / STATS_DIR
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{check_name(name)}.json"
    payload = {
        "version": 1,
        "name": name,
        "datetime": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "machine_info": {"node": platform.node(), "python": platform.python_version(),
                         "machine": platform.machine()},
        "versions": versions(),          # what computed the statistics (pytest_wpgen.environment)
        "tests": {test_id: s.to_dict() for test_id, s in sorted(stats.items())},
    }
    return atomic_write_text(path, json.dumps(payload, indent=1))


def load_statistics(root: str | os.PathLike, name: str) -> dict[str, SearchStatistics]:
    """Read ``root/.wpgen/stats/NAME.json``; ``ValueError`` naming the file if absent or unreadable."""
    path = Path(root) / STATS_DIR / f"{check_name(name)}.json"
    try:
        data = read_json(path)
        tests = data.get("tests") if isinstance(data, dict) else None
        if not isinstance(tests, dict):
            raise ValueError("it has no 'tests' object (not a file written by --wpgen-save)")
    except FileNotFoundError:
        raise ValueError(f"no saved wpgen statistics named {name!r} (looked for {str(path)!r}); "
                         f"save some first with --wpgen-save={name}") from None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"cannot read saved wpgen statistics {str(path)!r}: {exc}") from None
    statistics = {}
    for test_id, entry in tests.items():
        try:
            statistics[test_id] = SearchStatistics.from_dict(entry)
        except (ValueError, TypeError) as exc:
            raise ValueError(f"cannot read saved wpgen statistics {str(path)!r}: test {test_id!r}: {exc}") from None
    return statistics


@dataclass(frozen=True)
class ComparisonRow:
    test_id: str
    hv_before: float | None
    hv_now: float
    failures_before: int | None
    failures_now: int
    violations: tuple[str, ...]

    @property
    def hv_change_percent(self) -> float | None:
        if self.hv_before is None or self.hv_before == 0:
            return None
        return 100.0 * (self.hv_now - self.hv_before) / self.hv_before


def compare_statistics(baseline: Mapping[str, SearchStatistics], current: Mapping[str, SearchStatistics],
                       criteria: tuple[FailCriterion, ...] = ()) -> list[ComparisonRow]:
    """One row per current test; ``violations`` names each gate that the test broke."""
    rows = []
    for test_id, now in sorted(current.items()):
        before = baseline.get(test_id)
        violations = []
        if before is not None and criteria and before.front != now.front:
            violations.append(f"the saved hypervolume is of the {before.front} front, this run's of the {now.front} "
                              f"front: not comparable (save the baseline again with this version)")
        elif before is not None:
            for c in criteria:
                if c.metric == "hv":
                    growth = now.hypervolume - before.hypervolume
                    limit = c.threshold / 100.0 * abs(before.hypervolume) if c.relative else c.threshold
                    if growth > limit + 1e-12:
                        violations.append(f"hypervolume {before.hypervolume:.4g} -> {now.hypervolume:.4g} "
                                          f"(worse by more than {c})")
                else:
                    more = now.failing_cases - before.failing_cases
                    limit = c.threshold / 100.0 * before.failing_cases if c.relative else c.threshold
                    if more > limit:
                        violations.append(f"failing cases {before.failing_cases} -> {now.failing_cases} "
                                          f"(worse by more than {c})")
        rows.append(ComparisonRow(test_id, before.hypervolume if before else None, now.hypervolume,
                                  before.failing_cases if before else None, now.failing_cases, tuple(violations)))
    return rows
