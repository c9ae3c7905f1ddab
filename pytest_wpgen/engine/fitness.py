"""WPgen's two objectives (paper, section 3.4) as pure functions.

``fit_dist_wps`` (eq. 1, minimised)
    ``form="euclidean"`` (the paper): sqrt(sum_i ||W_o[i] - W_m[i]||^2) over all N
    waypoints and all D coordinates (m); equals ``Waypoints.distance_to``.
    ``form="sum"`` (the authors' MATLAB code, ``evalauteWaypointsAndPath``):
    sum_i ||W_o[i] - W_m[i]||, the per-waypoint distances added up (m).
    The first waypoint is fixed, so it contributes 0 to both.

``fit_unstable`` (eq. 2, maximised)
    sum_i |sp_i| / L_i over the N - 1 legs, where |sp_i| is the number of
    trajectory samples on leg i (the vessel's sub-path between waypoints i and
    i+1, see ``Trajectory.leg_counts``) and L_i a length (m):

    * ``denominator="plan"`` (default, the paper): L_i is the length of leg i of
      the ORIGINAL plan W_o (D-dimensional: horizontal for a ship, 3-D for an AUV;
      the paper writes the 2-D case).  Units: samples / m.
    * ``denominator="switch"`` (the authors' MATLAB code): L_i is the distance
      between the vessel's positions where it reached waypoint i and waypoint
      i+1, i.e. where leg i began (the start position for leg 0) and ended (the
      switch; the last sample for an unfinished leg).  Legs with no samples
      contribute 0; each L_i is floored at ``min_span`` (default ``MIN_SPAN``,
      1 m) so a vessel that comes back to where a leg began cannot divide by
      zero.  The floor is this project's choice: the authors' code has none (a
      0 m span gives Inf there); a profile names its floor (``Profile.min_span``).

A longer sub-path (more samples for the same leg) means a less direct, more
unstable passage, hence the larger fitness.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..waypoints import Waypoints

__all__ = [
    "UNSTABLE_DENOMINATORS", "DISTANCE_FORMS", "MIN_SPAN",
    "fit_dist_wps", "fit_distWPs", "fit_unstable", "leg_spans",
]

#: Choices for ``fit_unstable``'s denominator.
UNSTABLE_DENOMINATORS = ("plan", "switch")

#: Forms of fit_distWPs: the paper's eq. 1 and the authors' code's sum of per-waypoint distances.
DISTANCE_FORMS = ("euclidean", "sum")

#: Default floor (m) of a leg's travelled span under ``denominator="switch"``.
MIN_SPAN = 1.0


def fit_dist_wps(original: Any, modified: Any, form: str = "euclidean") -> float:
    """fit_distWPs (m) between two waypoint sets of equal shape, in ``form`` (:data:`DISTANCE_FORMS`):
    eq. 1's Euclidean distance of the whole sets, or the sum of the per-waypoint distances."""
    plan, other = Waypoints(original), Waypoints(modified)
    if form == "euclidean":
        return plan.distance_to(other)
    if form == "sum":
        if plan.array.shape != other.array.shape:
            raise ValueError(f"waypoint sets of shapes {plan.array.shape} and {other.array.shape} cannot be compared")
        return float(np.sum(np.linalg.norm(other.array - plan.array, axis=1)))
    raise ValueError(f"unknown fit_distWPs form {form!r}; known: {', '.join(DISTANCE_FORMS)}")


#: The paper's name for :func:`fit_dist_wps`.
fit_distWPs = fit_dist_wps


def leg_spans(leg_ends: np.ndarray, min_span: float = MIN_SPAN) -> np.ndarray:
    """Distances (m) between consecutive leg boundary positions.

    ``leg_ends`` is (L + 1, D): the position where leg 0 began, then the
    position where each of the L legs ended.  Returns (L,), floored at ``min_span`` (m).
    """
    leg_ends = np.asarray(leg_ends, dtype=np.float64)
    if leg_ends.ndim != 2 or leg_ends.shape[0] < 1:
        raise ValueError(f"leg_ends must be an (L + 1, D) array; got shape {leg_ends.shape}")
    return np.maximum(np.linalg.norm(np.diff(leg_ends, axis=0), axis=1), min_span)


def fit_unstable(leg_counts: Any, original: Any, denominator: str = "plan",
                 leg_ends: np.ndarray | None = None, min_span: float = MIN_SPAN) -> float:
    """fit_unstable (eq. 2): the per-leg sample counts over a per-leg length, summed.

    Parameters
    ----------
    leg_counts : (N-1,) samples on each leg (``Trajectory.leg_counts()``).
    original : the original plan W_o (N waypoints).
    denominator : ``"plan"`` (paper: W_o's leg lengths) or ``"switch"`` (authors'
        code: the distance the vessel covered between reaching the two waypoints).
    leg_ends : for ``"switch"`` only: (L + 1, D) positions (m) where leg 0 began and
        where each of the first L legs ended, L = number of legs with samples.
    min_span : for ``"switch"`` only: the floor (m, > 0) of each travelled span.

    Returns the fitness in samples per metre (to be maximised).
    """
    counts = np.asarray(leg_counts, dtype=np.float64)
    plan = Waypoints(original)
    if counts.shape != (plan.n - 1,):
        raise ValueError(f"leg_counts must have one entry per leg ({plan.n - 1}); got shape {counts.shape}")
    if np.any(counts < 0):
        raise ValueError(f"leg_counts must be >= 0; got {counts.tolist()}")
    if denominator == "plan":
        return float(np.sum(counts / plan.leg_lengths))
    if denominator == "switch":
        if leg_ends is None:
            raise ValueError('denominator="switch" needs leg_ends (where the vessel reached each waypoint)')
        spans = leg_spans(leg_ends, min_span)
        used = counts[: spans.size]
        if np.any(counts[spans.size:] > 0):
            raise ValueError("leg_ends must cover every leg that has samples")
        return float(np.sum(used / spans))
    raise ValueError(f"unknown fit_unstable denominator {denominator!r}; known: {', '.join(UNSTABLE_DENOMINATORS)}")
