"""Rerun recordings (``.rrd``) of simulated cases, written without a viewer.

A recording holds, in the NED world frame (x north, y east, z down, m):

* ``world/plan``: the original plan as a grey line; ``world/moves``: an arrow from each
  moved plan waypoint to its modified position;
* ``world/waypoints``: the modified waypoints (``WP1`` ... ``WPN``, screen-sized points)
  and ``world/waypoints/switching``: their switching circles (radius R_switch, true size);
* ``world/path/leg_<k>``: the vessel's path on leg k (1-based, WPk -> WPk+1), coloured by
  the leg's class, and ``world/path/after`` once the last waypoint became active;
* ``world/vessel``: the vessel's pose over time, an arrow at its position pointing where the
  bow points (yaw and pitch), so that scrubbing the timeline moves the vessel along its path;
* ``legs``: the active leg, its class and its time span in seconds as states over time (one
  lane, coloured by class), and ``events``: one text event per waypoint switch;
* ``attitude/{roll,pitch,yaw}`` (rad), ``tracking/{cross_track,vertical_track}`` (m) and,
  for a 3-D plan, ``depth/{depth,target}`` (m, the active leg's target depth) on the ``t``
  timeline (s), logged as whole columns;
* ``legend``: the colour map (:mod:`pytest_wpgen.evidence.colours`) as labelled swatches;
* ``summary``: a short Markdown text of the case (:func:`case_summary`);
* ``adaptation`` (only for a run with adaptations): one text event per navigation change
  and ``adaptation/count``, the number of changes so far.

The default blueprint shows the whole run on every time plot (not a window following the
cursor), selects the first unstable or unfinished leg on the timeline, and looks at the
path from above and south, north up and east right, as the PNGs do.  Open a file with
``rerun FILE.rrd``.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .colours import (AFTER_LAST_COLOUR, LEG_CLASS_COLOURS, PLAN_COLOUR, SWITCH_COLOUR, VESSEL_COLOUR,
                      WAYPOINT_COLOUR, class_colour)
from ..testing.describe import NUMBERING, format_seconds, leg_rows, missed_waypoint, waypoint_offsets

__all__ = ["RecordingError", "write_recording", "case_summary", "safe_file_stem", "test_file_stem", "LEG_CLASS_COLOURS",
           "LEGEND", "focus_leg", "recording_file_name", "remove_recordings"]

#: The legend's swatches: (label, colour), in the order shown.
LEGEND = (
    *LEG_CLASS_COLOURS.items(),
    ("after last WP", AFTER_LAST_COLOUR),
    ("plan", PLAN_COLOUR),
    ("waypoints, moves", WAYPOINT_COLOUR),
    ("switching circle", SWITCH_COLOUR),
    ("vessel", VESSEL_COLOUR),
)
_WAYPOINT_UI_RADIUS = 5.0          # screen points: visible at ship and AUV scale alike
_CIRCLE_SEGMENTS = 48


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


#: Characters of a test id kept readable in its file names (the digest that follows tells ids apart).
STEM_LENGTH = 60


def test_file_stem(test_id: str) -> str:
    """The file stem of one test's files (recordings, example folder): readable, and keyed by a
    digest of the full test id, so that ids that sanitise alike (``a b``, ``a_b``, ``a/b``,
    ``a/b/test_x.py`` and ``a_b/test_x.py``, ``..``) never share a name.  The same for the same
    test in every run, so that a report's paths stay valid."""
    digest = hashlib.sha256(test_id.encode("utf-8", "surrogatepass")).hexdigest()[:10]
    readable = safe_file_stem(test_id, 10**6)[:STEM_LENGTH].rstrip("._-") or "test"
    return f"{readable}-{digest}"


test_file_stem.__test__ = False            # not a test, despite its name


def recording_file_name(stem: str, case: Any) -> str:
    """The file name of ``case``'s recording, with the case number the report uses:
    ``<stem>__case17.rrd`` (search case #17), ``<stem>__replay2.rrd`` (replayed example 2),
    ``<stem>__case17-shrunk.rrd`` (the minimal failing change of search case #17)."""
    if case.shrunk_from is not None:
        return recording_file_name(stem, case.shrunk_from)[: -len(".rrd")] + "-shrunk.rrd"
    if case.replayed:
        return f"{stem}__replay{case.replay_number if case.replay_number is not None else ''}.rrd"
    return f"{stem}__case{case.index if case.index is not None else ''}.rrd"


