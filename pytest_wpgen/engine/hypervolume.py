"""Exact hypervolume of a two-objective front (both objectives minimised).

WPgen's objectives are fit_distWPs (minimised, m) and fit_unstable (maximised).
For a hypervolume both are brought to minimisation form and normalised with fixed
bounds (:func:`normalised_objectives`), so that values from different runs, or from
a saved baseline and a new run, are comparable.

For an evaluation campaign (many runs of several approaches on one vessel) the
normalisation is the paper's/PlatEMO's instead: :func:`campaign_normalisation`
takes the ideal and nadir over the fronts of all runs and approaches of the
vessel, and :meth:`CampaignNormalisation.hypervolume` gives each run's exact
hypervolume in [0, 1] with reference point (1, 1) after scaling by 1.1 x (nadir - ideal).
The authors' ``calculateHV.m`` scales by the largest values instead
(:func:`ratio_to_max_normalisation`): a point maps to ``(d / D, 1 - f / F)``, ``D`` and ``F``
the largest fit_distWPs and fit_unstable of every saved individual of the vessel, with the
ideal corner ``(0, F)`` and reference ``(1, 1)``, no margin.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["hypervolume_2d", "normalised_objectives", "minimisation_form", "CampaignNormalisation",
           "campaign_normalisation", "ratio_to_max_normalisation", "HV_NORMALISATIONS", "PLATEMO_MARGIN"]

#: How a campaign's hypervolumes are normalised: PlatEMO's min-max over the fronts (x 1.1),
#: or the authors' division by the largest values of every saved individual.
HV_NORMALISATIONS = ("platemo", "ratio-to-max")


def hypervolume_2d(points, reference) -> float:
    """Area dominated by ``points`` (n, 2; minimisation) and bounded by ``reference`` (2,).

    Points that do not strictly dominate the reference contribute nothing.  Exact
    (a sweep over the non-dominated points sorted by the first objective).
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    ref = np.asarray(reference, dtype=float).reshape(2)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    pts = pts[(pts[:, 0] < ref[0]) & (pts[:, 1] < ref[1])]
    if pts.size == 0:
        return 0.0
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]
    area = 0.0
    best_f2 = ref[1]
    for f1, f2 in pts:
        if f2 < best_f2:
            area += (ref[0] - f1) * (best_f2 - f2)
            best_f2 = f2
    return float(area)


def normalised_objectives(dist, unstable, dist_scale: float, unstable_scale: float) -> np.ndarray:
    """(n, 2) minimisation objectives ``(dist / dist_scale, -unstable / unstable_scale)``.

    With ``dist_scale`` the largest possible distance of the search space and
    ``unstable_scale`` the plan's own fit_unstable under the vessel's MSS navigation,
    the natural reference point is ``(1, 0)``: a case counts when it is inside the
    search space and has some instability.
    """
    dist = np.asarray(dist, dtype=float)
    unstable = np.asarray(unstable, dtype=float)
    return np.column_stack((dist / dist_scale, -unstable / unstable_scale))


# ---- the campaign hypervolume -------------------------------------------------------------
#: PlatEMO's margin: objectives are scaled by 1.1 x (nadir - ideal), so that the
#: points at the nadir still contribute and the reference point is (1, 1).
PLATEMO_MARGIN = 1.1


def minimisation_form(dist, unstable) -> np.ndarray:
    """(n, 2) points ``(fit_distWPs, -fit_unstable)``: both objectives minimised (m, samples/m)."""
    dist = np.asarray(dist, dtype=float).ravel()
    unstable = np.asarray(unstable, dtype=float).ravel()
    if dist.shape != unstable.shape:
        raise ValueError(f"dist has {dist.size} values but unstable has {unstable.size}")
    return np.column_stack((dist, -unstable))


