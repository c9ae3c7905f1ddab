"""The campaign's tables, as Markdown (for people) and CSV (for tools).

* :func:`rq1_rq2_table` — the paper's Table "RQ1 and RQ2": per vessel the six
  pairs (A, B), the significantly better approach or ND, and the strength of Â12,
  followed by the numbers behind them (p, Â12, runs, median HV);
* :func:`rq3_subpath_table` — percentage of stable / unstable / missing
  sub-paths over the Pareto fronts (mean over runs), approaches x types by vessels;
* :func:`rq3_unique_table` — mean percentage of unique path types out of
  ``2**(N-1) + 2*(N-2)``;
* :func:`hypervolume_table` — HV distribution per vessel and approach;
* :func:`runs_table` — one row per run (file, seed, HV, front size).

Tables are :class:`Table` values; :func:`to_markdown` and :func:`to_csv` render them.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pytest_wpgen.engine import approaches
from .pathtypes import LEG_CLASSES
from .rq import APPROACH_ORDER, VesselResults
from .statistics import NO_DIFFERENCE

__all__ = ["APPROACH_LABELS", "VESSEL_LABELS", "Table", "to_markdown", "to_csv", "rq1_rq2_table",
           "rq3_subpath_table", "rq3_unique_table", "hypervolume_table", "runs_table", "approach_label",
           "vessel_label"]

#: The paper's names of the approaches.
APPROACH_LABELS = {name: approaches.label(name) for name in approaches.names()}
#: Display names of the vessels.
VESSEL_LABELS = {"mariner": "Mariner", "remus100": "Remus100", "npsauv": "NPSAUV"}


def approach_label(name: str) -> str:
    """``"WPgen_seed"``, ..., ``"RS"``; unknown names unchanged."""
    return approaches.label(name)


def vessel_label(name: str) -> str:
    """``"Mariner"``, ``"Remus100"``, ``"NPSAUV"``; unknown names unchanged."""
    return VESSEL_LABELS.get(name, name)


@dataclass(frozen=True)
class Table:
    """A table in two renderings.

    name : file stem (``rq1_rq2`` -> ``rq1_rq2.md``, ``rq1_rq2.csv``).
    columns / rows : the Markdown header and formatted cells.
    csv_columns / csv_rows : machine-readable header and raw values (numbers unformatted).
    notes : sentences printed under the Markdown table.
    """

    name: str
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    csv_columns: tuple[str, ...]
    csv_rows: tuple[tuple[Any, ...], ...]
    notes: tuple[str, ...] = ()


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def to_markdown(table: Table, heading_level: int = 3) -> str:
    """GitHub-flavoured Markdown: a heading, the table, then its notes."""
    lines = [f"{'#' * heading_level} {table.title}", ""]
    lines.append("| " + " | ".join(_md_cell(c) for c in table.columns) + " |")
    lines.append("|" + "|".join(" --- " for _ in table.columns) + "|")
    for row in table.rows:
        lines.append("| " + " | ".join(_md_cell(c) for c in row) + " |")
    if table.notes:
        lines.append("")
        lines.extend(table.notes)
    return "\n".join(lines) + "\n"


def to_csv(table: Table) -> str:
    """RFC 4180 CSV of ``csv_columns`` / ``csv_rows`` (floats with repr precision, nan as empty)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(table.csv_columns)
    for row in table.csv_rows:
        writer.writerow(["" if isinstance(v, float) and math.isnan(v) else v for v in row])
    return buf.getvalue()


def _pct(value: float) -> str:
    return "0" if value == 0.0 else f"{value:.2f}%"


def _p(value: float) -> str:
    return f"{value:.2g}" if value < 0.001 else f"{value:.3f}"


