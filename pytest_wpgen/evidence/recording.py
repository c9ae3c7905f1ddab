"""Rerun recordings (``.rrd``) of simulated cases, written without a viewer.

A recording holds, in the NED world frame (x north, y east, z down, m):

* ``world/plan``: the original plan as a grey line; ``world/moves``: an arrow from each
  moved plan waypoint to its modified position, and a close view of each moved waypoint as a
  tab beside the whole path;
* ``world/waypoints``: the modified waypoints (screen-sized points), each with one label:
  ``WP3``, or its offset at a moved one (``WP4 +402 m``)
  and ``world/waypoints/switching``: their switching circles (radius R_switch, true size);
  for a ship (z = 0 throughout) waypoints, moves and the vessel are drawn a little above the
  paths (z < 0, toward the viewer), so that no path hides them;
* ``world/oracle_failed``: where the vessel was when the oracle failed (when it said so);
* ``world/path/leg_<k>``: the vessel's path on leg k (1-based, WPk -> WPk+1), coloured by
  the leg's class, and ``world/path/after`` once the last waypoint became active;
* ``world/vessel``: the vessel's pose over time, an arrow at its position pointing where the
  bow points (yaw and pitch), so that scrubbing the timeline moves the vessel along its path;
* ``legs``: the active leg, its class and its time span in seconds as states over time (one
  lane, coloured by class, each bar labelled short enough to fit: ``leg 3``), and ``events``:
  one text event per waypoint switch;
* ``attitude/{roll,pitch,yaw}`` (rad; a signal zero throughout is left out),
  ``tracking/{cross_track,vertical_track}`` (m) and, for a 3-D plan, ``depth/{depth,target}``
  (m, the active leg's target depth; plotted as −z so that down points down) on the ``t``
  timeline (s), logged as whole columns;
* when the oracle said where it failed (:mod:`~pytest_wpgen.evidence.focus`):
  ``<plot>/oracle_failed``, a vertical line at that time on every time plot, an ``ERROR``
  event, and ``<plot>/limit_{upper,lower}``, the limit it checked (e.g. ±150 m of y_e);
* ``legend``: the colour map (:mod:`pytest_wpgen.evidence.colours`) as labelled swatches;
* ``summary``: a short Markdown text of the case (:func:`case_summary`);
* ``adaptation`` (only for a run with adaptations): one text event per navigation change
  and ``adaptation/count``, the number of changes so far.

The default blueprint shows the whole run on every time plot (not a window following the
cursor), selects the leg where the oracle failed (else the first unstable or unfinished leg)
on the timeline, and looks at the path from above and south, north up and east right, as the
PNGs do, with the time panel collapsed to its bar (the selection shows on it).  The case summary
has a wide panel of its own under the path (its key lines first:
where it opens, the verdict, a missed waypoint's closest approach), beside the legend; the time
plots show no legend box over their data, their titles name each signal's colour
(:data:`~pytest_wpgen.evidence.colours.SIGNAL_COLOURS`).  Open a file with ``rerun FILE.rrd``.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .colours import (AFTER_LAST_COLOUR, FAILURE_COLOUR, LEG_CLASS_COLOURS, LIMIT_COLOUR, PLAN_COLOUR, SIGNAL_COLOURS,
                      SWITCH_COLOUR, VESSEL_COLOUR, WAYPOINT_COLOUR, class_colour)
from .focus import RecordingFocus, focus_leg, recording_focus
from ..testing.describe import NUMBERING, format_seconds, leg_rows, missed_waypoint, waypoint_offsets

__all__ = ["RecordingError", "write_recording", "case_summary", "safe_file_stem", "test_file_stem", "LEG_CLASS_COLOURS",
           "LEGEND", "focus_leg", "recording_file_name", "remove_recordings", "legend_entries", "TIME_PLOTS",
           "plot_title", "LEGEND_COLUMNS"]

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

#: The time plots of a recording: (entity origin, title).  The oracle's failure time is marked on each.
TIME_PLOTS = (("attitude", "attitude (rad)"), ("tracking", "tracking errors (m)"),
              ("depth", "depth (m, as −z: down is down)"))


def plot_title(base: str, signals: Sequence[str]) -> str:
    """A time plot's title naming its signals by colour (:data:`~pytest_wpgen.evidence.colours.SIGNAL_COLOURS`),
    since the plots show no legend box over the data: ``"tracking errors (m): y_e blue, limit grey"``."""
    if not signals:
        return base
    return f"{base}: " + ", ".join(f"{name} {SIGNAL_COLOURS[name][0]}" for name in signals)


#: The plot of each signal a :class:`~pytest_wpgen.oracles.Violation` may name.
_PLOT_OF = {"cross_track": "tracking", "vertical_track": "tracking", "roll": "attitude", "pitch": "attitude",
            "yaw": "attitude", "depth": "depth"}


def legend_entries(leg_classes: Sequence[str], *, after_last: bool, plan: bool, moved: bool, switching: bool,
                   failure: bool) -> tuple[tuple[str, tuple[int, int, int]], ...]:
    """The legend's swatches (label, colour) for what a recording draws: the classes its legs have,
    the path after the last waypoint, the plan, moves, switching circles and the oracle's failure
    only when present."""
    entries = [(k, c) for k, c in LEG_CLASS_COLOURS.items() if k in leg_classes]
    if after_last:
        entries.append(("after last WP", AFTER_LAST_COLOUR))
    if plan:
        entries.append(("plan", PLAN_COLOUR))
    entries.append(("waypoints, moves" if moved else "waypoints", WAYPOINT_COLOUR))
    if switching:
        entries.append(("switching circle", SWITCH_COLOUR))
    entries.append(("vessel", VESSEL_COLOUR))
    if failure:
        entries.append(("oracle failed", FAILURE_COLOUR))
    return tuple(entries)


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
    """The file name of ``case``'s recording: ``<stem>__wp<digest>.rrd``, named by a digest of its
    waypoints, the digest that names its file in the example database.  The same case gets the same
    name in every run, whatever it is that run (search case #17, replayed example 2, the minimal
    failing change of a case), so that a report's paths stay valid; the report says what each shows."""
    from ..testing.database import StoredExample

    waypoints = getattr(case.waypoints, "tolist", lambda: case.waypoints)()
    return f"{stem}__wp{StoredExample.new(waypoints).name[:RECORDING_DIGEST]}.rrd"


