"""PNG pictures of a simulated run and of a search result (matplotlib, Agg backend).

Plan views are North-East with East to the right and North up (x north, y east
in NED), metres; depth panels show z (m, down) against time (s).  Paths are solid
lines coloured by each leg's class (:mod:`pytest_wpgen.evidence.colours`, the colours of the
recordings); waypoint sets are dashed.  Moves are visible at any scale: a move large enough to
see on the plan view is labelled there (``WP4 +402 m``), and the search picture has a close view
of each moved waypoint below (:func:`draw_waypoint_zoom`, every move labelled).  A missed waypoint
is explained: the closest approach marked (an X, a dotted line to the waypoint), its switching
circle (R_switch) drawn, the distance, the depth reached, the target and the rating in the legend
(:func:`approach_note`).  Legends sit below their panels, off the data.  Used by the ``wpgen``
command and the campaign's pictures; importable on its own.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .colours import AFTER_LAST_COLOUR, FRONT_COLOUR, LEG_CLASS_COLOURS, SWITCH_COLOUR, WAYPOINT_COLOUR, hex_colour
from ..testing.describe import case_label, missed_waypoint, waypoint_offsets

__all__ = ["plot_simulation", "simulation_figure", "plot_search", "search_figure", "front_sample", "front_selection",
           "draw_legs", "draw_depth", "draw_objective_space", "class_legend_handles", "limit_to_waypoints",
           "search_findings", "approach_note", "zoomed_waypoints", "draw_waypoint_zoom", "DrawnCase"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: str | os.PathLike) -> Path:
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    _pyplot().close(fig)
    return out


def _leg_slices(leg: np.ndarray, n_legs: int):
    """(leg index or -1, index slice) per leg with samples, each joined to the next sample."""
    out = []
    for i in [*range(n_legs), -1]:
        idx = np.flatnonzero(leg == i)
        if idx.size:
            out.append((i, slice(idx[0], min(idx[-1] + 2, leg.size))))
    return out


def _leg_colour(i: int, classes: Sequence[str]) -> str:
    return hex_colour(AFTER_LAST_COLOUR if i < 0 else LEG_CLASS_COLOURS[classes[i]])


def draw_legs(ax, trajectory: Any, classes: Sequence[str], *, lw: float = 1.5, alpha: float = 1.0) -> None:
    """The path on North-East axes, each leg a solid line in its class colour."""
    pos = np.asarray(trajectory.position)
    leg = np.asarray(trajectory.leg)
    for i, rows in _leg_slices(leg, len(classes)):
        ax.plot(pos[rows, 1], pos[rows, 0], "-", color=_leg_colour(i, classes), lw=lw, alpha=alpha)


def draw_depth(ax, trajectory: Any, classes: Sequence[str], *, lw: float = 1.2, alpha: float = 1.0,
               target: bool = True) -> None:
    """Depth z (m, down) against time, coloured by leg class; with the active leg's target depth."""
    t = np.asarray(trajectory.t)
    z = np.asarray(trajectory.position)[:, 2]
    leg = np.asarray(trajectory.leg)
    for i, rows in _leg_slices(leg, len(classes)):
        ax.plot(t[rows], z[rows], "-", color=_leg_colour(i, classes), lw=lw, alpha=alpha)
    if target:
        wp = np.asarray(trajectory.waypoints.array)
        goal = np.where(leg >= 0, wp[np.clip(leg + 1, 0, len(wp) - 1), 2], wp[-1, 2])
        ax.plot(t, goal, "--", color=hex_colour(WAYPOINT_COLOUR), lw=0.9, alpha=alpha, drawstyle="steps-post")


def class_legend_handles(plt, classes: Sequence[str] | None = None, after_last: bool = True) -> list:
    """Legend entries of the leg-class colours (solid: the path); only ``classes`` when given, and the
    path after the last waypoint only when ``after_last``."""
    shown = [k for k in LEG_CLASS_COLOURS if classes is None or k in classes]
    handles = [plt.Line2D([], [], color=hex_colour(LEG_CLASS_COLOURS[k]), lw=2, label=f"path, {k} leg") for k in shown]
    if after_last:
        handles.append(plt.Line2D([], [], color=hex_colour(AFTER_LAST_COLOUR), lw=2,
                                  label="path after the last waypoint"))
    return handles