# ---- RQ1 / RQ2 -------------------------------------------------------------------------------
def rq1_rq2_table(results: Sequence[VesselResults], alpha: float) -> Table:
    """The paper's RQ1/RQ2 table: AV, A, B, best approach, strength (+ p, Â12, n, median HV)."""
    rows, csv_rows = [], []
    for vr in results:
        first = True
        for c in vr.comparisons:
            rows.append((vessel_label(vr.vessel) if first else "", approach_label(c.a), approach_label(c.b),
                         approach_label(c.best) if c.best else NO_DIFFERENCE, c.strength_label,
                         _p(c.p_value), f"{c.a12:.3f}", f"{c.n_a}/{c.n_b}",
                         f"{c.median_a:.4f} / {c.median_b:.4f}"))
            csv_rows.append((vr.vessel, c.a, c.b, c.best or NO_DIFFERENCE, c.strength or NO_DIFFERENCE,
                             c.p_value, c.a12, c.u, c.n_a, c.n_b, c.median_a, c.median_b, c.alpha))
            first = False
    return Table(
        name="rq1_rq2",
        title="RQ1 and RQ2 — statistical comparison of the approaches in terms of HV",
        columns=("AV", "A", "B", "Best approach", "Strength", "p-value", "Â12", "runs A/B", "median HV A / B"),
        rows=tuple(rows),
        csv_columns=("vessel", "a", "b", "best", "strength", "p_value", "a12", "u_statistic", "n_a", "n_b",
                     "median_hv_a", "median_hv_b", "alpha"),
        csv_rows=tuple(csv_rows),
        notes=(f"Two-sided Mann–Whitney U test at α = {alpha}; ND = no significant difference (p ≥ α). "
               "Best approach: the significantly better of A and B (Â12 > 0.5: A, Â12 < 0.5: B). Strength: "
               "Vargha–Delaney Â12 magnitude — negligible (0.44, 0.56), small (0.34, 0.44] ∪ [0.56, 0.64), "
               "medium (0.29, 0.34] ∪ [0.64, 0.71), large [0, 0.29] ∪ [0.71, 1].",),
    )


# ---- RQ3 -----------------------------------------------------------------------------------------
def _approaches(results: Sequence[VesselResults]) -> list[str]:
    present = {a for vr in results for a in vr.approaches}
    return [a for a in APPROACH_ORDER if a in present] + sorted(present - set(APPROACH_ORDER))


def rq3_subpath_table(results: Sequence[VesselResults]) -> Table:
    """Mean % of stable / unstable / missing sub-paths over the fronts: approach x type by vessel."""
    vessels = [vr.vessel for vr in results]
    by_vessel = {vr.vessel: vr for vr in results}
    rows, csv_rows = [], []
    for a in _approaches(results):
        for k, cls in enumerate(LEG_CLASSES):
            cells = []
            for v in vessels:
                vr = by_vessel[v]
                if a in vr.shares:
                    value = getattr(vr.shares[a], cls)
                    cells.append(_pct(value))
                    csv_rows.append((a, cls, v, value, len(vr.runs[a])))
                else:
                    cells.append("–")
            rows.append((approach_label(a) if k == 0 else "", cls.capitalize(), *cells))
    return Table(
        name="rq3_subpaths",
        title="RQ3 — percentage of stable, unstable and missing sub-paths over all solutions on a Pareto front "
              "(mean over runs)",
        columns=("Approach", "Type of path", *(vessel_label(v) for v in vessels)),
        rows=tuple(rows),
        csv_columns=("approach", "type", "vessel", "percent", "n_runs"),
        csv_rows=tuple(csv_rows),
        notes=("Per run: the share of each class among the N−1 sub-paths of every solution on the run's Pareto "
               "front; then the mean over the runs of the approach. RS rows are an addition to the paper's table.",),
    )