# this module's names, and those of earlier versions (``shrunk003-failed``)
_NAME_TAIL = re.compile(r"(case|replay|shrunk)\d*(-shrunk)?(-failed)?\.rrd")


def remove_recordings(folder: str | Path, stem: str) -> list[Path]:
    """Delete the recordings of the test with file stem ``stem`` in ``folder`` (a previous run's);
    files of other tests, even with a longer stem sharing this prefix, are kept.  Returns the
    files removed."""
    removed = []
    for path in Path(folder).glob(f"{stem}__*.rrd"):          # a safe_file_stem has no glob characters
        if _NAME_TAIL.fullmatch(path.name[len(stem) + 2:]):
            path.unlink(missing_ok=True)
            removed.append(path)
    return removed


def focus_leg(leg_classes: Sequence[str]) -> int | None:
    """Index (0-based) of the leg a tester looks at first: the first unstable leg, else the
    first missing one (the leg the vessel was on when it stopped); None if all are stable."""
    for wanted in ("unstable", "missing"):
        if wanted in leg_classes:
            return list(leg_classes).index(wanted)
    return None


def case_summary(title: str, case: Any, *, error: BaseException | None = None, message_lines: int = 6) -> str:
    """The recording's short Markdown summary of ``case`` (a
    :class:`~pytest_wpgen.testing.case.CaseUnderTest`): verdict, the oracle's message (first lines),
    the objectives, a per-leg table and the moved waypoints with their offsets."""
    lines = [f"### {title}", ""]
    if error is None:
        lines.append("**Verdict: passed**")
    else:
        message = str(error).strip().splitlines() or [""]
        shown = [m for m in message[:message_lines]]
        lines += [f"**Verdict: failed** — `{type(error).__name__}`", "", "```", *shown]
        if len(message) > message_lines:
            lines.append(f"... ({len(message) - message_lines} more lines in the pytest report)")
        lines.append("```")
    missed = missed_waypoint(case.leg_classes)
    lines += ["", f"fit_distWPs = {case.dist:.1f} m, fit_unstable = {case.unstable:.4g}"
              + (f" (missed WP {missed}: it only counts an unfinished leg)" if missed else ""), ""]
    lines += ["| leg | class | samples | time (s) | length (m) |", "|---|---|---|---|---|"]
    for row in leg_rows(case.trajectory, case.leg_classes):
        lines.append(f"| {row.number} (WP{row.number}→WP{row.number + 1}) | {row.leg_class} | {row.samples} | "
                     f"{row.times()} | {row.length:.0f} |")
    offsets = waypoint_offsets(case.plan, case.waypoints)
    lines += ["", "**Moved waypoints:**" if offsets else "**No waypoint moved** (the plan itself)."]
    lines += [f"- {o.describe()}" for o in offsets]
    lines += ["", f"_{NUMBERING}._"]
    return "\n".join(lines)


# ---- geometry --------------------------------------------------------------------------
def _as_3d(points) -> np.ndarray:
    points = np.asarray(points, dtype=float)
    if points.shape[1] == 2:
        points = np.column_stack((points, np.zeros(len(points))))
    return points


def _circle(centre: np.ndarray, radius: float) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, _CIRCLE_SEGMENTS + 1)
    return np.column_stack((centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a),
                            np.full(a.size, centre[2])))


def _heading_vectors(attitude: np.ndarray) -> np.ndarray:
    """(K, 3) unit vectors of the body x axis in NED from pitch and yaw (rad): the way the bow points."""
    theta, psi = attitude[:, 1], attitude[:, 2]
    return np.column_stack((np.cos(theta) * np.cos(psi), np.cos(theta) * np.sin(psi), -np.sin(theta)))


def _leg_strips(position: np.ndarray, leg: np.ndarray, leg_classes: Sequence[str]):
    """(entity name, strip, colour, label) per leg with samples, joined to the next sample."""
    out = []
    for i, cls in enumerate(leg_classes):
        idx = np.flatnonzero(leg == i)
        if idx.size == 0:
            continue
        stop = min(idx[-1] + 2, len(position))
        label = None if cls == "stable" else f"leg {i + 1} {cls}"
        out.append((f"leg_{i + 1}", position[idx[0]:stop], class_colour(cls), label))
    after = np.flatnonzero(leg < 0)
    if after.size:
        out.append(("after", position[after[0]:], AFTER_LAST_COLOUR, None))
    return out