def _case_numbers(numbers: Sequence[int | None], limit: int = 8) -> str:
    """``"#12, #15 and #19"``; long lists end in "and k more"."""
    shown = [f"#{n}" for n in numbers[:limit]]
    more = len(numbers) - len(shown)
    if more:
        return ", ".join(shown) + f" and {more} more"
    return shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " and " + shown[-1]


def search_findings(front: Sequence[Any]) -> str:
    """What a front found, in words: ``"no unstable or missing leg found: all 10 front cases are stable on
    every leg"`` or ``"3 of the 10 front cases have an unstable leg, 1 missed a waypoint"``."""
    unstable = sum("unstable" in c.leg_classes for c in front)
    missed = sum(missed_waypoint(c.leg_classes) is not None for c in front)
    if not unstable and not missed:
        return f"no unstable or missing leg found: all {len(front)} front cases are stable on every leg"
    parts = []
    if unstable:
        parts.append(f"{unstable} of the {len(front)} front cases have an unstable leg")
    else:
        parts.append(f"no unstable leg found in the {len(front)} front cases")
    parts.append(f"{missed} missed a waypoint" if missed else "none missed a waypoint")
    return ", ".join(parts)


#: Colours of the cases' dashed waypoint lines, none of them a class colour.
CASE_COLOURS = ("#1f3a93", "#8c564b", "#7f7f00", "#17becf", "#444444", "#b8860b", "#008080", "#6a3d9a")


def _depth_limits(ax, point_sets: Sequence[np.ndarray], margin: float = 0.15) -> None:
    """Depth axis (inverted) fitted to the waypoints' depths, so a runaway dive cannot squeeze it."""
    z = np.concatenate([np.asarray(p)[:, 2] for p in point_sets])
    span = float(max(np.ptp(z), 1.0))
    ax.set_ylim(z.max() + margin * span, z.min() - margin * span)


def limit_to_waypoints(ax, point_sets: Sequence[np.ndarray], margin: float = 0.12, pad: float = 0.0) -> None:
    """Fit North-East axes to waypoint sets (not to paths), so that a runaway path cannot
    squeeze the picture; ``pad`` (m) is added on every side (e.g. R_switch)."""
    points = np.vstack([np.asarray(p)[:, :2] for p in point_sets])
    low, high = points.min(axis=0), points.max(axis=0)
    span = float(max(np.max(high - low), 1.0))
    extra = margin * span + pad
    ax.set_xlim(low[1] - extra, high[1] + extra)
    ax.set_ylim(low[0] - extra, high[0] + extra)
    ax.set_aspect("equal", adjustable="box")


def _switching_circles(ax, waypoints: np.ndarray, r_switch: float) -> None:
    a = np.linspace(0.0, 2.0 * np.pi, 73)
    for x, y in waypoints[1:, :2]:
        ax.plot(y + r_switch * np.sin(a), x + r_switch * np.cos(a), "-", color=hex_colour(SWITCH_COLOUR), lw=0.8)


def approach_note(approach: Any) -> str:
    """A missed waypoint's closest approach in a few words, for a legend or a title:
    ``"closest 7.9 m (R_switch 5 m); deepest 1596 m, target 90 m (rating 100 m)"``."""
    text = f"closest {approach.distance:.1f} m"
    if approach.r_switch is not None:
        text += f" (R_switch {approach.r_switch:g} m)"
    if approach.depth_reached is not None:
        text += f"; deepest {approach.depth_reached:.0f} m, target {approach.target_depth:.0f} m"
        if approach.rating is not None:
            text += f" (rating {approach.rating:g} m)"
    return text


def _approach(trajectory: Any, leg_classes: Sequence[str], vessel: Any = None, r_switch: float | None = None):
    """The closest approach to the first missed waypoint of a run (an
    :class:`~pytest_wpgen.oracles.Approach`), or None when it reached them all."""
    from ..oracles.approach import closest_approach, depth_rating

    missed = missed_waypoint(leg_classes)
    if missed is None:
        return None
    r = r_switch if r_switch is not None else getattr(vessel, "r_switch", None)
    return closest_approach(trajectory, missed, r_switch=r, rating=None if vessel is None else depth_rating(vessel))


