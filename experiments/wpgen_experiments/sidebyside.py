"""The paper's figures next to ours, per research question, with a one-line reason per disagreement.

A :class:`Reading` is one set of our numbers: the RQ results of the runs made
under a profile, on that profile's front, classified under a profile's
classifier (the runs' own, or their fronts re-simulated and re-classified
under another profile's).  The tables put the paper's figure first, then each
reading, then the reason when a reading disagrees.  Reasons are written here
from the numbers (p-values, run counts, budgets, the other reading's figure),
so every figure in them comes from the campaign's files.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import paper
from .pathtypes import LEG_CLASSES
from .rq import VesselResults
from .statistics import NO_DIFFERENCE
from .tables import Table, approach_label, vessel_label

__all__ = ["Reading", "AGREEMENT_POINTS", "CLUSTER_GAP", "cluster_edge", "most_unique_types", "ran_to_t_final",
           "rq1_rq2_side_by_side", "rq3_subpaths_side_by_side", "rq3_unique_side_by_side"]

#: Percentage points within which an RQ3 share counts as agreeing with the paper.
AGREEMENT_POINTS = 5.0
#: The reason cell of a row the campaign has no runs for.
NOT_RUN = "not in this campaign"


def _agrees(values) -> str:
    return f"agrees (within {AGREEMENT_POINTS:g} points)" if any(v is not None for _, v in values) else NOT_RUN


@dataclass(frozen=True)
class Reading:
    """Our numbers under one reading: ``label`` (a column), ``results`` (per vessel), ``how`` (one line)."""

    label: str
    results: tuple[VesselResults, ...]
    how: str

    def vessel(self, name: str) -> VesselResults | None:
        return next((vr for vr in self.results if vr.vessel == name), None)


def _design(vr: VesselResults) -> str:
    runs = [r for a in vr.approaches for r in vr.runs[a]]
    per = min(len(vr.runs[a]) for a in vr.approaches)
    budget = runs[0].budget if runs else 0
    return f"{per} runs × {budget:,} evaluations (paper {paper.RUNS} × {paper.BUDGET:,})"


def _verdict(best: str | None, strength: str | None) -> str:
    return NO_DIFFERENCE if best is None else f"{approach_label(best)}, {strength}"


def _pct(value: float | None) -> str:
    return "–" if value is None else f"{value:.2f}%"


# ---- RQ1 / RQ2 ----------------------------------------------------------------------------------------
#: The share of a vessel's largest fit_unstable by which two groups of its runs must lie apart
#: for the upper group to count as a cluster of its own (:func:`cluster_edge`).
CLUSTER_GAP = 0.25


def _largest_per_run(vr: VesselResults, approach: str) -> list[float]:
    """The largest fit_unstable on the front (``vr.front``) of each of ``vr``'s runs of ``approach``."""
    return [max((c.unstable for c in r.front_of(vr.front)), default=-np.inf) for r in vr.runs.get(approach, ())]


def cluster_edge(largest: Sequence[float]) -> float | None:
    """The lower edge of the upper cluster of ``largest`` (runs' largest fit_unstable), or ``None``.

    Sorted, the values split at their widest gap when that gap exceeds :data:`CLUSTER_GAP` of the
    largest value; the edge is then the smallest value above the gap.  Values that are not finite
    (a run without a front) take no part.
    """
    values = np.sort(np.asarray([u for u in largest if np.isfinite(u)], dtype=float))
    if values.size < 2:
        return None
    gaps = np.diff(values)
    widest = int(np.argmax(gaps))
    return float(values[widest + 1]) if gaps[widest] > CLUSTER_GAP * abs(values[-1]) else None


def _cluster_evidence(vr: VesselResults, a: str, b: str) -> str:
    """The runs of ``a`` and ``b`` in the upper cluster of fit_unstable, when their shares differ.

    Each run's front has a largest fit_unstable; :func:`cluster_edge` splits these values, over
    every run of the vessel, at a wide gap.  The cases of the runs above it span most of the
    normalised fit_unstable axis, so their hypervolume lies far above the others', and a comparison
    of two approaches can turn on how many of their runs are in it: on the AUVs under the paper
    profile, the runs that found a plan on which the vehicle never reaches WP2.
    """
    largest = {x: _largest_per_run(vr, x) for x in vr.approaches}
    values = [u for per_run in largest.values() for u in per_run]
    edge = cluster_edge(values)
    if edge is None:
        return ""
    (ka, na), (kb, nb) = ((sum(u >= edge for u in largest[x]), len(largest[x])) for x in (a, b))
    if ka * nb == kb * na:
        return ""
    top = max(values)
    span = f"{edge:.2f}" if f"{edge:.2f}" == f"{top:.2f}" else f"{edge:.2f} to {top:.2f}"
    return (f"; fronts in the upper cluster of fit_unstable ({span}): "
            f"{approach_label(a)} {ka} of {na}, {approach_label(b)} {kb} of {nb}")


