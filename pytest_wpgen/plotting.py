"""PNG pictures of a simulated run and of a search result (matplotlib, Agg backend).

Plan views are North-East with East to the right and North up (x north, y east
in NED), metres.  Used by the ``wpgen`` command; importable on its own.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["plot_simulation", "plot_search", "front_sample"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _plan_view(ax, waypoints: np.ndarray, path: np.ndarray | None = None, *, color: str = "C0",
               label: str | None = None, waypoint_style: str = "o", alpha: float = 1.0, lw: float = 1.5) -> None:
    ax.plot(waypoints[:, 1], waypoints[:, 0], waypoint_style + "--", color=color, ms=5, lw=0.8, alpha=alpha,
            label=None if path is not None else label)
    if path is not None:
        ax.plot(path[:, 1], path[:, 0], "-", color=color, lw=lw, alpha=alpha, label=label)


def plot_simulation(trajectory: Any, path: str | os.PathLike, title: str | None = None) -> Path:
    """Plan (waypoints, switching circles) and path of one run; a depth profile for a 3-D plan."""
    plt = _pyplot()
    wp = trajectory.waypoints.array
    three_d = wp.shape[1] == 3
    fig, axes = plt.subplots(1, 2 if three_d else 1, figsize=(12 if three_d else 7, 6), squeeze=False)
    ax = axes[0, 0]
    _plan_view(ax, wp, trajectory.position, color="C0", label="path")
    ax.plot(wp[:, 1], wp[:, 0], "o", color="C3", ms=6, label="waypoints")
    for i, (x, y) in enumerate(wp[:, :2]):
        ax.annotate(f"WP{i + 1}", (y, x), textcoords="offset points", xytext=(5, 5), fontsize=8)
    ax.set_xlabel("East y (m)")
    ax.set_ylabel("North x (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    if three_d:
        ax2 = axes[0, 1]
        ax2.plot(trajectory.t, trajectory.position[:, 2], color="C0", label="depth")
        for t in trajectory.switch_times:
            ax2.axvline(t, color="C3", lw=0.6, alpha=0.5)
        ax2.invert_yaxis()
        ax2.set_xlabel("time (s)")
        ax2.set_ylabel("depth z (m, down)")
        ax2.grid(True, alpha=0.3)
    fig.suptitle(title or f"{trajectory.vessel}: {len(trajectory.switch_times)} switches, "
                 f"reached all = {trajectory.reached_all}")
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def front_sample(n_front: int, limit: int) -> list[int]:
    """Up to ``limit`` indices spread evenly over a front of ``n_front`` cases (both ends kept)."""
    if n_front <= limit:
        return list(range(n_front))
    return sorted({int(round(i)) for i in np.linspace(0, n_front - 1, limit)})


def plot_search(result: Any, vessel: Any, path: str | os.PathLike, max_paths: int = 8,
                trajectories: Sequence[Any] | None = None) -> Path:
    """The original plan and path, the front's waypoint sets and their (re-simulated) paths,
    and the objective space with the Pareto front.

    ``trajectories`` may give the front members' runs (in ``front_sample`` order);
    otherwise they are re-simulated with ``vessel`` (deterministic).
    """
    plt = _pyplot()
    front = list(result.front)
    chosen = front_sample(len(front), max_paths)
    if trajectories is None:
        trajectories = [vessel.simulate(front[i].waypoints) for i in chosen]
    original = vessel.simulate(result.plan)

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(14, 6))
    cmap = plt.get_cmap("viridis")
    for k, (i, traj) in enumerate(zip(chosen, trajectories)):
        case = front[i]
        color = cmap(k / max(1, len(chosen) - 1))
        _plan_view(ax, case.waypoints.array, traj.position, color=color, alpha=0.8, lw=1.0, waypoint_style=".",
                   label=f"dist {case.dist:.0f} m, unstable {case.unstable:.3f}")
    _plan_view(ax, result.plan.array, original.position, color="k", lw=2.0, label="original plan")
    ax.set_xlabel("East y (m)")
    ax.set_ylabel("North x (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=7)
    ax.set_title(f"original plan and {len(chosen)} of {len(front)} front waypoint sets")

    ok = [c for c in result.cases if not c.diverged]
    ax2.plot([c.dist for c in ok], [c.unstable for c in ok], ".", color="0.7", ms=3,
             label=f"all evaluated ({result.n_evaluations})")
    ax2.plot([c.dist for c in front], [c.unstable for c in front], "o-", color="C3", ms=4, lw=1,
             label=f"Pareto front ({len(front)})")
    plan_cases = [c for c in ok if c.dist == 0.0]
    if plan_cases:
        ax2.plot([0.0], [plan_cases[0].unstable], "k*", ms=12, label="original plan")
    ax2.set_xlabel("fit_distWPs (m, minimised)")
    ax2.set_ylabel("fit_unstable (maximised)")
    ax2.grid(True, alpha=0.3)
    ax2.legend(loc="best", fontsize=8)
    ax2.set_title("objective space")
    fig.suptitle(f"{result.vessel}: strategy {result.strategy}, budget {result.budget}, seed {result.seed}")
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
