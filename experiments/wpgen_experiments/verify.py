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

Results are reproducible bit for bit on the vector path they were made on
(:mod:`~pytest_wpgen.vessels.kernel.vecmath`): on another, the transcendentals differ in
their last bits, and a member that just grazes a switching circle or a classifier
threshold can come out otherwise.  So each file is checked on its own path when this
CPU has it (in worker processes started with ``WPGEN_VECMATH`` set): the path is in
the file's ``settings.versions.vector_path`` (files written since 2026-12-20) or,
failing that, in the manifest's session that wrote it.  A file whose path this CPU
lacks, or whose path is not recorded, is checked on this process's path, and the
summary says so.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing
import os
from collections import Counter
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, replace
from datetime import datetime
from pathlib import Path
from typing import Any

from pytest_wpgen.engine.workers import end_with_parent
from pytest_wpgen.files import read_json
from pytest_wpgen.validation import integer

__all__ = ["DIST_TOLERANCE", "UNSTABLE_RTOL", "FileCheck", "check_result", "summary_line", "verify_campaign",
           "vector_paths_from_manifest"]

#: fit_distWPs agreement (m): older compact files store waypoints rounded by up to about 1 µm.
DIST_TOLERANCE = 1e-5
#: fit_unstable agreement (relative).
UNSTABLE_RTOL = 1e-9


@dataclass(frozen=True)
class FileCheck:
    """The outcome for one result file: ``members`` checked, ``problems`` found (one line each),
    ``skipped`` the reason it was not checked ("" when it was); ``made_on`` the vector path
    the file was made on ("" when not recorded), ``checked_on`` the one it was checked on."""

    file: str
    members: int
    problems: tuple[str, ...] = ()
    skipped: str = ""
    made_on: str = ""
    checked_on: str = ""

    @property
    def ok(self) -> bool:
        return not self.problems and not self.skipped


def _task_and_vessel(compact: Any):
    from pytest_wpgen.engine.request import task_from_settings, vessel_from_settings

    vessel = vessel_from_settings(compact.vessel, compact.settings)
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
    from pytest_wpgen.engine.evaluate import evaluate_batch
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


def _check_file(folder: Path, path: Path, made_on: str) -> FileCheck:
    from pytest_wpgen.vessels.kernel import vector_path

    rel = path.relative_to(folder).as_posix()
    try:
        data = read_json(path)
    except (OSError, ValueError) as exc:
        return FileCheck(rel, 0, problems=(f"unreadable: {exc}",), made_on=made_on, checked_on=vector_path())
    return replace(check_result(data, rel), made_on=made_on, checked_on=vector_path())


def _stamped_path(data: Any) -> str:
    """The vector path a result file records (``settings.versions.vector_path``), "" when none."""
    try:
        path = data["settings"]["versions"]["vector_path"]
    except (KeyError, TypeError):
        return ""
    return path if isinstance(path, str) else ""


def _instant(text: Any) -> datetime | None:
    try:
        return datetime.fromisoformat(text)
    except (TypeError, ValueError):
        return None


def vector_paths_from_manifest(manifest: Mapping[str, Any] | None) -> dict[str, str]:
    """Result file (relative to the campaign folder) -> the vector path of the session that wrote it.

    A task's ``finished`` instant falls in one session (from ``started`` to ``finished``, or
    to ``updated`` when it was cut off); that session's ``versions.vector_path`` is the
    file's.  Files whose session or path is not recorded are left out.
    """
    if not manifest:
        return {}
    windows = []
    for session in manifest.get("sessions") or ():
        if not isinstance(session, Mapping):
            continue
        path = (session.get("versions") or {}).get("vector_path")
        start = _instant(session.get("started"))
        end = _instant(session.get("finished")) or _instant(session.get("updated"))
        if isinstance(path, str) and start is not None:
            windows.append((start, end, path))
    out = {}
    for task in manifest.get("tasks") or ():
        if not isinstance(task, Mapping) or task.get("status") != "done":
            continue
        finished = _instant(task.get("finished"))
        paths = [path for start, end, path in windows
                 if finished is not None and start <= finished and (end is None or finished <= end)]
        if paths and isinstance(task.get("file"), str):
            out[task["file"]] = paths[-1]          # the latest session started before it, if two overlap
    return out