def _mark_approach(ax, trajectory: Any, approach: Any, colour: str, circle: bool = True) -> None:
    """The closest approach on North-East axes: an X where the vessel was, a dotted line to the
    waypoint it missed and, when known and ``circle``, that waypoint's switching circle (R_switch)."""
    k = min(int(np.searchsorted(np.asarray(trajectory.t), approach.time)), len(trajectory.t) - 1)
    x, y = np.asarray(trajectory.position)[k, :2]
    wx, wy = np.asarray(trajectory.waypoints.array)[approach.waypoint - 1, :2]
    ax.plot([y, wy], [x, wx], ":", color=colour, lw=1.0, zorder=6)
    ax.plot([y], [x], "X", color=colour, ms=9, mec="white", mew=0.8, zorder=7)
    if circle and approach.r_switch is not None:
        a = np.linspace(0.0, 2.0 * np.pi, 73)
        ax.plot(wy + approach.r_switch * np.sin(a), wx + approach.r_switch * np.cos(a), "-",
                color=hex_colour(SWITCH_COLOUR), lw=1.4, zorder=6)


def zoomed_waypoints(plan: np.ndarray, case_waypoints: Sequence[np.ndarray],
                     missed: Sequence[int | None] = ()) -> list[int]:
    """The waypoints (1-based) a picture zooms on: every one a case moved, and every one a case missed."""
    plan = np.asarray(plan, dtype=float)
    wanted = {o.number for w in case_waypoints for o in waypoint_offsets(plan, w)}
    wanted |= {m for m in missed if m is not None}
    return sorted(wanted)


@dataclass(frozen=True)
class DrawnCase:
    """One case as a picture draws it: waypoints (N, 2|3 array, m, NED), its run, its leg classes,
    its colour (``"#rrggbb"``) and its name (``"case #12"``)."""

    waypoints: np.ndarray
    trajectory: Any
    leg_classes: tuple[str, ...]
    colour: str
    name: str