def rq3_unique_table(results: Sequence[VesselResults]) -> Table:
    """Mean % of unique path types on the fronts out of 2^(N−1) + 2(N−2): approach by vessel."""
    vessels = [vr.vessel for vr in results]
    by_vessel = {vr.vessel: vr for vr in results}
    rows, csv_rows = [], []
    for a in _approaches(results):
        cells = []
        for v in vessels:
            vr = by_vessel[v]
            if a in vr.unique:
                cells.append(_pct(vr.unique[a]))
                csv_rows.append((a, v, vr.unique[a], vr.unique_counts[a], vr.max_types, vr.n_waypoints,
                                 len(vr.runs[a])))
            else:
                cells.append("–")
        rows.append((approach_label(a), *cells))
    maxima = ", ".join(f"{vessel_label(vr.vessel)} N = {vr.n_waypoints}: {vr.max_types}" for vr in results)
    return Table(
        name="rq3_unique_paths",
        title="RQ3 — mean percentage of unique full paths among the solutions on a Pareto front",
        columns=("Approach", *(vessel_label(v) for v in vessels)),
        rows=tuple(rows),
        csv_columns=("approach", "vessel", "percent_unique", "mean_unique_types", "max_types", "n_waypoints",
                     "n_runs"),
        csv_rows=tuple(csv_rows),
        notes=(f"Per run: distinct path types (tuples of sub-path classes) on the front divided by the paper's "
               f"2^(N−1) + 2(N−2) possible types ({maxima}); then the mean over runs.",),
    )


# ---- hypervolume ----------------------------------------------------------------------------
def hypervolume_table(results: Sequence[VesselResults]) -> Table:
    """HV per vessel and approach: runs, median, IQR, mean, standard deviation, min, max."""
    rows, csv_rows = [], []
    for vr in results:
        first = True
        for a in vr.approaches:
            hv = vr.hv[a]
            q1, med, q3 = np.percentile(hv, [25, 50, 75])
            sd = float(np.std(hv, ddof=1)) if hv.size > 1 else float("nan")
            rows.append((vessel_label(vr.vessel) if first else "", approach_label(a), str(hv.size), f"{med:.4f}",
                         f"{q3 - q1:.4f}", f"{hv.mean():.4f}", "–" if math.isnan(sd) else f"{sd:.4f}",
                         f"{hv.min():.4f}", f"{hv.max():.4f}"))
            csv_rows.append((vr.vessel, a, hv.size, float(med), float(q3 - q1), float(hv.mean()), sd,
                             float(hv.min()), float(hv.max())))
            first = False
    return Table(
        name="hypervolume",
        title="Hypervolume per vessel and approach",
        columns=("AV", "Approach", "runs", "median", "IQR", "mean", "sd", "min", "max"),
        rows=tuple(rows),
        csv_columns=("vessel", "approach", "n_runs", "median", "iqr", "mean", "sd", "min", "max"),
        csv_rows=tuple(csv_rows),
        notes=("Exact 2-D hypervolume of each run's Pareto front of (fit_distWPs, −fit_unstable), both "
               "normalised by the ideal and nadir over the fronts of all runs and approaches of the vessel and "
               "scaled by 1.1 (PlatEMO); reference point (1, 1); HV ∈ [0, 1], larger is better.",),
    )


def _wall(seconds: float, searches: int) -> str:
    if math.isnan(seconds):
        return "–"
    return f"{seconds:.1f}" if searches == 1 else f"{seconds:.1f} ({searches} together)"


def runs_table(results: Sequence[VesselResults]) -> Table:
    """One row per usable run: vessel, approach, run, seed, HV, front size, diverged cases, wall time, file."""
    csv_rows = []
    for vr in results:
        for a in vr.approaches:
            for run, hv in zip(vr.runs[a], vr.hv[a]):
                csv_rows.append((vr.vessel, a, "" if run.run is None else run.run, run.seed, float(hv),
                                 len(run.front), run.n_diverged, run.n_cases, run.wall, run.file, run.searches))
    rows = tuple((vessel_label(r[0]), approach_label(r[1]), str(r[2]), str(r[3]), f"{r[4]:.4f}", str(r[5]),
                  str(r[6]), _wall(r[8], r[10]), r[9]) for r in csv_rows)
    return Table(
        name="runs",
        title="Every run (wall time: of the search, or of the searches that ran together in one batch)",
        columns=("AV", "Approach", "run", "seed", "HV", "front size", "diverged", "wall (s)", "file"),
        rows=rows,
        csv_columns=("vessel", "approach", "run", "seed", "hv", "front_size", "n_diverged", "n_evaluations",
                     "wall_s", "file", "searches_together"),
        csv_rows=tuple(csv_rows),
    )
