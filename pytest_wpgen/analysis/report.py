"""``wpgen report``: the tables and plots of a campaign folder, from its result files alone.

:func:`write_report` reads the folder (:func:`~pytest_wpgen.analysis.results.load_campaign`
keeps what is usable and says what it skipped and why), computes the RQ1-RQ3
numbers (:mod:`~pytest_wpgen.analysis.rq`) and writes::

    <out>/report.md                   everything below in one page, with the skipped files
    <out>/tables/<name>.md, .csv      rq1_rq2, rq3_subpaths, rq3_unique_paths, hypervolume, runs
    <out>/plots/hv_boxplots.png       HV per approach, a panel per vessel
    <out>/plots/front_<vessel>.png    the median-HV run's front of each approach
    <out>/plots/paths_<vessel>.png    a typical stable / unstable / missing case, re-simulated

``out`` defaults to ``<folder>/report`` (never read back as input).
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..files import atomic_write_text
from .pathtypes import PATH_CATEGORIES, short_path_type, typical_case
from .results import CampaignData, Skipped, load_campaign
from .rq import VesselResults, analyse
from .statistics import ALPHA
from .tables import (Table, approach_label, hypervolume_table, rq1_rq2_table, rq3_subpath_table, rq3_unique_table,
                     runs_table, to_csv, to_markdown, vessel_label)

__all__ = ["ReportSummary", "write_report", "DEFAULT_REPORT_DIR"]

#: Sub-folder of the campaign folder that receives the report by default.
DEFAULT_REPORT_DIR = "report"


@dataclass(frozen=True)
class ReportSummary:
    """What :func:`write_report` did.

    used : number of usable runs; skipped : files not used, with reasons.
    notes : other things a reader should know (vessels without plots, ...).
    written : every file written.
    """

    folder: Path
    out: Path
    used: int
    skipped: tuple[Skipped, ...]
    notes: tuple[str, ...] = ()
    written: tuple[Path, ...] = field(default_factory=tuple)

    def headline(self) -> str:
        """One line: runs used, files skipped, where the report is."""
        return (f"report of {self.folder}: {self.used} runs used, {len(self.skipped)} files skipped; "
                f"see {self.out / 'report.md'}")

    def skipped_lines(self) -> list[str]:
        """``"<file>: <reason>"`` per skipped file, then the notes."""
        return [f"{s.file}: {s.reason}" for s in self.skipped] + list(self.notes)


# ---- re-simulating cases ----------------------------------------------------------------
def _vessel_for(name: str, settings: dict[str, Any]):
    """The vessel with the navigation the runs used; raises ValueError when it cannot be rebuilt."""
    from .. import vessels

    vessel = vessels.get(name)
    saved = settings.get("navigation")
    if isinstance(saved, dict) and dataclasses.is_dataclass(vessel.navigation):
        current = json.loads(json.dumps(dataclasses.asdict(vessel.navigation), default=repr))
        if current != saved:
            try:
                vessel = vessel.with_navigation(**saved)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"cannot rebuild the navigation the {name} runs used ({exc})") from None
    return vessel


def _typical_paths(vr: VesselResults, path: Path) -> tuple[Path | None, list[str]]:
    from ..oracles.classify import ClassifierSettings, classify_trajectory

    notes: list[str] = []
    first = next(iter(vr.runs[a][0] for a in vr.approaches))
    try:
        vessel = _vessel_for(vr.vessel, dict(first.settings))
    except ValueError as exc:
        return None, [f"{vr.vessel}: no path pictures: {exc}"]
    classifier_data = first.settings.get("classifier")
    classifier = ClassifierSettings.from_dict(classifier_data) if isinstance(classifier_data, dict) \
        else ClassifierSettings()
    cases = [c for a in vr.approaches for run in vr.runs[a] for c in run.front]
    chosen = {cat: typical_case(cases, cat) for cat in PATH_CATEGORIES}
    trajectories = {}
    for cat, case in chosen.items():
        if case is None:
            notes.append(f"{vr.vessel}: no {cat} case on any Pareto front")
            continue
        try:
            traj = vessel.simulate(case.waypoints)
        except Exception as exc:  # noqa: BLE001 -- a picture must not stop the report
            notes.append(f"{vr.vessel}: re-simulating the {cat} case failed ({type(exc).__name__}: {exc})")
            continue
        again = classify_trajectory(traj, classifier)
        if tuple(again) != tuple(case.leg_classes):
            notes.append(f"{vr.vessel}: the re-simulated {cat} case classifies as {short_path_type(again)}, "
                         f"stored {short_path_type(case.leg_classes)} (the simulator changed since the run?)")
        trajectories[cat] = traj
    from .plots import plot_typical_paths

    written = plot_typical_paths(chosen, trajectories, path, plan=first.plan.array,
                                 title=f"{vessel_label(vr.vessel)}: typical paths on the Pareto fronts")
    return written, notes


# ---- the Markdown page ---------------------------------------------------------------------
def _campaign_section(data: CampaignData) -> list[str]:
    lines = ["## Campaign", ""]
    manifest = data.manifest
    if manifest:
        spec = manifest.get("spec", {})
        lines.append(f"- spec: vessels {', '.join(spec.get('vessels', []))}; approaches "
                     f"{', '.join(spec.get('approaches', []))}; {spec.get('runs')} runs; budget "
                     f"{spec.get('budget')} simulations; population {spec.get('pop_size')}; base seed "
                     f"{spec.get('seed')}")
        commands = [s.get("command") for s in manifest.get("sessions", []) if s.get("command")]
        if commands:
            lines.append(f"- command: `{' '.join(commands[-1])}`")
        sessions = manifest.get("sessions", [])
        walls = [s.get("wall") for s in sessions if isinstance(s.get("wall"), (int, float))]
        if sessions:
            open_sessions = sum("finished" not in s for s in sessions)
            lines.append(f"- sessions: {len(sessions)} (wall time {sum(walls):.0f} s in the finished ones"
                         + (f"; {open_sessions} still running or killed" if open_sessions else "")
                         + f"; backends {', '.join(sorted({str(s.get('backend')) for s in sessions}))})")
        versions = manifest.get("versions", {})
        if versions:
            lines.append("- versions: " + ", ".join(f"{k} {v}" for k, v in versions.items()))
        lines.append(f"- seeds: {manifest.get('seed_rule', '')}")
        tasks = [t for t in manifest.get("tasks", []) if isinstance(t, dict) and isinstance(t.get("file"), str)]
        absent = [t["file"] for t in tasks if not (data.folder / t["file"]).exists()]
        lines.append(f"- tasks: {len(tasks)} in the manifest, {len(tasks) - len(absent)} with a result file"
                     + (f", {len(absent)} without (not run yet, interrupted or failed; rerun the experiment "
                        f"command to complete them)" if absent else ""))
    else:
        lines.append("- no manifest.json: the runs are whatever result files the folder holds")
    lines += ["", "Usable runs per vessel and approach:", ""]
    approaches = data.approaches()
    lines.append("| AV | " + " | ".join(approach_label(a) for a in approaches) + " |")
    lines.append("|" + "|".join(" --- " for _ in range(len(approaches) + 1)) + "|")
    for v in data.vessels:
        lines.append(f"| {vessel_label(v)} | " + " | ".join(str(len(data.runs_of(v, a))) for a in approaches) + " |")
    lines.append("")
    if data.skipped:
        lines.append(f"Skipped {len(data.skipped)} file(s):")
        lines.append("")
        lines.extend(f"- `{s.file}`: {s.reason}" for s in data.skipped)
    else:
        lines.append("Skipped files: none.")
    lines.append("")
    return lines


def _normalisation_lines(results: Sequence[VesselResults]) -> list[str]:
    lines = ["Normalisation per vessel (minimisation form f = (fit_distWPs, −fit_unstable); ideal and nadir "
             "over the fronts of all runs and approaches):", ""]
    for vr in results:
        n = vr.normalisation
        ref = n.reference_objectives
        lines.append(f"- {vessel_label(vr.vessel)}: ideal ({n.ideal[0]:.2f} m, {n.ideal[1]:.5f}), nadir "
                     f"({n.nadir[0]:.2f} m, {n.nadir[1]:.5f}); reference point ({ref[0]:.2f} m, {ref[1]:.5f}) "
                     f"= (1, 1) normalised")
    lines.append("")
    return lines


def _markdown(data: CampaignData, results: Sequence[VesselResults], tables: dict[str, Table],
              plots: dict[str, Path], out: Path, notes: Sequence[str]) -> str:
    def rel(p: Path) -> str:
        return os.path.relpath(p, out).replace(os.sep, "/")

    lines = ["# WPgen campaign report", "",
             f"Generated by `wpgen report` from the result files in `{data.folder}`.", ""]
    lines += _campaign_section(data)
    lines += ["## Hypervolume", "",
              "Each run's quality is the exact hypervolume of its Pareto front (non-diverged, non-dominated "
              "cases) in the plane (fit_distWPs, −fit_unstable), both minimised. Objectives are min–max "
              "normalised with one ideal and one nadir per vessel, taken over the fronts of all runs and all "
              "approaches of that vessel, and scaled by 1.1 as PlatEMO does; the reference point is (1, 1) in "
              "normalised space, so every front point counts and HV ∈ [0, 1]. Larger is better.", ""]
    lines += _normalisation_lines(results)
    lines.append(to_markdown(tables["hypervolume"]))
    if "hv_boxplots" in plots:
        lines += [f"![HV boxplots]({rel(plots['hv_boxplots'])})", ""]
    lines += ["## RQ1 and RQ2", "", to_markdown(tables["rq1_rq2"])]
    lines += ["## RQ3", "", to_markdown(tables["rq3_subpaths"]), to_markdown(tables["rq3_unique_paths"])]
    for vr in results:
        for kind, caption in (("front", "example fronts"), ("paths", "typical paths")):
            key = f"{kind}_{vr.vessel}"
            if key in plots:
                lines += [f"![{vessel_label(vr.vessel)} {caption}]({rel(plots[key])})", ""]
    if notes:
        lines += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    lines += ["## Files", "", "Tables as Markdown and CSV in `tables/`: "
              + ", ".join(f"`{t.name}`" for t in tables.values()) + " (`runs` lists every run with its HV).", ""]
    return "\n".join(lines)


# ---- the entry point ----------------------------------------------------------------------
def write_report(folder: str | os.PathLike, out: str | os.PathLike | None = None, alpha: float = ALPHA,
                 plots: bool = True) -> ReportSummary:
    """Read ``folder``, write the tables (and plots) to ``out``; returns a :class:`ReportSummary`.

    Raises ``ValueError`` when the folder has no usable run at all (the message
    names the first skipped files and why).
    """
    folder = Path(folder)
    out = folder / DEFAULT_REPORT_DIR if out is None else Path(out)
    data = load_campaign(folder, exclude=[out])
    if not data.runs:
        why = "; ".join(f"{s.file}: {s.reason}" for s in data.skipped[:3])
        raise ValueError(f"no usable search result in {folder}" + (f" ({why}{'; ...' if len(data.skipped) > 3 else ''})"
                                                                   if why else ""))
    results = analyse(data, alpha)
    notes: list[str] = []
    for vr in results:
        small = [a for a in vr.approaches if len(vr.runs[a]) < 2]
        if small:
            notes.append(f"{vr.vessel}: fewer than 2 usable runs of {', '.join(small)}; "
                         f"its comparisons cannot be significant")
        missing = [a for a in data.approaches() if a not in vr.approaches]
        if missing:
            notes.append(f"{vr.vessel}: no usable runs of {', '.join(missing)}; its comparisons are left out")

    tables = {t.name: t for t in (rq1_rq2_table(results, alpha), rq3_subpath_table(results),
                                   rq3_unique_table(results), hypervolume_table(results), runs_table(results))}
    written: list[Path] = []
    for t in tables.values():
        written.append(atomic_write_text(out / "tables" / f"{t.name}.md", to_markdown(t, heading_level=1)))
        written.append(atomic_write_text(out / "tables" / f"{t.name}.csv", to_csv(t)))

    pictures: dict[str, Path] = {}
    if plots:
        from .plots import plot_example_fronts, plot_hv_boxplots

        pictures["hv_boxplots"] = plot_hv_boxplots(results, out / "plots" / "hv_boxplots.png")
        for vr in results:
            pictures[f"front_{vr.vessel}"] = plot_example_fronts(vr, out / "plots" / f"front_{vr.vessel}.png")
            png, more = _typical_paths(vr, out / "plots" / f"paths_{vr.vessel}.png")
            notes.extend(more)
            if png is not None:
                pictures[f"paths_{vr.vessel}"] = png
        written.extend(pictures.values())
    written.append(atomic_write_text(out / "report.md", _markdown(data, results, tables, pictures, out, notes)))
    return ReportSummary(folder=folder, out=out, used=len(data.runs), skipped=data.skipped, notes=tuple(notes),
                         written=tuple(written))