def draw_waypoint_zoom(ax, number: int, plan: np.ndarray, cases: Sequence[DrawnCase], *,
                       r_switch: float | None = None, vessel: Any = None) -> None:
    """A close North-East view (m) of waypoint ``number`` (1-based): the plan's waypoint (black square), each
    case's (a circle in its colour, an arrow from the plan's, labelled with its offset ``+402 m``), their
    paths and, for a case that missed it, its closest
    approach (an X, a dotted line to the waypoint, ``closest 7.9 m``) and that waypoint's switching circle.
    The plan's waypoint has its switching circle dashed."""
    plan = np.asarray(plan, dtype=float)
    centre = plan[number - 1, :2]
    reach = [1.0, r_switch or 0.0]
    missed_by = []
    for case in cases:
        w = np.asarray(case.waypoints, dtype=float)
        reach.append(float(np.linalg.norm(w[number - 1, :2] - centre)))
        draw_legs(ax, case.trajectory, case.leg_classes, lw=1.0, alpha=0.8)
        if missed_waypoint(case.leg_classes) == number:
            approach = _approach(case.trajectory, case.leg_classes, vessel, r_switch)
            reach.append(approach.distance)
            _mark_approach(ax, case.trajectory, approach, case.colour)
            k = min(int(np.searchsorted(np.asarray(case.trajectory.t), approach.time)), len(case.trajectory.t) - 1)
            x, y = np.asarray(case.trajectory.position)[k, :2]
            ax.annotate(f"closest {approach.distance:.1f} m", (y, x), textcoords="offset points", xytext=(6, -11),
                        fontsize=7, color=case.colour, zorder=8)
            missed_by.append(case.name)
    if r_switch is not None:                   # the plan's; a missed waypoint's own is drawn with its approach
        a = np.linspace(0.0, 2.0 * np.pi, 73)
        ax.plot(centre[1] + r_switch * np.sin(a), centre[0] + r_switch * np.cos(a), "--",
                color=hex_colour(SWITCH_COLOUR), lw=0.8, zorder=3)
    for case in cases:
        w = np.asarray(case.waypoints, dtype=float)
        offset = float(np.linalg.norm(w[number - 1] - plan[number - 1]))
        north, east = w[number - 1, :2]
        if offset > 0.0:
            ax.annotate("", (east, north), (centre[1], centre[0]), zorder=6,
                        arrowprops={"arrowstyle": "->", "color": case.colour, "lw": 1.2})
            ax.annotate(f"+{offset:.0f} m" if offset >= 10.0 else f"+{offset:.2g} m", (east, north),
                        textcoords="offset points", xytext=(5, 4), fontsize=7, color=case.colour, zorder=8,
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
        ax.plot([east], [north], "o", color=case.colour, ms=6, mec="white", mew=0.8, zorder=7)
    ax.plot([centre[1]], [centre[0]], "s", color="k", ms=6, zorder=7)
    half = 1.35 * max(reach)
    ax.set_xlim(centre[1] - half, centre[1] + half)
    ax.set_ylim(centre[0] - half, centre[0] + half)
    ax.set_aspect("equal", adjustable="box")
    ax.tick_params(labelsize=6)
    ax.grid(True, alpha=0.3)
    ax.set_title(f"zoom on WP{number}" + (f": missed by {', '.join(missed_by)}" if missed_by else ""), fontsize=8)


def plot_simulation(trajectory: Any, path: str | os.PathLike, title: str | None = None, *,
                    r_switch: float | None = None, leg_classes: Sequence[str] | None = None) -> Path:
    """Save :func:`simulation_figure` as a PNG at ``path``; returns the path."""
    return _save(simulation_figure(trajectory, title, r_switch=r_switch, leg_classes=leg_classes), path)


def simulation_figure(trajectory: Any, title: str | None = None, *, r_switch: float | None = None,
                      leg_classes: Sequence[str] | None = None):
    """Plan (waypoints, switching circles of radius ``r_switch`` m) and the path of one run, legs
    coloured by class (classified when ``leg_classes`` is None); a depth profile with each leg's
    target depth for a 3-D plan.  Waypoint switches are marked on both panels."""
    from ..engine.classify import classify_trajectory

    plt = _pyplot()
    classes = tuple(leg_classes) if leg_classes is not None else classify_trajectory(trajectory)
    wp = trajectory.waypoints.array
    three_d = wp.shape[1] == 3
    fig, axes = plt.subplots(1, 2 if three_d else 1, figsize=(13 if three_d else 7.5, 7.0), squeeze=False)
    ax = axes[0, 0]
    ax.plot(wp[:, 1], wp[:, 0], "o--", color=hex_colour(WAYPOINT_COLOUR), ms=6, lw=0.9)
    draw_legs(ax, trajectory, classes)
    for i, (x, y) in enumerate(wp[:, :2]):
        ax.annotate(f"WP{i + 1}", (y, x), textcoords="offset points", xytext=(6, 6), fontsize=8)
    handles = [plt.Line2D([], [], marker="o", ls="--", color=hex_colour(WAYPOINT_COLOUR), label="waypoints (dashed)"),
               *class_legend_handles(plt)]
    if r_switch is not None:
        _switching_circles(ax, wp, r_switch)
        handles.append(plt.Line2D([], [], color=hex_colour(SWITCH_COLOUR), lw=0.8,
                                  label=f"switching circle (R_switch = {r_switch:g} m)"))
    switches = np.asarray(trajectory.switch_times, dtype=float)
    if switches.size:
        rows = np.searchsorted(np.asarray(trajectory.t), switches)
        rows = rows[rows < len(trajectory.t)]
        where = np.asarray(trajectory.position)[rows]
        ax.plot(where[:, 1], where[:, 0], "x", color="k", ms=7, mew=1.5)
        handles.append(plt.Line2D([], [], marker="x", ls="", color="k", label="waypoint switch"))
    handles[1:1 + len(LEG_CLASS_COLOURS) + 1] = class_legend_handles(plt, classes)
    approach = _approach(trajectory, classes, r_switch=r_switch)
    if approach is not None:
        _mark_approach(ax, trajectory, approach, "k", circle=False)      # every waypoint has its circle here
        handles.append(plt.Line2D([], [], marker="X", ls=":", color="k",
                                  label=f"closest approach to WP{approach.waypoint}: {approach.distance:.1f} m"))
    ax.set_xlabel("East y (m)")
    ax.set_ylabel("North x (m)")
    limit_to_waypoints(ax, [wp], margin=0.08, pad=r_switch or 0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, -0.2), ncol=2, fontsize=7)
    if three_d:
        ax2 = axes[0, 1]
        draw_depth(ax2, trajectory, classes)
        for k, t in enumerate(switches):
            ax2.axvline(t, color="k", lw=0.6, alpha=0.5, ls=":")
        _depth_limits(ax2, [wp])
        ax2.set_xlabel("time (s)")
        ax2.set_ylabel("depth z (m, down)")
        ax2.grid(True, alpha=0.3)
        ax2.legend(handles=[plt.Line2D([], [], color=hex_colour(LEG_CLASS_COLOURS["stable"]), label="depth (by leg class)"),
                            plt.Line2D([], [], ls="--", color=hex_colour(WAYPOINT_COLOUR), label="target depth of the leg"),
                            plt.Line2D([], [], ls=":", color="k", label="waypoint switch")], fontsize=8,
                   loc="upper left", bbox_to_anchor=(0.0, -0.1), ncol=2)          # off the data
    missed = "" if approach is None else f"missed WP {approach.waypoint} ({approach_note(approach)})"
    fig.suptitle(title or f"{trajectory.vessel}: {len(switches)} waypoint switches, "
                 + ("reached all waypoints" if trajectory.reached_all else missed or "did not reach every waypoint"))
    fig.tight_layout()
    return fig