#: Hex digits of the waypoints' digest in a recording's name.
RECORDING_DIGEST = 12

# this module's names, and those of earlier versions (``case17-shrunk``, ``replay2``, ``shrunk003-failed``)
_NAME_TAIL = re.compile(rf"(wp[0-9a-f]{{{RECORDING_DIGEST}}}|(case|replay|shrunk)\d*(-shrunk)?(-failed)?)\.rrd")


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


def case_summary(title: str, case: Any, *, error: BaseException | None = None, message_lines: int = 6,
                 approach: Any = None) -> str:
    """The recording's short Markdown summary of ``case`` (a
    :class:`~pytest_wpgen.testing.case.CaseUnderTest`): verdict, the oracle's message (first lines),
    the objectives, for a missed waypoint ``approach`` (an :class:`~pytest_wpgen.oracles.Approach`:
    how close it came, the depth reached), a per-leg table and the moved waypoints with their offsets."""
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
    if approach is not None:                 # before the numbers: why it failed, above the fold
        lines += ["", f"**Missed WP{approach.waypoint}:** {approach.describe()}."]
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
    """(times, states, labels, colours) of the ``legs`` lane: one state per leg the run entered, named
    with its class and its time span in seconds ("leg 5 unstable, 2138.3–2679.8 s", shown when hovered),
    labelled short enough for a short leg's bar ("leg 5"; the class is its colour)."""
    if leg.size == 0:
        return t[:0], [], [], []
    starts = np.flatnonzero(np.r_[True, leg[1:] != leg[:-1]])
    ends = np.r_[starts[1:], leg.size] - 1
    states, labels, colours = [], [], []
    for k, last in zip(starts, ends):
        i = int(leg[k])
        span = f"{format_seconds(t[k])}–{format_seconds(t[last])} s"
        if i < 0:
            states.append(f"after WP{n_waypoints}, {span}")
            labels.append("after")
            colours.append(AFTER_LAST_COLOUR)
        else:
            states.append(f"leg {i + 1} {leg_classes[i]}, {span}")
            labels.append(f"leg {i + 1}")
            colours.append(class_colour(leg_classes[i]))
    return t[starts], states, labels, colours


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


#: Columns of the legend's grid of swatches (it sits beside the case summary).
LEGEND_COLUMNS = 2


