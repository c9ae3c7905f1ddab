"""Rerun recordings (``.rrd``) of simulated cases, written without a viewer.

A recording holds, in the NED world frame (x north, y east, z down, m):

* ``world/plan`` and ``world/waypoints``: the original and the modified waypoints (3-D points);
* ``world/path/<leg>``: the vessel's path, one line strip per leg, coloured by the
  leg's class (stable green, unstable red, missing grey), and ``world/path/after``
  for the samples after the last waypoint became active;
* ``attitude/{roll,pitch,yaw}`` (rad) and ``tracking/{cross_track,vertical_track}``
  (m) as time series on the ``t`` timeline (s), logged as whole columns;
* ``summary``: a Markdown text of the case;
* ``adaptation`` (only for a run with adaptations, see
  :attr:`~pytest_wpgen.vessels.Trajectory.adaptations`): one text-log event per
  navigation change on the ``t`` timeline ("t = 120.0 s: delta_h 500 -> 800"), and
  ``adaptation/count``, the number of changes so far as a step series;

with a default blueprint (3-D view, two time-series views, the summary, and the
adaptation log when there is one).  Open a file with ``rerun FILE.rrd``.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["RecordingError", "write_recording", "safe_file_stem", "LEG_CLASS_COLOURS"]

#: RGB colour of each sub-path class in recordings and plots.
LEG_CLASS_COLOURS = {
    "stable": (46, 160, 67),
    "unstable": (215, 48, 39),
    "missing": (150, 150, 150),
}
_AFTER_LAST_COLOUR = (90, 90, 200)
_PLAN_COLOUR = (120, 120, 120)
_WAYPOINT_COLOUR = (255, 140, 0)


class RecordingError(OSError):
    """A recording could not be written (the message names the path and the reason)."""


def safe_file_stem(text: str, max_length: int = 120) -> str:
    """A file-name stem safe on every OS, derived from ``text`` (e.g. a pytest node id).

    Characters other than letters, digits, ``.``, ``_`` and ``-`` become ``_``; long
    names are cut and suffixed with a short hash so that distinct ids stay distinct.
    """
    stem = re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._") or "case"
    if len(stem) > max_length:
        digest = hashlib.sha1(text.encode()).hexdigest()[:10]
        stem = f"{stem[: max_length - 11]}_{digest}"
    return stem


def _leg_strips(trajectory, leg_classes: Sequence[str], stride: int):
    strips, colours, names = [], [], []
    position = np.asarray(trajectory.position)[::stride]
    leg = np.asarray(trajectory.leg)[::stride]
    for i, cls in enumerate(leg_classes):
        idx = np.flatnonzero(leg == i)
        if idx.size == 0:
            continue
        # join the strip to the next sample so that the path has no gaps
        stop = min(idx[-1] + 2, len(position))
        strips.append(position[idx[0]:stop])
        colours.append(LEG_CLASS_COLOURS.get(cls, _PLAN_COLOUR))
        names.append(f"leg_{i}")
    after = np.flatnonzero(leg < 0)
    if after.size:
        strips.append(position[after[0]:])
        colours.append(_AFTER_LAST_COLOUR)
        names.append("after")
    return strips, colours, names


def _log_adaptations(rec, rr, adaptations) -> None:
    """The ``adaptation`` entity: one text event per navigation change, and a count series."""
    times = np.array([float(a.time) for a in adaptations])
    texts = [a.describe() if hasattr(a, "describe") else f"t = {a.time} s: navigation changed" for a in adaptations]
    rec.send_columns("adaptation", indexes=[rr.TimeColumn("t", duration=times)],
                     columns=rr.TextLog.columns(text=texts, level=["INFO"] * len(texts)))
    count_times = np.concatenate(([0.0], times))
    rec.send_columns("adaptation/count", indexes=[rr.TimeColumn("t", duration=count_times)],
                     columns=rr.Scalars.columns(scalars=np.arange(len(count_times), dtype=np.float64)))


def write_recording(path: str | Path, trajectory, *, plan=None, leg_classes: Sequence[str] | None = None,
                    summary: str = "", application_id: str = "pytest_wpgen",
                    recording_id: str | None = None, max_samples: int = 6000) -> Path:
    """Write ``trajectory`` (a :class:`~pytest_wpgen.vessels.Trajectory`) as a Rerun ``.rrd``.

    ``plan`` is the original waypoint set (shown beside the modified one),
    ``leg_classes`` the sub-path classes (one per leg) used to colour the path,
    ``summary`` Markdown text.  Signals are decimated to at most ``max_samples``
    samples (every k-th sample, no averaging) to keep files small (about 1 MB for a
    Mariner run).  Returns the path written.  Raises
    :class:`RecordingError` naming the path when it cannot be written.
    """
    import rerun as rr
    import rerun.blueprint as rrb

    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "ab"):
            pass
    except OSError as exc:
        raise RecordingError(f"cannot write recording {str(path)!r}: {exc.strerror or exc}") from None

    waypoints = np.asarray(trajectory.waypoints.array)
    n_legs = waypoints.shape[0] - 1
    classes = tuple(leg_classes) if leg_classes is not None else ("stable",) * n_legs

    def as_3d(points):
        points = np.asarray(points, dtype=float)
        if points.shape[1] == 2:
            points = np.column_stack((points, np.zeros(len(points))))
        return points

    adaptations = tuple(getattr(trajectory, "adaptations", ()) or ())
    side_views = [
        rrb.TimeSeriesView(origin="attitude", name="attitude (rad)"),
        rrb.TimeSeriesView(origin="tracking", name="tracking errors (m)"),
    ]
    if adaptations:
        side_views.append(rrb.TextLogView(origin="adaptation", name="adaptations"))
    side_views.append(rrb.TextDocumentView(origin="summary", name="case"))
    blueprint = rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="path (NED)"),
            rrb.Vertical(*side_views),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
    rec = rr.RecordingStream(application_id, recording_id=recording_id or path.stem)
    try:
        rec.save(str(path), default_blueprint=blueprint)
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
        if plan is not None:
            rec.log("world/plan", rr.Points3D(as_3d(np.asarray(plan)), radii=3.0, colors=_PLAN_COLOUR,
                                              labels=[f"plan {i + 1}" for i in range(len(np.asarray(plan)))]),
                    static=True)
        rec.log("world/waypoints", rr.Points3D(as_3d(waypoints), radii=3.0, colors=_WAYPOINT_COLOUR,
                                               labels=[f"wp {i + 1}" for i in range(len(waypoints))]),
                static=True)
        stride = max(1, -(-len(trajectory.t) // max_samples))
        strips, colours, names = _leg_strips(trajectory, classes, stride)
        for strip, colour, name in zip(strips, colours, names):
            rec.log(f"world/path/{name}", rr.LineStrips3D([strip], colors=[colour]), static=True)

        times = [rr.TimeColumn("t", duration=np.asarray(trajectory.t, dtype=float)[::stride])]
        attitude = np.asarray(trajectory.attitude)[::stride]
        for j, angle in enumerate(("roll", "pitch", "yaw")):
            rec.send_columns(f"attitude/{angle}", indexes=times,
                             columns=rr.Scalars.columns(scalars=attitude[:, j]))
        rec.send_columns("tracking/cross_track", indexes=times,
                         columns=rr.Scalars.columns(scalars=np.asarray(trajectory.cross_track)[::stride]))
        if waypoints.shape[1] == 3:
            rec.send_columns("tracking/vertical_track", indexes=times,
                             columns=rr.Scalars.columns(scalars=np.asarray(trajectory.vertical_track)[::stride]))
        if adaptations:
            _log_adaptations(rec, rr, adaptations)
        rec.log("summary", rr.TextDocument(summary or "pytest-wpgen case", media_type=rr.MediaType.MARKDOWN),
                static=True)
        rec.flush()
    except OSError as exc:
        raise RecordingError(f"cannot write recording {str(path)!r}: {exc}") from None
    finally:
        del rec   # the footer is written when the stream closes
    return path