def front_sample(n_front: int, limit: int) -> list[int]:
    """Up to ``limit`` indices spread evenly over a front of ``n_front`` cases (both ends kept)."""
    if n_front <= limit:
        return list(range(n_front))
    return sorted({int(round(i)) for i in np.linspace(0, n_front - 1, limit)})


def front_selection(front: Sequence[Any], limit: int) -> list[int]:
    """Indices of up to ``limit`` front cases to draw: every case with an unstable or missing
    leg first (closest to the plan first, if there are more than ``limit``), then a spread of
    the rest; returned in front order."""
    notable = [i for i, c in enumerate(front) if any(k != "stable" for k in c.leg_classes)]
    notable = sorted(notable, key=lambda i: front[i].dist)[:limit]
    rest = [i for i in range(len(front)) if i not in set(notable)]
    room = limit - len(notable)
    spread = [rest[k] for k in front_sample(len(rest), room)] if room > 0 and rest else []
    return sorted(notable + spread)


def plot_search(result: Any, vessel: Any, path: str | os.PathLike, max_paths: int = 8,
                trajectories: Sequence[Any] | None = None) -> Path:
    """Save :func:`search_figure` as a PNG at ``path``; returns the path."""
    return _save(search_figure(result, vessel, max_paths, trajectories), path)