@contextlib.contextmanager
def _environment(name: str, value: str) -> Iterator[None]:
    """``os.environ[name]`` set to ``value`` for the block: what a spawned worker inherits."""
    before = os.environ.get(name)
    os.environ[name] = value
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = before


def verify_campaign(folder: str | os.PathLike, progress: Callable[[int, int, FileCheck], Any] | None = None,
                    workers: int = 1, own_path: bool = True) -> list[FileCheck]:
    """:func:`check_result` of every ``runs/**/run-*.json`` of a campaign folder, in path order;
    ``progress(done, total, check)`` after each file (in the order they finish); ``workers``
    processes check files side by side.  Each file is checked on the vector path it was made
    on when this CPU has it (``own_path``; False: all on this process's path).  Raises
    ``ValueError`` when there is no file or the manifest is unreadable."""
    from pytest_wpgen.vessels.kernel import supported_paths, vector_path
    from .campaign import load_manifest

    folder = Path(folder)
    files = sorted((folder / "runs").rglob("run-*.json"))
    if not files:
        raise ValueError(f"{folder} has no result files (runs/**/run-*.json)")
    workers = integer("workers", workers, 1)
    from_manifest = vector_paths_from_manifest(load_manifest(folder))
    made_on = {}
    for path in files:
        rel = path.relative_to(folder).as_posix()
        try:
            made_on[path] = _stamped_path(read_json(path)) or from_manifest.get(rel, "")
        except (OSError, ValueError):
            made_on[path] = from_manifest.get(rel, "")      # _check_file reports it unreadable
    here, supported = vector_path(), supported_paths()
    groups: dict[str, list[Path]] = {}
    for path in files:
        on = made_on[path] if own_path and made_on[path] in supported else here
        groups.setdefault(on, []).append(path)
    checks: dict[Path, FileCheck] = {}

    def done(path: Path, check: FileCheck) -> None:
        checks[path] = check
        if progress is not None:
            progress(len(checks), len(files), check)

    for on, group in sorted(groups.items(), key=lambda item: item[0] != here):
        if on == here and workers == 1:
            for path in group:
                done(path, _check_file(folder, path, made_on[path]))
            continue
        # a worker takes its vector path from its environment when it starts (vessels.kernel.vecmath)
        with _environment("WPGEN_VECMATH", on), \
                ProcessPoolExecutor(max_workers=min(workers, len(group)), initializer=end_with_parent,
                                    mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(_check_file, folder, path, made_on[path]): path for path in group}
            for future in as_completed(futures):
                done(futures[future], future.result())
    return [checks[path] for path in files]


def _path_notes(checked: Sequence[FileCheck]) -> str:
    from pytest_wpgen.vessels.kernel import supported_paths

    notes = []
    unrecorded = Counter(c.checked_on for c in checked if not c.made_on)
    crossed = Counter((c.made_on, c.checked_on) for c in checked if c.made_on and c.made_on != c.checked_on)
    for on, n in unrecorded.items():
        notes.append(f"{n} made on an unrecorded vector path, checked on {on}")
    for (made, on), n in crossed.items():
        why = "as asked" if made in supported_paths() else f"this CPU has no {made} path"
        notes.append(f"{n} made on the {made} vector path, checked on {on} ({why}: a difference "
                     f"there may be the last bits of the vector maths)")
    return "".join(f"; {note}" for note in notes)


def summary_line(checks: Sequence[FileCheck]) -> str:
    """One line: files and members checked, how many disagree, and the files not checked on
    the vector path they were made on."""
    checked = [c for c in checks if not c.skipped]
    bad = [c for c in checked if c.problems]
    members = sum(c.members for c in checked)
    skipped = len(checks) - len(checked)
    tail = (f"; {skipped} not checked" if skipped else "") + _path_notes(checked)
    if bad:
        return (f"{len(bad)} of {len(checked)} result files disagree with this engine "
                f"({sum(len(c.problems) for c in bad)} problems; {members} members checked{tail})")
    return f"all {members} members of {len(checked)} result files agree with this engine{tail}"