def _runs_of(vr: VesselResults | None, approach: str) -> int:
    """How many usable runs of ``approach`` a reading's vessel has (0 without them)."""
    return 0 if vr is None else len(vr.runs.get(approach, ()))


def rq1_rq2_side_by_side(readings: Sequence[Reading], counts: bool = False) -> Table:
    """Per vessel and pair: the paper's verdict, ours under each reading, the reason for a disagreement.

    A reason also says how many runs of each approach are in the upper cluster of fit_unstable
    (:func:`cluster_edge`) when those shares differ.  ``counts``: each reading's verdict is
    followed by the runs of A and B it rests on (a reading of a partial campaign), and a pair
    a reading cannot compare (an approach without runs) says so in the reason."""
    rows, csv_rows = [], []
    for (vessel, a, b), (p_best, p_strength) in paper.RQ1_RQ2.items():
        cells, reasons, raw = [], [], []
        for reading in readings:
            vr = reading.vessel(vessel)
            c = None if vr is None else next((c for c in vr.comparisons if (c.a, c.b) == (a, b)), None)
            if counts:
                n_a, n_b = _runs_of(vr, a), _runs_of(vr, b)
            if c is None:
                cells.append("–")
                raw.extend(["", "", ""])
                if counts:
                    cells.append(f"{n_a}/{n_b}")
                    raw.extend([n_a, n_b])
                    if n_a or n_b:
                        reasons.append(f"{reading.label}: not compared ({approach_label(a)} {n_a} runs, "
                                       f"{approach_label(b)} {n_b} runs)")
                continue
            cells.append(_verdict(c.best, c.strength))
            raw.extend([c.best or NO_DIFFERENCE, c.strength or NO_DIFFERENCE, c.p_value])
            if counts:
                cells.append(f"{c.n_a}/{c.n_b}")
                raw.extend([c.n_a, c.n_b])
            if (c.best, c.strength) == (p_best, p_strength):
                continue
            if c.best is None:
                why = f"not significant here (p = {c.p_value:.2g}; {_design(vr)})"
            elif p_best is None:
                why = (f"significant here (p = {c.p_value:.2g}, Â12 = {c.a12:.2f}) where the paper found no "
                       f"difference; {_design(vr)}")
            elif c.best != p_best:
                why = (f"the other approach wins here (median HV {c.median_a:.3f} vs {c.median_b:.3f}, "
                       f"p = {c.p_value:.2g})")
            else:
                why = f"same winner, strength {c.strength} (Â12 = {c.a12:.2f})"
            reasons.append(f"{reading.label}: {why}{_cluster_evidence(vr, a, b)}")
        verdicts = cells[::2] if counts else cells
        verdict = "; ".join(reasons) or ("agrees" if any(c != "–" for c in verdicts) else NOT_RUN)
        rows.append((vessel_label(vessel), approach_label(a), approach_label(b), _verdict(p_best, p_strength),
                     *cells, verdict))
        csv_rows.append((vessel, a, b, p_best or NO_DIFFERENCE, p_strength or NO_DIFFERENCE, *raw,
                         "; ".join(reasons)))
    keys = ("best", "strength", "p_value") + (("runs_a", "runs_b") if counts else ())
    return Table(
        name="paper_rq1_rq2",
        title="RQ1 and RQ2 side by side: the paper's verdicts and ours",
        columns=("AV", "A", "B", "Paper", *(c for r in readings for c in ((r.label, f"{r.label} runs A/B")
                                                                         if counts else (r.label,))),
                 "Reason for a disagreement"),
        rows=tuple(rows),
        csv_columns=("vessel", "a", "b", "paper_best", "paper_strength",
                     *(f"{r.label} {k}" for r in readings for k in keys), "reason"),
        csv_rows=tuple(csv_rows),
        notes=("Fronts in the upper cluster of fit_unstable: a vessel's runs, by the largest fit_unstable on "
               f"their front, split at the widest gap when it exceeds {CLUSTER_GAP:.0%} of the largest (the "
               "upper group's range is given, or its one value); that group's cases span most of the "
               "normalised fit_unstable axis, so its runs' hypervolume is far above the others'.",
               *((f"Runs A/B: the usable runs of A and of B a reading's verdict rests on (the paper: "
                  f"{paper.RUNS} and {paper.RUNS}); a verdict needs runs of both.",) if counts else ()),
               *(f"{r.label}: {r.how}." for r in readings)),
    )