def search_figure(result: Any, vessel: Any, max_paths: int = 8, trajectories: Sequence[Any] | None = None):
    """The original plan and path, chosen front waypoint sets and their (re-simulated) paths,
    a depth panel for a 3-D plan, and the objective space with the Pareto front.

    Cases with unstable or missing legs are always drawn (:func:`front_selection`); a case
    that missed a waypoint is labelled "missed WP k" and kept from stretching the axes.
    ``trajectories`` may give the chosen front members' runs (in ``front_selection`` order);
    otherwise they are re-simulated with ``vessel`` (deterministic).
    """
    plt = _pyplot()
    # the front the result's profile reports (PlatEMO's final population under the paper's), as
    # ``wpgen search`` prints it; the plan classified as its cases were
    front = list(result.front_of())
    front_kind = result.front_kind
    index_of = {id(c): i for i, c in enumerate(result.cases)}
    plan_array = result.plan.array
    # the plan is drawn once, as the plan: a front member that is the plan itself is not drawn again
    is_plan = [np.array_equal(c.waypoints.array, plan_array) for c in front]
    others = [i for i in range(len(front)) if not is_plan[i]]
    chosen = [others[k] for k in front_selection([front[i] for i in others], max_paths)]
    left_out = [index_of.get(id(front[i])) for i in others if i not in set(chosen)]
    if trajectories is None:
        trajectories = [vessel.simulate(front[i].waypoints) for i in chosen]
    original = vessel.simulate(result.plan)
    from ..engine.classify import ClassifierSettings, classify_trajectory

    classifier = result.settings.get("classifier")
    settings = ClassifierSettings() if classifier is None else ClassifierSettings.from_dict(classifier)
    plan_classes = classify_trajectory(original, settings, vessel.r_switch)
    three_d = result.plan.array.shape[1] == 3
    plan = result.plan.array
    drawn = [DrawnCase(front[i].waypoints.array, traj, tuple(front[i].leg_classes), CASE_COLOURS[k % len(CASE_COLOURS)],
                       f"case #{index_of.get(id(front[i]))}") for k, (i, traj) in enumerate(zip(chosen, trajectories))]
    zooms = zoomed_waypoints(plan, [c.waypoints for c in drawn], [missed_waypoint(c.leg_classes) for c in drawn])
    # the panels above; below them room for their legends, then a close view of each moved or missed waypoint
    fig = plt.figure(figsize=(20 if three_d else 15, 11.5 if zooms else 8.5))
    grid = fig.add_gridspec(3 if zooms else 2, 1, height_ratios=[3.0, 0.8, 1.45][:3 if zooms else 2],
                            left=0.05, right=0.98, top=0.91, bottom=0.04, hspace=0.12)
    top = grid[0].subgridspec(1, 3 if three_d else 2, width_ratios=[3, 2, 2] if three_d else [3, 2], wspace=0.18)
    axes = [fig.add_subplot(top[0, j]) for j in range(3 if three_d else 2)]
    ax, ax2 = axes[0], axes[-1]
    span = float(max(np.ptp(plan[:, 0]), np.ptp(plan[:, 1]), 1.0))
    handles = [plt.Line2D([], [], color="k", marker="s", ls="--", label="original plan (waypoints dashed)")]
    for case, i in zip(drawn, chosen):
        wp = case.waypoints
        draw_legs(ax, case.trajectory, case.leg_classes, lw=1.0, alpha=0.85)
        # waypoints above the paths (zorder), big enough to see at the Mariner's 12 km
        ax.plot(wp[:, 1], wp[:, 0], "o--", color=case.colour, ms=6, mec="white", mew=0.8, lw=1.1, alpha=0.95,
                zorder=4)
        for o in waypoint_offsets(plan, wp):
            if o.distance >= 0.02 * span:          # visible here; every move is labelled in its zoom below
                ax.annotate(o.label(), (wp[o.number - 1, 1], wp[o.number - 1, 0]), textcoords="offset points",
                            xytext=(6, -12), fontsize=7, color=case.colour, zorder=8,
                            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
        label = f"{case.name}: " + case_label(case.leg_classes, front[i].unstable, front[i].dist)
        approach = _approach(case.trajectory, case.leg_classes, vessel)
        if approach is not None:
            _mark_approach(ax, case.trajectory, approach, case.colour)
            label += f",\n    {approach_note(approach)}"
        handles.append(plt.Line2D([], [], color=case.colour, ls="--", marker="o", label=label))
        if three_d:
            draw_depth(axes[1], case.trajectory, case.leg_classes, lw=0.9, alpha=0.8, target=False)
    if any(missed_waypoint(c.leg_classes) is not None for c in drawn):
        handles += [plt.Line2D([], [], marker="X", ls=":", color="0.3", label="closest approach to the missed waypoint"),
                    plt.Line2D([], [], color=hex_colour(SWITCH_COLOUR), lw=1.4,
                               label=f"its switching circle (R_switch = {vessel.r_switch:g} m)")]
    draw_legs(ax, original, plan_classes, lw=2.2)
    ax.plot(plan[:, 1], plan[:, 0], "s--", color="k", ms=6, lw=1.2, zorder=5)
    for j, (x, y) in enumerate(plan[:, :2]):
        ax.annotate(f"WP{j + 1}", (y, x), textcoords="offset points", xytext=(6, 6), fontsize=8, zorder=6)
    limit_to_waypoints(ax, [plan] + [front[i].waypoints.array for i in chosen], pad=vessel.r_switch)
    ax.set_xlabel("East y (m)")
    ax.set_ylabel("North x (m)")
    ax.grid(True, alpha=0.3)
    drawn_classes = set(plan_classes).union(*(front[i].leg_classes for i in chosen))
    after_last = any(np.any(np.asarray(tr.leg) < 0) for tr in [original, *trajectories])
    ax.legend(handles=handles + class_legend_handles(plt, drawn_classes, after_last), loc="upper left",
              bbox_to_anchor=(0.0, -0.16), ncol=2, fontsize=7)
    title = (f"original plan and {len(chosen)} of the {len(front)} cases of the {front_kind} front "
             "(dashed: waypoints, solid: path coloured by leg class)")
    notes = []
    if any(is_plan):
        notes.append(f"case {_case_numbers([index_of.get(id(front[i])) for i in range(len(front)) if is_plan[i]])} "
                     "is the plan itself, drawn as the plan")
    if left_out:
        notes.append(f"left out to keep {max_paths} paths readable (stable on every leg): {_case_numbers(left_out)}")
    ax.set_title(title + ("\n" + "; ".join(notes) if notes else ""), fontsize=9)
    if three_d:
        ax3 = axes[1]
        draw_depth(ax3, original, plan_classes, lw=2.0)
        _depth_limits(ax3, [plan] + [front[i].waypoints.array for i in chosen])
        ax3.set_xlabel("time (s)")
        ax3.set_ylabel("depth z (m, down)")
        ax3.grid(True, alpha=0.3)
        ax3.set_title("depth (thick: original plan; dashed: its target depths)", fontsize=10)
    draw_objective_space(ax2, result.cases, front, f"Pareto front, {front_kind}")
    if zooms:
        row = grid[2].subgridspec(1, max(len(zooms), 4), wspace=0.25)
        for j, number in enumerate(zooms):
            draw_waypoint_zoom(fig.add_subplot(row[0, j]), number, plan, drawn, r_switch=vessel.r_switch,
                               vessel=vessel)
    fig.suptitle(f"{result.vessel}: strategy {result.strategy}, budget {result.budget}, seed {result.seed} — "
                 f"{search_findings(front)}")
    return fig


def draw_objective_space(ax, cases: Sequence[Any], front: Sequence[Any], front_label: str = "Pareto front") -> None:
    """All cases and the front as a staircase (fit_distWPs m, fit_unstable); cases that missed a
    waypoint are drawn at the top edge, labelled, and do not set the scale."""
    ok = [c for c in cases if not c.diverged]
    reaching = [c for c in ok if missed_waypoint(c.leg_classes) is None]
    missed = [c for c in ok if missed_waypoint(c.leg_classes) is not None]
    top_source = reaching or ok
    top = max((c.unstable for c in top_source), default=1.0)
    bottom = min((c.unstable for c in top_source), default=0.0)
    ceiling = top + 0.15 * max(top - bottom, 1e-9)
    ax.plot([c.dist for c in reaching], [c.unstable for c in reaching], ".", color="0.7", ms=3,
            label=f"evaluated, reached all waypoints ({len(reaching)})")
    f_front = sorted(front, key=lambda c: c.dist)
    d = [c.dist for c in f_front]
    u = [min(c.unstable, ceiling) for c in f_front]
    # black: no class colour (vermillion would say "unstable" about every member)
    ax.step(d, u, where="post", color=hex_colour(FRONT_COLOUR), lw=1.2, label=f"{front_label} ({len(front)})")
    ax.plot(d, u, "o", color=hex_colour(FRONT_COLOUR), ms=4)
    if missed:
        ax.plot([c.dist for c in missed], [ceiling] * len(missed), "^", color=hex_colour(LEG_CLASS_COLOURS["missing"]),
                ms=6, label=f"missed a waypoint ({len(missed)}; fit_unstable off the scale)")
        first = min(missed, key=lambda c: c.dist)
        ax.annotate(f"missed WP {missed_waypoint(first.leg_classes)} (fit_unstable {first.unstable:.3g})",
                    (first.dist, ceiling), textcoords="offset points", xytext=(6, -12), fontsize=7)
    plan_cases = [c for c in ok if c.dist == 0.0]
    if plan_cases:
        ax.plot([0.0], [min(plan_cases[0].unstable, ceiling)], "k*", ms=12, label="original plan")
    ax.set_ylim(bottom - 0.05 * max(top - bottom, 1e-9), ceiling + 0.05 * max(top - bottom, 1e-9))
    ax.set_xlabel("fit_distWPs (m, minimised)")
    ax.set_ylabel("fit_unstable (maximised)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.16), fontsize=7)
    ax.set_title("objective space", fontsize=10)
