"""The campaign's pictures (PNG, matplotlib's Agg backend; no display needed).

* :func:`plot_hv_boxplots` — HV distribution per approach, one panel per vessel
  (the paper's Fig. "Distribution of the calculated HV metric");
* :func:`plot_example_fronts` — the front of each approach's median-HV run in
  objective space (fit_distWPs in m, fit_unstable);
* :func:`plot_typical_paths` — North-East views of a typical stable, unstable
  and missing case (the caller re-simulates the cases' waypoints: simulation
  is deterministic), each leg coloured by its class in the colours every
  output uses (:mod:`pytest_wpgen.evidence.colours`).

Plan views have East to the right and North up (NED x north, y east), metres.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pytest_wpgen.evidence.colours import LEG_CLASS_COLOURS, PLAN_COLOUR, WAYPOINT_COLOUR, hex_colour
from pytest_wpgen.evidence.plotting import class_legend_handles, draw_legs
from .pathtypes import PATH_CATEGORIES, short_path_type
from .rq import VesselResults
from .tables import approach_label, vessel_label

__all__ = ["plot_hv_boxplots", "plot_example_fronts", "plot_typical_paths", "CLASS_COLOURS"]

#: Colour of each sub-path class in path pictures (:data:`pytest_wpgen.evidence.colours.LEG_CLASS_COLOURS`).
CLASS_COLOURS = {cls: hex_colour(rgb) for cls, rgb in LEG_CLASS_COLOURS.items()}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: str | os.PathLike) -> Path:
    out = Path(path)
    if ".." in out.parts:                 # names come from files: never write outside the folder asked for
        raise ValueError(f"refusing to write {str(out)!r}: the name leaves its folder")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    _pyplot().close(fig)
    return out


def plot_hv_boxplots(results: Sequence[VesselResults], path: str | os.PathLike,
                     title: str = "HV per approach (larger is better)") -> Path:
    """One boxplot panel per vessel: the runs' HV (normalised, in [0, 1]) per approach, runs as dots."""
    plt = _pyplot()
    n = max(1, len(results))
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 4.2), squeeze=False)
    for ax, vr in zip(axes[0], results):
        data = [vr.hv[a] for a in vr.approaches]
        ax.boxplot(data, widths=0.55)
        ax.set_xticks(range(1, len(vr.approaches) + 1), [approach_label(a) for a in vr.approaches],
                      rotation=20)
        for k, values in enumerate(data, start=1):
            jitter = np.linspace(-0.12, 0.12, values.size) if values.size > 1 else np.zeros(1)
            ax.plot(k + jitter, values, ".", color="0.35", ms=4, alpha=0.7)
        lo, hi = min(v.size for v in data), max(v.size for v in data)
        ax.set_title(f"{vessel_label(vr.vessel)} ({lo if lo == hi else f'{lo}–{hi}'} runs each)")
        ax.set_ylabel("hypervolume (normalised)")
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_example_fronts(vr: VesselResults, path: str | os.PathLike) -> Path:
    """The Pareto front of each approach's median-HV run (objective space, raw units)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 5))
    for k, a in enumerate(vr.approaches):
        run = vr.median_run(a)
        hv = vr.hv[a][list(vr.runs[a]).index(run)]
        front = run.front_of(vr.front)
        d = np.array([c.dist for c in front])
        u = np.array([c.unstable for c in front])
        label = f"{approach_label(a)} run {run.run if run.run is not None else '?'} (HV {hv:.3f}, {d.size} points)"
        ax.step(d, u, where="post", color=f"C{k}", lw=1.0, alpha=0.8)
        ax.plot(d, u, "o", color=f"C{k}", ms=4, label=label)
    ref = vr.normalisation.reference_objectives
    ax.axvline(ref[0], color="0.5", lw=0.8, ls=":")
    ax.axhline(-ref[1], color="0.5", lw=0.8, ls=":", label="HV reference point")
    ax.set_xlabel("fit_distWPs (m, minimised)")
    ax.set_ylabel("fit_unstable (maximised)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"{vessel_label(vr.vessel)}: {vr.front} front of the median-HV run of each approach")
    fig.tight_layout()
    return _save(fig, path)


def _draw_path(ax, trajectory: Any, classes: Sequence[str], plan: np.ndarray | None) -> None:
    wp = trajectory.waypoints.array
    if plan is not None:
        ax.plot(plan[:, 1], plan[:, 0], "s--", color=hex_colour(PLAN_COLOUR), ms=4, lw=0.8, label="original plan")
    draw_legs(ax, trajectory, classes, lw=1.4)
    ax.plot(wp[:, 1], wp[:, 0], "o", color=hex_colour(WAYPOINT_COLOUR), mfc="none", ms=7, mew=1.5)
    for i, (x, y) in enumerate(wp[:, :2]):
        ax.annotate(f"WP{i + 1}", (y, x), textcoords="offset points", xytext=(5, 5), fontsize=8)
    ax.set_xlabel("East y (m)")
    ax.set_ylabel("North x (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)


def plot_typical_paths(cases: Mapping[str, Any], trajectories: Mapping[str, Any], path: str | os.PathLike,
                       plan: Any = None, title: str = "typical paths") -> Path:
    """Three panels (stable, unstable, missing): each case's path, legs coloured by class.

    ``cases`` maps a category to a case (with ``waypoints``, ``leg_classes``,
    ``dist``, ``unstable``) or None (the panel then says none was found);
    ``trajectories`` maps the same categories to the case's re-simulated
    :class:`~pytest_wpgen.vessels.Trajectory`.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(16, 5.5))
    plan_arr = None if plan is None else np.asarray(plan, dtype=float)
    for ax, category in zip(axes, PATH_CATEGORIES):
        case = cases.get(category)
        trajectory = trajectories.get(category)
        if case is None or trajectory is None:
            ax.text(0.5, 0.5, f"no {category} case\non any Pareto front", ha="center", va="center",
                    transform=ax.transAxes, fontsize=11, color="0.4")
            ax.set_axis_off()
            ax.set_title(f"{category} path")
            continue
        _draw_path(ax, trajectory, tuple(case.leg_classes), plan_arr)
        ax.set_title(f"{category} path: {short_path_type(case.leg_classes)}\n"
                     f"fit_distWPs {case.dist:.1f} m, fit_unstable {case.unstable:.4f}", fontsize=10)
    handles = class_legend_handles(plt)
    handles.append(plt.Line2D([], [], marker="o", color=hex_colour(WAYPOINT_COLOUR), mfc="none", ls="",
                              label="waypoints"))
    if plan_arr is not None:
        handles.append(plt.Line2D([], [], marker="s", color=hex_colour(PLAN_COLOUR), ls="--", label="original plan"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8)
    fig.suptitle(f"{title} (S stable, U unstable, M missing sub-path)")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return _save(fig, path)