# ---- RQ3 ----------------------------------------------------------------------------------------------
def _share(vr: VesselResults | None, approach: str, cls: str) -> float | None:
    if vr is None or approach not in vr.shares:
        return None
    return float(getattr(vr.shares[approach], cls))


def _rq3_reason(values: Sequence[tuple[Reading, float | None]], target: float, vr_of, unit: str) -> str:
    """One line: which readings are off by more than AGREEMENT_POINTS and what tells them apart."""
    present = [(r, v) for r, v in values if v is not None]
    off = [(r, v) for r, v in present if abs(v - target) > AGREEMENT_POINTS]
    if not off:
        return ""
    close = [r for r, v in present if abs(v - target) <= AGREEMENT_POINTS]
    shown = ", ".join(f"{r.label} {v:.1f}{unit}" for r, v in off)
    if close:
        within = ", ".join(r.label for r in close)
        return (f"{shown} vs {target:.1f}{unit}; within {AGREEMENT_POINTS:g} points: {within} "
                f"({close[0].how}) -- a reading that agrees, not a cause shown")
    return f"{shown} vs {target:.1f}{unit}; no reading agrees; {_design(vr_of(off[0][0]))}"


def _off(values, target: float, above: bool):
    """The ``(reading, value)`` pairs more than AGREEMENT_POINTS above (or below) ``target``."""
    for reading, value in values:
        if value is not None and (value - target if above else target - value) > AGREEMENT_POINTS:
            yield reading, value


def ran_to_t_final(vr: VesselResults, approach: str) -> tuple[int, int, float] | None:
    """``(missing, until_t_final, t_final)`` over the front members of ``vr``'s runs of ``approach``
    (its front and classifier): how many miss a waypoint, how many of those ran until the
    vessel's T_final (s; their samples span it: they neither diverged nor stopped early), and
    T_final.  Whether more time would bring them to the waypoint is not in the files (for the
    full campaign, ``experiments/scripts/rq3_simulation.py`` measures it).  None without such members
    or without the settings that say T_final and the step."""
    missing = until_t_final = 0
    t_final = None
    for run in vr.runs.get(approach, ()):
        types = run.path_types(vr.front, vr.classifier)
        h, t_final = run.settings.get("vessel_h"), run.settings.get("vessel_t_final")
        if types is None or not h or not t_final:
            return None
        for member, classes in zip(run.front_of(vr.front), types):
            if "missing" in classes:
                missing += 1
                until_t_final += sum(member.leg_counts) * h >= t_final
    return (missing, until_t_final, float(t_final)) if missing else None


def _missing_evidence(readings: Sequence[Reading], values, target: float, vessel: str, approach: str) -> str:
    """Where a reading's missing share above the paper's comes from: members that ran until T_final."""
    for reading, _ in _off(values, target, above=True):
        counts = ran_to_t_final(reading.vessel(vessel), approach)
        if counts is not None:
            missing, until_t_final, t_final = counts
            return (f"{reading.label}: {until_t_final} of the {missing} front members that miss a waypoint ran "
                    f"until T_final = {t_final:g} s without reaching it (a diverged case is never on a front)")
    return ""


def _rq3_cells(values, vessel: str, approach: str, counts: bool, fmt) -> tuple[list[str], list]:
    """Each reading's formatted value (and, with ``counts``, the runs it is the mean of) and the raw ones."""
    cells, raw = [], []
    for r, v in values:
        cells.append(fmt(v))
        raw.append("" if v is None else v)
        if counts:
            n = _runs_of(r.vessel(vessel), approach) if v is not None else 0
            cells.append(str(n))
            raw.append(n)
    return cells, raw


def _rq3_columns(readings: Sequence[Reading], counts: bool) -> tuple[str, ...]:
    if not counts:
        return tuple(r.label for r in readings)
    return tuple(c for r in readings for c in (r.label, f"{r.label} runs"))


