"""Do a campaign's committed results hold on this engine?  Every stored front member simulated again.

A compact result stores the members of a run's two fronts: their waypoints (exactly;
files written before 2026-12-19 to 10 significant digits), objectives, leg counts and
their classes under every profile.
:func:`check_result` simulates each member again with the run's vessel (the
registry's, under the run's profile) and compares:

* ``diverged`` and the leg counts, exactly;
* fit_unstable to 1e-9 (relative: it is counts over the plan's legs);
* fit_distWPs to 1e-5 m (older files' waypoints are rounded, by up to about 1 µm);
* the classes under every stored classifier, exactly.

A campaign resumed in another session, on another machine or after an engine
change is checked this way before its runs are mixed with new ones
(``wpgen verify CAMPAIGN``).  A full result file is not checked (it is
reported as such): its members are in it, but a campaign writes compact ones.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import os
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..validation import integer

__all__ = ["DIST_TOLERANCE", "UNSTABLE_RTOL", "FileCheck", "check_result", "summary_line", "verify_campaign"]

#: fit_distWPs agreement (m): older compact files store waypoints rounded by up to about 1 µm.
DIST_TOLERANCE = 1e-5
#: fit_unstable agreement (relative).
UNSTABLE_RTOL = 1e-9


@dataclass(frozen=True)
class FileCheck:
    """The outcome for one result file: ``members`` checked, ``problems`` found (one line each),
    ``skipped`` the reason it was not checked ("" when it was)."""

    file: str
    members: int
    problems: tuple[str, ...] = ()
    skipped: str = ""

    @property
    def ok(self) -> bool:
        return not self.problems and not self.skipped


def _task_and_vessel(compact: Any):
    from .. import vessels
    from ..search.runner import task_from_settings
    from .compact import _run_profile

    vessel = _run_profile(compact.settings).vessel_for(vessels.get(compact.vessel))
    return task_from_settings(vessel, compact.plan, compact.settings, classify=False), vessel


def _objective_problems(k: int, stored: Any, again: Any) -> list[str]:
    if stored.diverged or again.diverged:
        return [] if stored.diverged == again.diverged else \
            [f"member {k}: diverged {again.diverged} now, {stored.diverged} when stored"]
    out = []
    if tuple(again.leg_counts) != tuple(stored.leg_counts):
        out.append(f"member {k}: leg counts {list(again.leg_counts)} now, {list(stored.leg_counts)} stored")
    if not math.isclose(again.unstable, stored.unstable, rel_tol=UNSTABLE_RTOL):
        out.append(f"member {k}: fit_unstable {again.unstable!r} now, {stored.unstable!r} stored")
    if abs(again.dist - stored.dist) > DIST_TOLERANCE:
        out.append(f"member {k}: fit_distWPs {again.dist!r} m now, {stored.dist!r} m stored")
    return out


def check_result(data: Mapping[str, Any], file: str) -> FileCheck:
    """Check one result file's JSON ``data`` (see the module docstring)."""
    from ..evaluate import evaluate_batch
    from .compact import COMPACT_FORMAT, CompactResult, member_classes

    if data.get("format") != COMPACT_FORMAT:
        return FileCheck(file, 0, skipped=f"not a compact result (format {data.get('format')!r})")
    try:
        compact = CompactResult.from_dict(data)
        task, vessel = _task_and_vessel(compact)
    except (KeyError, TypeError, ValueError) as exc:
        return FileCheck(file, 0, problems=(f"unreadable: {type(exc).__name__}: {exc}",))
    members = compact.members
    again = evaluate_batch(task, [m.waypoints.array for m in members])
    problems = [p for k, (m, a) in enumerate(zip(members, again)) for p in _objective_problems(k, m, a)]
    classes = member_classes(vessel, members, compact.settings, [n for n in compact.classes if n != "run"])
    for name, stored in compact.classes.items():
        now = classes.get(name)
        if now is None:
            problems.append(f"classes under {name!r}: no such profile here")
            continue
        for k, (a, b) in enumerate(zip(now, stored)):
            if tuple(a) != tuple(b):
                problems.append(f"member {k}: classes under {name!r} {''.join(c[0].upper() for c in a)} now, "
                                f"{''.join(c[0].upper() for c in b)} stored")
    return FileCheck(file, len(members), tuple(problems))


def _check_file(folder: Path, path: Path) -> FileCheck:
    rel = path.relative_to(folder).as_posix()
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        return FileCheck(rel, 0, problems=(f"unreadable: {exc}",))
    return check_result(data, rel)


def verify_campaign(folder: str | os.PathLike, progress: Callable[[int, int, FileCheck], Any] | None = None,
                    workers: int = 1) -> list[FileCheck]:
    """:func:`check_result` of every ``runs/**/run-*.json`` of a campaign folder, in path order;
    ``progress(done, total, check)`` after each file (in the order they finish); ``workers``
    processes check files side by side.  Raises ``ValueError`` when there is no file."""
    folder = Path(folder)
    files = sorted((folder / "runs").rglob("run-*.json"))
    if not files:
        raise ValueError(f"{folder} has no result files (runs/**/run-*.json)")
    workers = integer("workers", workers, 1)
    checks: dict[Path, FileCheck] = {}

    def done(path: Path, check: FileCheck) -> None:
        checks[path] = check
        if progress is not None:
            progress(len(checks), len(files), check)

    if workers == 1:
        for path in files:
            done(path, _check_file(folder, path))
    else:
        with ProcessPoolExecutor(max_workers=min(workers, len(files)),
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(_check_file, folder, path): path for path in files}
            for future in as_completed(futures):
                done(futures[future], future.result())
    return [checks[path] for path in files]


def summary_line(checks: Sequence[FileCheck]) -> str:
    """One line: files and members checked, and how many disagree."""
    checked = [c for c in checks if not c.skipped]
    bad = [c for c in checked if c.problems]
    members = sum(c.members for c in checked)
    skipped = len(checks) - len(checked)
    tail = f"; {skipped} not checked" if skipped else ""
    if bad:
        return (f"{len(bad)} of {len(checked)} result files disagree with this engine "
                f"({sum(len(c.problems) for c in bad)} problems; {members} members checked{tail})")
    return f"all {members} members of {len(checked)} result files agree with this engine{tail}"
