"""The numbers behind RQ1-RQ3 of one campaign, computed from its usable runs.

Per vessel (:class:`VesselResults`):

* the global hypervolume normalisation over all runs and approaches
  (:func:`~pytest_wpgen.engine.hypervolume.campaign_normalisation`) and each
  run's exact hypervolume;
* the paper's six pairwise comparisons (Mann–Whitney U, Â12, magnitude),
  restricted to the approaches present, A and B in the paper's order;
* RQ3: the mean share of stable / unstable / missing sub-paths over the runs'
  fronts, and the mean percentage of unique path types.

All of it for one front kind (``"final-population"``, PlatEMO's, or
``"archive"``) and, for RQ3, under one classifier: a profile's (from the
members' re-classification a compact result stores) or the run's own.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from pytest_wpgen.engine import approaches
from pytest_wpgen.engine.hypervolume import CampaignNormalisation, campaign_normalisation, ratio_to_max_normalisation
from .pathtypes import SubpathShares, max_path_types, mean_shares, subpath_shares, unique_path_percentage
from .results import CampaignData, RunSummary
from .statistics import ALPHA, Comparison, compare

__all__ = ["PAIRS", "APPROACH_ORDER", "VesselResults", "analyse_vessel", "analyse"]

#: The paper's approach order.
APPROACH_ORDER = approaches.names()
#: The paper's six comparisons (A, B), in the order of its table: the random-search
#: baseline against each WPgen seeding, then the seedings pairwise.
PAIRS = (*(("random", s) for s in approaches.seedings()), *itertools.combinations(approaches.seedings(), 2))


@dataclass(frozen=True)
class VesselResults:
    """RQ1-RQ3 numbers of one vessel.

    approaches : approaches with at least one usable run (paper order).
    runs : approach -> its runs (run-index order); ``hv`` : approach -> their hypervolumes.
    comparisons : the pairs of :data:`PAIRS` whose approaches are both present.
    shares : approach -> mean sub-path shares (%); ``unique`` : approach -> mean
        unique path types (% of ``max_types``); ``unique_counts`` : approach -> mean count.
    """

    vessel: str
    n_waypoints: int
    normalisation: CampaignNormalisation
    approaches: tuple[str, ...]
    runs: Mapping[str, tuple[RunSummary, ...]]
    hv: Mapping[str, np.ndarray]
    comparisons: tuple[Comparison, ...]
    shares: Mapping[str, SubpathShares]
    unique: Mapping[str, float]
    unique_counts: Mapping[str, float]
    front: str = "archive"
    classifier: str = "run"
    profile: str = "paper"

    @property
    def max_types(self) -> int:
        """The paper's number of possible path types for this plan."""
        return max_path_types(self.n_waypoints)

    def median_run(self, approach: str) -> RunSummary:
        """The run with the median hypervolume (the lower one of the middle two)."""
        hv = self.hv[approach]
        order = np.argsort(hv, kind="stable")
        return self.runs[approach][int(order[(len(order) - 1) // 2])]


def analyse_vessel(data: CampaignData, vessel: str, alpha: float = ALPHA, front: str = "archive",
                   classifier: str = "run", profile: str | None = None) -> VesselResults:
    """The :class:`VesselResults` of ``vessel`` (which must have usable runs).

    front : ``"archive"`` or ``"final-population"``; classifier : the RQ3 classes
    (a profile name or ``"run"``; approaches whose runs lack them get no RQ3
    numbers); profile : the runs made under this profile (default: the only one).
    """
    profile = _one_profile(data, profile)
    approaches = tuple(a for a in data.approaches(vessel, profile))
    runs = {a: data.runs_of(vessel, a, profile) for a in approaches}
    all_runs = [r for a in approaches for r in runs[a]]
    if not all_runs:
        raise ValueError(f"no usable runs of {vessel}")
    sizes = {r.n_waypoints for r in all_runs}
    if len(sizes) != 1:  # pragma: no cover - excluded by the settings check (same plan)
        raise ValueError(f"the {vessel} runs have plans of different sizes: {sorted(sizes)}")
    norm = _normalisation(all_runs, front)
    hv = {a: np.array([norm.hypervolume(r.points_of(front)) for r in runs[a]]) for a in approaches}
    comparisons = tuple(compare(a, hv[a], b, hv[b], alpha) for a, b in PAIRS if a in hv and b in hv)
    n = sizes.pop()
    shares, unique, counts = {}, {}, {}
    for a in approaches:
        types = [r.path_types(front, classifier) for r in runs[a]]
        if any(t is None or not t for t in types):
            continue
        shares[a] = mean_shares([subpath_shares(t) for t in types])
        unique[a] = float(np.mean([unique_path_percentage(t, n) for t in types]))
        counts[a] = float(np.mean([len(set(t)) for t in types]))
    return VesselResults(vessel=vessel, n_waypoints=n, normalisation=norm, approaches=approaches, runs=runs,
                         hv=hv, comparisons=comparisons, shares=shares, unique=unique, unique_counts=counts,
                         front=front, classifier=classifier, profile=profile)


def _normalisation(runs: Sequence[RunSummary], front: str) -> CampaignNormalisation:
    """The hypervolume normalisation of one vessel's runs, as their profile reads them
    (``Profile.hypervolume``, as the runs recorded it): PlatEMO's min-max over the ``front``
    fronts, or the authors' ratio to the largest values of every saved individual."""
    from pytest_wpgen.engine.request import profile_from_settings

    if profile_from_settings(runs[0].settings).hypervolume == "platemo":
        return campaign_normalisation([r.points_of(front) for r in runs])
    lacking = [r.file for r in runs if not r.extremes]
    if lacking:
        raise ValueError(f"{lacking[0]}: made before the largest objectives were kept, so the authors' "
                         f"hypervolume normalisation (ratio to the largest saved values) is unknown")
    largest = [r.extremes.get("saved-parents", r.extremes["all"]) for r in runs]
    return ratio_to_max_normalisation(max(d for d, _ in largest), max(u for _, u in largest))


def _one_profile(data: CampaignData, profile: str | None) -> str:
    if profile is not None:
        return profile
    present = data.profiles
    if len(present) > 1:
        raise ValueError(f"the campaign has runs under several profiles ({', '.join(present)}); name one")
    return present[0] if present else "paper"


def analyse(data: CampaignData, alpha: float = ALPHA, front: str = "archive", classifier: str = "run",
            profile: str | None = None) -> tuple[VesselResults, ...]:
    """:func:`analyse_vessel` for every vessel with usable runs (under ``profile``)."""
    profile = _one_profile(data, profile)
    return tuple(analyse_vessel(data, v, alpha, front, classifier, profile)
                 for v in data.vessels if data.approaches(v, profile))