def _leg_states(t: np.ndarray, leg: np.ndarray, leg_classes: Sequence[str], n_waypoints: int):
    """(times, states, colours) of the ``legs`` lane: one state per leg the run entered, named
    with its class and its time span in seconds ("leg 5 unstable, 2138.3–2679.8 s")."""
    if leg.size == 0:
        return t[:0], [], []
    starts = np.flatnonzero(np.r_[True, leg[1:] != leg[:-1]])
    ends = np.r_[starts[1:], leg.size] - 1
    states, colours = [], []
    for k, last in zip(starts, ends):
        i = int(leg[k])
        span = f"{format_seconds(t[k])}–{format_seconds(t[last])} s"
        if i < 0:
            states.append(f"after WP{n_waypoints}, {span}")
            colours.append(AFTER_LAST_COLOUR)
        else:
            states.append(f"leg {i + 1} {leg_classes[i]}, {span}")
            colours.append(class_colour(leg_classes[i]))
    return t[starts], states, colours


# ---- writing -----------------------------------------------------------------------------
def _log_adaptations(rec, rr, adaptations) -> None:
    """The ``adaptation`` entity: one text event per navigation change, and a count series."""
    times = np.array([float(a.time) for a in adaptations])
    texts = [a.describe() if hasattr(a, "describe") else f"t = {a.time} s: navigation changed" for a in adaptations]
    rec.send_columns("adaptation", indexes=[rr.TimeColumn("t", duration=times)],
                     columns=rr.TextLog.columns(text=texts, level=["INFO"] * len(texts)))
    count_times = np.concatenate(([0.0], times))
    rec.send_columns("adaptation/count", indexes=[rr.TimeColumn("t", duration=count_times)],
                     columns=rr.Scalars.columns(scalars=np.arange(len(count_times), dtype=np.float64)))


def _log_legend(rec, rr) -> None:
    n = len(LEGEND)
    rec.log("legend", rr.Boxes2D(centers=[(10.0 * k, 0.0) for k in range(n)], half_sizes=[(1.5, 1.0)] * n,
                                 colors=[c for _, c in LEGEND], labels=[label for label, _ in LEGEND],
                                 show_labels=True), static=True)