def _legend_centres(n: int) -> list[tuple[float, float]]:
    """Centres of ``n`` swatches in rows of :data:`LEGEND_COLUMNS` (10 units apart across, 6 down)."""
    return [(10.0 * (k % LEGEND_COLUMNS), 6.0 * (k // LEGEND_COLUMNS)) for k in range(n)]


def _log_legend(rec, rr, entries) -> None:
    n = len(entries)
    rec.log("legend", rr.Boxes2D(centers=_legend_centres(n), half_sizes=[(1.5, 1.0)] * n,
                                 colors=[c for _, c in entries], labels=[label for label, _ in entries],
                                 show_labels=True), static=True)


def _log_failure_time(rec, rr, origin: str, time: float, low: float, high: float, label: str) -> None:
    """A vertical line at ``time`` (s) from ``low`` to ``high`` on the time plot ``origin``: two values
    at one time, kept apart by the min-max aggregation."""
    rec.log(f"{origin}/oracle_failed", rr.SeriesLines(names=label, colors=[FAILURE_COLOUR], widths=[2.0],
                                                       aggregation_policy="MinMax"), static=True)
    rec.send_columns(f"{origin}/oracle_failed", indexes=[rr.TimeColumn("t", duration=[time, time])],
                     columns=rr.Scalars.columns(scalars=[low, high]))


def _log_limit(rec, rr, origin: str, t_end: float, limit: float, label: str, sides: Sequence[float]) -> None:
    """The limit an oracle checked as horizontal lines over the whole run on the time plot ``origin``."""
    for side in sides:
        name = f"{origin}/limit_{'upper' if side > 0 else 'lower'}"
        rec.log(name, rr.SeriesLines(names=label, colors=[LIMIT_COLOUR], widths=[1.5]), static=True)
        rec.send_columns(name, indexes=[rr.TimeColumn("t", duration=[0.0, t_end])],
                         columns=rr.Scalars.columns(scalars=[side * limit, side * limit]))


def _waypoint_labels(n: int, offsets) -> list[str]:
    """One label per waypoint: ``"WP4 +402 m"`` at a moved one (its move), ``"WP3"`` at the others."""
    moved = {o.number: o.label() for o in offsets}
    return [moved.get(k, f"WP{k}") for k in range(1, n + 1)]


def _signal_colour(name: str) -> tuple[int, int, int]:
    return SIGNAL_COLOURS[name][1]


def _limit_drawn(violation: Any, *, attitude: bool, three_d: bool):
    """(plot origin, sides, series label) of the limit ``violation`` checked, when a drawn plot shows
    its signal; else None.  A depth limit is one line (m deep, plotted as −z), others are ±limit."""
    if violation is None or violation.limit is None or violation.signal not in _PLOT_OF:
        return None
    origin = _PLOT_OF[violation.signal]
    if (origin == "attitude" and not attitude) or (origin == "depth" and not three_d):
        return None
    if origin == "depth":
        return origin, (-1.0,), f"limit {violation.limit:g} m deep"
    return origin, (1.0, -1.0), f"limit ±{violation.limit:g} {violation.unit} ({violation.signal})"


def _plotted_signals(angles: Sequence[str], *, three_d: bool, limit_on: str | None,
                     failure: bool) -> list[tuple[str, tuple[str, ...]]]:
    """(plot origin, its signals' names in :data:`SIGNAL_COLOURS`) of each time plot drawn, in order."""
    plots = [("attitude", tuple(angles))] if angles else []
    plots.append(("tracking", ("y_e", "z_e") if three_d else ("y_e",)))
    if three_d:
        plots.append(("depth", ("depth", "target")))
    return [(origin, signals + (("limit",) if origin == limit_on else ()) + (("oracle failed",) if failure else ()))
            for origin, signals in plots]


def _blueprint(rrb, rre, *, t_end: float, focus: tuple[float, float] | None, three_d: bool, adaptations: bool,
               eye: tuple[np.ndarray, np.ndarray], legend_size: int,
               plotted: Sequence[tuple[str, Sequence[str]]] = (), zooms: Sequence[tuple[str, np.ndarray, float]] = ()):
    """The default layout: left the path (and a zoom tab per moved waypoint) above the case summary (its
    own wide panel, the key lines first) beside the legend; right the legs lane and the time plots
    ``plotted`` ((origin, the signals it draws), in order), each titled with its signals' colours and
    without a legend box over its data."""
    start, end = rrb.TimeRangeBoundary.absolute(seconds=0.0), rrb.TimeRangeBoundary.absolute(seconds=t_end)
    whole_run = rrb.VisibleTimeRange("t", start=start, end=end)
    axis = rrb.TimeAxis(view_range=rrb.TimeRange(start=start, end=end))

    def plot(origin: str, signals: Sequence[str]):
        return rrb.TimeSeriesView(origin=origin, name=plot_title(titles[origin], signals), time_ranges=whole_run,
                                  axis_x=axis, plot_legend=rrb.PlotLegend(visible=False))

    titles = dict(TIME_PLOTS)
    plots = [rrb.StateTimelineView(origin="legs", name="legs (colour: class)", time_ranges=whole_run, time_view=axis)]
    plots += [plot(origin, signals) for origin, signals in plotted]
    tabs = [rrb.TextDocumentView(origin="summary", name="case"),
            rrb.TextLogView(origin="events", name="waypoint switches")]
    if adaptations:
        tabs.append(rrb.TextLogView(origin="adaptation", name="adaptations"))
    position, target = eye

    def top_view(name: str, eye_at: np.ndarray, look_at: np.ndarray):
        return rrb.Spatial3DView(origin="world", name=name,
                                 eye_controls=rrb.EyeControls3D(position=eye_at.tolist(), look_target=look_at.tolist(),
                                                                eye_up=[0.0, 0.0, -1.0]))

    views = [top_view("path (NED, north up)", position, target)]
    # one close view per moved waypoint, from above and south as the whole path: its move at any scale
    views += [top_view(f"zoom {label}", centre + np.array([-0.45 * size, 0.0, -0.95 * size]), centre)
              for label, centre, size in zooms]
    rows = -(-legend_size // LEGEND_COLUMNS)
    legend = rrb.Spatial2DView(origin="legend", name="legend", visual_bounds=rrb.VisualBounds2D(
        x_range=[-5.0, 10.0 * LEGEND_COLUMNS - 5.0], y_range=[-3.0, 6.0 * rows - 1.0]))
    left = rrb.Vertical(
        rrb.Tabs(*views, active_tab=0) if len(views) > 1 else views[0],
        rrb.Horizontal(rrb.Tabs(*tabs, active_tab=0), legend, column_shares=[3, 1]),
        row_shares=[3, 2],
    )
    selection = None
    if focus is not None:
        selection = rre.AbsoluteTimeRange(min=rre.TimeInt(seconds=focus[0]), max=rre.TimeInt(seconds=focus[1]))
    return rrb.Blueprint(
        rrb.Horizontal(left, rrb.Vertical(*plots, row_shares=[1, *([2] * (len(plots) - 1))]), column_shares=[3, 2]),
        rrb.TimePanel(timeline="t", play_state="paused", time_selection=selection, state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
    )


def write_recording(path: str | Path, trajectory, *, plan=None, leg_classes: Sequence[str] | None = None,
                    summary: str = "", application_id: str = "pytest_wpgen",
                    recording_id: str | None = None, max_samples: int = 6000,
                    r_switch: float | None = None, where: Any = None) -> Path:
    """Write ``trajectory`` (a :class:`~pytest_wpgen.vessels.Trajectory`) as a Rerun ``.rrd``.

    ``plan`` is the original waypoint set (drawn as a line, with labelled arrows to the moved
    waypoints and a close view of each), ``leg_classes`` the sub-path classes (one per leg) used
    to colour the path and the ``legs`` lane, ``summary`` Markdown text (see :func:`case_summary`;
    where the recording opens is added to it), ``r_switch`` the switching radius (m) drawn
    around each waypoint, ``where`` the oracle's :class:`~pytest_wpgen.oracles.Violation` (or
    None): the recording opens on its leg, marks its time on every time plot and draws its
    limit (:mod:`~pytest_wpgen.evidence.focus`).  Signals are decimated to at most
    ``max_samples`` samples (every k-th sample, no averaging) to keep files small (about 1 MB for
    a Mariner run); a signal that is zero throughout (the Mariner's roll and pitch) is not
    plotted.  Returns the path written.  Raises :class:`RecordingError` naming the path when it
    cannot be written.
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
    cross_track = np.asarray(trajectory.cross_track, dtype=float)[::stride]
    vertical_track = np.asarray(trajectory.vertical_track, dtype=float)[::stride] if three_d else None
    t_end = float(t[-1]) if t.size else 0.0
    # the oracle's time is looked up on the full run: decimation must not move it off its sample
    focus = recording_focus(np.asarray(trajectory.t, dtype=float), np.asarray(trajectory.leg), classes, where)

    everything = np.vstack([waypoints, position] + ([plan_points] if plan_points is not None else []))
    low, high = everything.min(axis=0), everything.max(axis=0)
    centre, extent = (low + high) / 2.0, float(max(np.max(high - low), 1.0))
    marker = extent / 15.0                                   # the vessel arrow's length (m)
    eye = (centre + np.array([-0.45 * extent, 0.0, -0.95 * extent]), centre)   # above and south: north up
    lift = np.array([0.0, 0.0, 0.0 if three_d else -0.002 * extent])        # a 2-D plan's marks above its paths

    moved = [] if plan_points is None else [i for i in range(len(plan_points))
                                            if not np.array_equal(plan_points[i], waypoints[i])]
    offsets = waypoint_offsets(plan, trajectory.waypoints) if plan is not None else ()
    zooms = [(o.label(), (plan_points[o.number - 1] + waypoints[o.number - 1]) / 2.0,
              4.0 * max(o.distance, 2.0 * (r_switch or 0.0), 1.0)) for o in offsets]
    angles = [(j, name) for j, name in enumerate(("roll", "pitch", "yaw")) if np.any(attitude[:, j] != 0.0)]
    drawn = [c for i, c in enumerate(classes) if np.any(leg == i)]
    entries = legend_entries(drawn, after_last=bool(np.any(leg < 0)), plan=plan_points is not None,
                             moved=bool(moved), switching=r_switch is not None, failure=focus.time is not None)
    violation = focus.violation if focus.violation is not None else where
    limit = _limit_drawn(violation, attitude=bool(angles), three_d=three_d)
    plotted = _plotted_signals([name for _, name in angles], three_d=three_d,
                               limit_on=None if limit is None else limit[0], failure=focus.time is not None)
    blueprint = _blueprint(rrb, rre, t_end=t_end, focus=focus.span, three_d=three_d,
                           adaptations=bool(getattr(trajectory, "adaptations", ())), eye=eye,
                           legend_size=len(entries), plotted=plotted, zooms=zooms)

    rec = rr.RecordingStream(application_id, recording_id=recording_id or path.stem)
    try:
        rec.save(str(path), default_blueprint=blueprint)
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
        if plan_points is not None:
            rec.log("world/plan", rr.LineStrips3D([plan_points], colors=[PLAN_COLOUR], labels=["plan"],
                                                  radii=rr.components.Radius.ui_points(1.0)), static=True)
            if moved:
                rec.log("world/moves", rr.Arrows3D(origins=plan_points[moved] + lift,
                                                   vectors=waypoints[moved] - plan_points[moved],
                                                   colors=[WAYPOINT_COLOUR] * len(moved),
                                                   radii=rr.components.Radius.ui_points(3.0)), static=True)
        rec.log("world/waypoints", rr.Points3D(waypoints + lift,
                                               radii=rr.components.Radius.ui_points(_WAYPOINT_UI_RADIUS),
                                               colors=WAYPOINT_COLOUR,
                                               labels=_waypoint_labels(len(waypoints), offsets)), static=True)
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
                         columns=rr.Arrows3D.columns(origins=position - heading / 2 + 2 * lift, vectors=heading))
        states_t, states, state_labels, state_colours = _leg_states(t, leg, classes, len(waypoints))
        rec.log("legs", rr.StateConfiguration(values=states, labels=state_labels, colors=state_colours), static=True)
        rec.send_columns("legs", indexes=[rr.TimeColumn("t", duration=states_t)],
                         columns=rr.StateChange.columns(state=states))
        switch_t = np.asarray(trajectory.switch_times, dtype=float)
        event_t, texts, levels = [], [], []
        for k, s in enumerate(switch_t):
            event_t.append(float(s))
            texts.append(f"t = {s:.1f} s: reached WP{k + 2}"
                         + (f"; leg {k + 2} (WP{k + 2}→WP{k + 3}, {classes[k + 1]}) begins" if k + 1 < n_legs else ""))
            levels.append("INFO")
        if focus.time is not None:
            event_t.append(focus.time)
            texts.append(f"t = {focus.time:.1f} s: the oracle failed here ({focus.violation.describe()})")
            levels.append("ERROR")
        if event_t:
            order = np.argsort(event_t, kind="stable")
            rec.send_columns("events", indexes=[rr.TimeColumn("t", duration=np.asarray(event_t)[order])],
                             columns=rr.TextLog.columns(text=[texts[i] for i in order],
                                                        level=[levels[i] for i in order]))

        plotted: dict[str, list[np.ndarray]] = {"attitude": [], "tracking": [], "depth": []}
        for j, angle in angles:
            rec.log(f"attitude/{angle}", rr.SeriesLines(names=f"{angle} (rad)", colors=[_signal_colour(angle)]),
                    static=True)
            rec.send_columns(f"attitude/{angle}", indexes=times, columns=rr.Scalars.columns(scalars=attitude[:, j]))
            plotted["attitude"].append(attitude[:, j])
        rec.log("tracking/cross_track", rr.SeriesLines(names="cross-track y_e (m)", colors=[_signal_colour("y_e")]),
                static=True)
        rec.send_columns("tracking/cross_track", indexes=times, columns=rr.Scalars.columns(scalars=cross_track))
        plotted["tracking"].append(cross_track)
        if three_d:
            rec.log("tracking/vertical_track", rr.SeriesLines(names="vertical-track z_e (m)",
                                                              colors=[_signal_colour("z_e")]), static=True)
            rec.send_columns("tracking/vertical_track", indexes=times,
                             columns=rr.Scalars.columns(scalars=vertical_track))
            plotted["tracking"].append(vertical_track)
            target = np.where(leg >= 0, waypoints[np.clip(leg + 1, 0, n_legs), 2], waypoints[-1, 2])
            # plotted as -z: Rerun's plots cannot point an axis down, and down must look down
            rec.log("depth/depth", rr.SeriesLines(names="depth z (m), as −z", colors=[_signal_colour("depth")]),
                    static=True)
            rec.send_columns("depth/depth", indexes=times, columns=rr.Scalars.columns(scalars=-position[:, 2]))
            rec.log("depth/target", rr.SeriesLines(names="target depth of the active leg (m), as −z",
                                                   colors=[_signal_colour("target")]), static=True)
            rec.send_columns("depth/target", indexes=times, columns=rr.Scalars.columns(scalars=-target))
            plotted["depth"] += [-position[:, 2], -target]
        if limit is not None:
            origin, sides, label = limit
            _log_limit(rec, rr, origin, t_end, violation.limit, label, sides)
            plotted[origin].append(np.array([side * violation.limit for side in sides]))
        if focus.time is not None:
            label = f"oracle failed, t = {focus.time:.1f} s"
            for origin, values in plotted.items():
                if values:
                    stacked = np.concatenate(values)
                    _log_failure_time(rec, rr, origin, focus.time, float(stacked.min()), float(stacked.max()), label)
            k = min(int(np.searchsorted(trajectory.t, focus.time)), len(trajectory.t) - 1)
            rec.log("world/oracle_failed", rr.Points3D([np.asarray(trajectory.position, dtype=float)[k] + 3 * lift],
                                                       colors=[FAILURE_COLOUR],
                                                       radii=rr.components.Radius.ui_points(8.0),
                                                       labels=[label], show_labels=True), static=True)
        adaptations = tuple(getattr(trajectory, "adaptations", ()) or ())
        if adaptations:
            _log_adaptations(rec, rr, adaptations)
        _log_legend(rec, rr, entries)
        rec.log("summary", rr.TextDocument(_with_focus(summary or "pytest-wpgen case", focus),
                                           media_type=rr.MediaType.MARKDOWN), static=True)
        rec.flush()
    except OSError as exc:
        raise RecordingError(f"cannot write recording {str(path)!r}: {exc}") from None
    finally:
        del rec   # the footer is written when the stream closes
    return path


def _with_focus(summary: str, focus: RecordingFocus) -> str:
    """``summary`` with where the recording opens (and why an oracle's violation was set aside) after its title."""
    lines = [f"**Opens on {focus.describe()}.**" if focus.leg is not None or focus.time is not None else ""]
    if focus.note:
        lines.append(f"_Note: {focus.note}._")
    added = "\n\n".join(line for line in lines if line)
    if not added:
        return summary
    head, sep, rest = summary.partition("\n\n")
    return f"{head}\n\n{added}\n\n{rest}" if sep else f"{summary}\n\n{added}"