def rq3_subpaths_side_by_side(readings: Sequence[Reading], counts: bool = False) -> Table:
    """Per vessel, approach and class: the paper's % of sub-paths on the fronts, ours, the reason.

    A missing share above the paper's also says how many of the front members that miss a
    waypoint ran until the vessel's T_final (:func:`ran_to_t_final`).  ``counts``: each reading's
    share is followed by the number of runs it is the mean of."""
    rows, csv_rows = [], []
    for (vessel, approach, cls), target in paper.RQ3_SUBPATHS.items():
        values = [(r, _share(r.vessel(vessel), approach, cls)) for r in readings]
        reason = _rq3_reason(values, target, lambda r: r.vessel(vessel), "%")
        if reason and cls == "missing":
            reason = "; ".join(filter(None, [reason, _missing_evidence(readings, values, target, vessel, approach)]))
        first = cls == LEG_CLASSES[0]
        cells, raw = _rq3_cells(values, vessel, approach, counts, _pct)
        rows.append((vessel_label(vessel) if first and approach == "seed" else "",
                     approach_label(approach) if first else "", cls.capitalize(), _pct(target),
                     *cells, reason or _agrees(values)))
        csv_rows.append((vessel, approach, cls, target, *raw, reason))
    return Table(
        name="paper_rq3_subpaths",
        title="RQ3 side by side: % of stable, unstable and missing sub-paths on the Pareto fronts",
        columns=("AV", "Approach", "Type", "Paper", *_rq3_columns(readings, counts), "Reason for a disagreement"),
        rows=tuple(rows),
        csv_columns=("vessel", "approach", "type", "paper", *_rq3_columns(readings, counts), "reason"),
        csv_rows=tuple(csv_rows),
        notes=(f"A share agrees when it is within {AGREEMENT_POINTS:g} percentage points of the paper's.",
               *((f"Runs: the usable runs a reading's share is the mean of (the paper: {paper.RUNS}).",)
                 if counts else ()),
               *(f"{r.label}: {r.how}." for r in readings)),
    )


def most_unique_types(vr: VesselResults, approach: str) -> tuple[float, float] | None:
    """``(members, percentage)``: the mean number of members on ``vr``'s fronts of ``approach``
    and the largest mean % of unique path types fronts of those sizes can show (one type per
    member, as a share of the paper's number of types).  None without runs."""
    runs = vr.runs.get(approach, ())
    if not runs:
        return None
    members = float(np.mean([len(r.front_of(vr.front)) for r in runs]))
    return members, 100.0 * members / vr.max_types


def _front_size_evidence(readings: Sequence[Reading], values, target: float, vessel: str, approach: str) -> str:
    """Why a reading's unique share is below the paper's: its fronts cannot hold that many types."""
    for reading, _ in _off(values, target, above=False):
        bound = most_unique_types(reading.vessel(vessel), approach)
        if bound is not None and bound[1] < target:
            members, most = bound
            return (f"{reading.label}: its fronts hold {members:.1f} members on average, so at most {most:.1f}% "
                    f"(the paper's figure counts more solutions than such a front holds)")
    return ""


def rq3_unique_side_by_side(readings: Sequence[Reading], counts: bool = False) -> Table:
    """Per vessel and approach: the paper's mean % of unique path types on a front, ours, the reason.

    A share below the paper's also says when the reading's fronts are too small to show the
    paper's share at all (:func:`most_unique_types`).  ``counts``: each reading's share is
    followed by the number of runs it is the mean of."""
    rows, csv_rows = [], []
    for (vessel, approach), target in paper.RQ3_UNIQUE.items():
        values = []
        for r in readings:
            vr = r.vessel(vessel)
            values.append((r, None if vr is None or approach not in vr.unique else float(vr.unique[approach])))
        reason = _rq3_reason(values, target, lambda r: r.vessel(vessel), "%")
        if reason:
            reason = "; ".join(filter(None, [reason, _front_size_evidence(readings, values, target, vessel,
                                                                          approach)]))
        cells, raw = _rq3_cells(values, vessel, approach, counts, _pct)
        rows.append((vessel_label(vessel) if approach == "seed" else "", approach_label(approach), _pct(target),
                     *cells, reason or _agrees(values)))
        csv_rows.append((vessel, approach, target, *raw, reason))
    return Table(
        name="paper_rq3_unique_paths",
        title="RQ3 side by side: mean % of unique path types on a Pareto front",
        columns=("AV", "Approach", "Paper", *_rq3_columns(readings, counts), "Reason for a disagreement"),
        rows=tuple(rows),
        csv_columns=("vessel", "approach", "paper", *_rq3_columns(readings, counts), "reason"),
        csv_rows=tuple(csv_rows),
        notes=("A population of 10 holds at most 10 path types: PlatEMO's final-population front can show at "
               "most 10 of the 40 (N = 6) or 74 (N = 7) possible types.",
               *((f"Runs: the usable runs a reading's share is the mean of (the paper: {paper.RUNS}).",)
                 if counts else ()),
               *(f"{r.label}: {r.how}." for r in readings)),
    )