def _blueprint(rrb, rre, *, t_end: float, focus: tuple[float, float] | None, three_d: bool, adaptations: bool,
               eye: tuple[np.ndarray, np.ndarray]):
    start, end = rrb.TimeRangeBoundary.absolute(seconds=0.0), rrb.TimeRangeBoundary.absolute(seconds=t_end)
    whole_run = rrb.VisibleTimeRange("t", start=start, end=end)
    axis = rrb.TimeAxis(view_range=rrb.TimeRange(start=start, end=end))

    def plot(origin: str, name: str):
        return rrb.TimeSeriesView(origin=origin, name=name, time_ranges=whole_run, axis_x=axis,
                                  plot_legend=rrb.PlotLegend(visible=True))

    plots = [rrb.StateTimelineView(origin="legs", name="legs (class)", time_ranges=whole_run, time_view=axis),
             plot("attitude", "attitude (rad)"), plot("tracking", "tracking errors (m)")]
    if three_d:
        plots.append(plot("depth", "depth (m, down)"))
    tabs = [rrb.TextDocumentView(origin="summary", name="case"),
            rrb.TextLogView(origin="events", name="waypoint switches")]
    if adaptations:
        tabs.append(rrb.TextLogView(origin="adaptation", name="adaptations"))
    position, target = eye
    left = rrb.Vertical(
        rrb.Spatial3DView(origin="world", name="path (NED, north up)",
                          eye_controls=rrb.EyeControls3D(position=position.tolist(), look_target=target.tolist(),
                                                         eye_up=[0.0, 0.0, -1.0])),
        rrb.Spatial2DView(origin="legend", name="legend",
                          visual_bounds=rrb.VisualBounds2D(x_range=[-5.0, 10.0 * len(LEGEND) - 5.0], y_range=[-3.0, 3.0])),
        row_shares=[4, 1],
    )
    selection = None
    if focus is not None:
        selection = rre.AbsoluteTimeRange(min=rre.TimeInt(seconds=focus[0]), max=rre.TimeInt(seconds=focus[1]))
    return rrb.Blueprint(
        rrb.Horizontal(left, rrb.Vertical(*plots, rrb.Tabs(*tabs), row_shares=[1.5, 2, 2, *([2] if three_d else []), 3]),
                       column_shares=[3, 2]),
        rrb.TimePanel(timeline="t", play_state="paused", time_selection=selection),
        rrb.SelectionPanel(state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
    )


def write_recording(path: str | Path, trajectory, *, plan=None, leg_classes: Sequence[str] | None = None,
                    summary: str = "", application_id: str = "pytest_wpgen",
                    recording_id: str | None = None, max_samples: int = 6000,
                    r_switch: float | None = None) -> Path:
    """Write ``trajectory`` (a :class:`~pytest_wpgen.vessels.Trajectory`) as a Rerun ``.rrd``.

    ``plan`` is the original waypoint set (drawn as a line, with arrows to the moved
    waypoints), ``leg_classes`` the sub-path classes (one per leg) used to colour the
    path and the ``legs`` lane, ``summary`` Markdown text (see :func:`case_summary`),
    ``r_switch`` the switching radius (m) drawn around each waypoint.  Signals are
    decimated to at most ``max_samples`` samples (every k-th sample, no averaging) to keep
    files small (about 1 MB for a Mariner run).  Returns the path written.  Raises
    :class:`RecordingError` naming the path when it cannot be written.
    """
    import rerun as rr
    import rerun.blueprint as rrb
    import rerun.encodings as rre

    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "ab"):
            pass
    except OSError as exc:
        raise RecordingError(f"cannot write recording {str(path)!r}: {exc.strerror or exc}") from None

    waypoints = _as_3d(trajectory.waypoints.array)
    three_d = np.asarray(trajectory.waypoints.array).shape[1] == 3
    n_legs = waypoints.shape[0] - 1
    classes = tuple(leg_classes) if leg_classes is not None else ("stable",) * n_legs
    if len(classes) != n_legs:
        raise ValueError(f"leg_classes has {len(classes)} entries for a plan of {n_legs} legs")
    plan_points = None if plan is None else _as_3d(getattr(plan, "array", plan))

    stride = max(1, -(-len(trajectory.t) // max_samples))
    t = np.asarray(trajectory.t, dtype=float)[::stride]
    position = np.asarray(trajectory.position, dtype=float)[::stride]
    attitude = np.asarray(trajectory.attitude, dtype=float)[::stride]
    leg = np.asarray(trajectory.leg)[::stride]
    t_end = float(t[-1]) if t.size else 0.0

    everything = np.vstack([waypoints, position] + ([plan_points] if plan_points is not None else []))
    low, high = everything.min(axis=0), everything.max(axis=0)
    centre, extent = (low + high) / 2.0, float(max(np.max(high - low), 1.0))
    marker = extent / 15.0                                   # the vessel arrow's length (m)
    eye = (centre + np.array([-0.45 * extent, 0.0, -0.95 * extent]), centre)   # above and south: north up

    focus_index = focus_leg(classes)
    focus = None
    if focus_index is not None and np.any(leg == focus_index):
        on_leg = t[leg == focus_index]
        focus = (float(on_leg[0]), float(on_leg[-1]))
    blueprint = _blueprint(rrb, rre, t_end=t_end, focus=focus, three_d=three_d,
                           adaptations=bool(getattr(trajectory, "adaptations", ())), eye=eye)

    rec = rr.RecordingStream(application_id, recording_id=recording_id or path.stem)
    try:
        rec.save(str(path), default_blueprint=blueprint)
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
        if plan_points is not None:
            rec.log("world/plan", rr.LineStrips3D([plan_points], colors=[PLAN_COLOUR], labels=["plan"],
                                                  radii=rr.components.Radius.ui_points(1.0)), static=True)
            moved = [i for i in range(len(plan_points)) if not np.array_equal(plan_points[i], waypoints[i])]
            if moved:
                rec.log("world/moves", rr.Arrows3D(origins=plan_points[moved],
                                                   vectors=waypoints[moved] - plan_points[moved],
                                                   colors=[WAYPOINT_COLOUR] * len(moved),
                                                   radii=rr.components.Radius.ui_points(1.5)), static=True)
        rec.log("world/waypoints", rr.Points3D(waypoints, radii=rr.components.Radius.ui_points(_WAYPOINT_UI_RADIUS),
                                               colors=WAYPOINT_COLOUR,
                                               labels=[f"WP{i + 1}" for i in range(len(waypoints))]), static=True)
        if r_switch is not None:
            rec.log("world/waypoints/switching", rr.LineStrips3D([_circle(w, r_switch) for w in waypoints[1:]],
                                                                 colors=[SWITCH_COLOUR]), static=True)
        for name, strip, colour, label in _leg_strips(position, leg, classes):
            rec.log(f"world/path/{name}", rr.LineStrips3D([strip], colors=[colour],
                                                          labels=None if label is None else [label]), static=True)
        times = [rr.TimeColumn("t", duration=t)]
        heading = marker * _heading_vectors(attitude)
        rec.log("world/vessel", rr.Arrows3D.from_fields(colors=[VESSEL_COLOUR], radii=[marker / 10]), static=True)
        rec.send_columns("world/vessel", indexes=times,
                         columns=rr.Arrows3D.columns(origins=position - heading / 2, vectors=heading))
        states_t, states, state_colours = _leg_states(t, leg, classes, len(waypoints))
        rec.log("legs", rr.StateConfiguration(values=states, colors=state_colours), static=True)
        rec.send_columns("legs", indexes=[rr.TimeColumn("t", duration=states_t)],
                         columns=rr.StateChange.columns(state=states))
        switch_t = np.asarray(trajectory.switch_times, dtype=float)
        if switch_t.size:
            texts = [f"t = {s:.1f} s: reached WP{k + 2}"
                     + (f"; leg {k + 2} (WP{k + 2}→WP{k + 3}, {classes[k + 1]}) begins" if k + 1 < n_legs else "")
                     for k, s in enumerate(switch_t)]
            rec.send_columns("events", indexes=[rr.TimeColumn("t", duration=switch_t)],
                             columns=rr.TextLog.columns(text=texts, level=["INFO"] * len(texts)))

        for j, angle in enumerate(("roll", "pitch", "yaw")):
            rec.log(f"attitude/{angle}", rr.SeriesLines(names=f"{angle} (rad)"), static=True)
            rec.send_columns(f"attitude/{angle}", indexes=times, columns=rr.Scalars.columns(scalars=attitude[:, j]))
        rec.log("tracking/cross_track", rr.SeriesLines(names="cross-track y_e (m)"), static=True)
        rec.send_columns("tracking/cross_track", indexes=times,
                         columns=rr.Scalars.columns(scalars=np.asarray(trajectory.cross_track)[::stride]))
        if three_d:
            rec.log("tracking/vertical_track", rr.SeriesLines(names="vertical-track z_e (m)"), static=True)
            rec.send_columns("tracking/vertical_track", indexes=times,
                             columns=rr.Scalars.columns(scalars=np.asarray(trajectory.vertical_track)[::stride]))
            target = np.where(leg >= 0, waypoints[np.clip(leg + 1, 0, n_legs), 2], waypoints[-1, 2])
            rec.log("depth/depth", rr.SeriesLines(names="depth z (m)", colors=[VESSEL_COLOUR]), static=True)
            rec.send_columns("depth/depth", indexes=times, columns=rr.Scalars.columns(scalars=position[:, 2]))
            rec.log("depth/target", rr.SeriesLines(names="target depth of the active leg (m)",
                                                   colors=[WAYPOINT_COLOUR]), static=True)
            rec.send_columns("depth/target", indexes=times, columns=rr.Scalars.columns(scalars=target))
        adaptations = tuple(getattr(trajectory, "adaptations", ()) or ())
        if adaptations:
            _log_adaptations(rec, rr, adaptations)
        _log_legend(rec, rr)
        rec.log("summary", rr.TextDocument(summary or "pytest-wpgen case", media_type=rr.MediaType.MARKDOWN),
                static=True)
        rec.flush()
    except OSError as exc:
        raise RecordingError(f"cannot write recording {str(path)!r}: {exc}") from None
    finally:
        del rec   # the footer is written when the stream closes
    return path