@dataclass(frozen=True)
class CampaignNormalisation:
    """Global min–max normalisation of one vessel's campaign, and its hypervolume.

    ideal, nadir : component-wise best and worst of the minimisation-form points
        ``(fit_distWPs m, -fit_unstable)`` over the Pareto fronts of *all* runs
        and approaches of the vessel (``kind="platemo"``); or ``(0, -F)`` and ``(D, 0)``,
        the largest saved values (``kind="ratio-to-max"``, :func:`ratio_to_max_normalisation`).
    margin : the normalised point is ``(f - ideal) / (margin * (nadir - ideal))``
        (PlatEMO's HV convention, margin 1.1); a component whose range is zero
        (every front agrees on it) is divided by ``margin`` alone.
    The reference point is ``(1, 1)`` in normalised space, i.e.
    ``ideal + margin * (nadir - ideal)`` in objective space, so every point of
    every front strictly dominates it and the hypervolume lies in [0, 1].
    """

    ideal: tuple[float, float]
    nadir: tuple[float, float]
    margin: float = PLATEMO_MARGIN
    kind: str = "platemo"

    REFERENCE = (1.0, 1.0)

    def __post_init__(self) -> None:
        ideal = np.asarray(self.ideal, dtype=float)
        nadir = np.asarray(self.nadir, dtype=float)
        if ideal.shape != (2,) or nadir.shape != (2,) or not np.all(np.isfinite(ideal)) \
                or not np.all(np.isfinite(nadir)):
            raise ValueError(f"ideal and nadir must be two finite numbers each; got {self.ideal}, {self.nadir}")
        if np.any(nadir < ideal):
            raise ValueError(f"nadir {self.nadir} is better than ideal {self.ideal} in some objective")
        if not self.margin >= 1.0:
            raise ValueError(f"margin must be >= 1; got {self.margin}")
        if self.kind not in HV_NORMALISATIONS:
            raise ValueError(f"unknown normalisation {self.kind!r}; known: {', '.join(HV_NORMALISATIONS)}")

    @property
    def scale(self) -> np.ndarray:
        """(2,) divisor of each objective after subtracting the ideal."""
        span = np.asarray(self.nadir, dtype=float) - np.asarray(self.ideal, dtype=float)
        return self.margin * np.where(span > 0.0, span, 1.0)

    @property
    def reference_objectives(self) -> tuple[float, float]:
        """The reference point in objective space ``(dist m, -unstable)``."""
        ref = np.asarray(self.ideal, dtype=float) + self.scale
        return (float(ref[0]), float(ref[1]))

    def normalise(self, points) -> np.ndarray:
        """(n, 2) normalised minimisation-form points."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        return (pts - np.asarray(self.ideal, dtype=float)) / self.scale

    def hypervolume(self, points) -> float:
        """Exact normalised hypervolume of minimisation-form ``points`` w.r.t. (1, 1); in [0, 1]."""
        return hypervolume_2d(self.normalise(points), self.REFERENCE)

    def to_dict(self) -> dict:
        """JSON-ready description (ideal, nadir, margin, reference points)."""
        return {"kind": self.kind, "ideal": list(self.ideal), "nadir": list(self.nadir), "margin": self.margin,
                "reference_normalised": list(self.REFERENCE),
                "reference_objectives": list(self.reference_objectives),
                "objectives": ["fit_distWPs (m, minimised)", "-fit_unstable (minimised)"]}


def campaign_normalisation(fronts, margin: float = PLATEMO_MARGIN) -> CampaignNormalisation:
    """The :class:`CampaignNormalisation` of a sequence of fronts ((n_i, 2) minimisation-form arrays).

    Empty fronts are ignored; raises ``ValueError`` when every front is empty.
    """
    arrays = [np.asarray(f, dtype=float).reshape(-1, 2) for f in fronts]
    arrays = [a[np.all(np.isfinite(a), axis=1)] for a in arrays]
    arrays = [a for a in arrays if a.size]
    if not arrays:
        raise ValueError("no front has a point: the hypervolume normalisation is undefined")
    pooled = np.concatenate(arrays)
    ideal = pooled.min(axis=0)
    nadir = pooled.max(axis=0)
    return CampaignNormalisation(ideal=(float(ideal[0]), float(ideal[1])),
                                 nadir=(float(nadir[0]), float(nadir[1])), margin=margin)


def ratio_to_max_normalisation(largest_dist: float, largest_unstable: float) -> CampaignNormalisation:
    """The authors' normalisation (``calculateHV.m``): ``(d / D, 1 - f / F)``, reference (1, 1).

    ``largest_dist`` (D, m) and ``largest_unstable`` (F) are the largest fit_distWPs and
    fit_unstable over every saved individual of all runs and approaches of the vessel; the
    ideal corner is ``d = 0, f = F``, the nadir ``d = D, f = 0``, and there is no margin.
    """
    dist, unstable = float(largest_dist), float(largest_unstable)
    if not (np.isfinite(dist) and np.isfinite(unstable) and dist > 0.0 and unstable > 0.0):
        raise ValueError(f"the largest fit_distWPs and fit_unstable must be positive and finite; "
                         f"got {largest_dist!r} m and {largest_unstable!r}")
    return CampaignNormalisation(ideal=(0.0, -unstable), nadir=(dist, 0.0), margin=1.0, kind="ratio-to-max")
