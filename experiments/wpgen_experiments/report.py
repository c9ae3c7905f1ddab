"""``wpgen report``: the tables and plots of a campaign folder, from its result files alone.

:func:`write_report` reads the folder (:func:`~wpgen_experiments.results.load_campaign`
keeps what is usable and says what it skipped and why), computes the RQ1-RQ3
numbers (:mod:`~wpgen_experiments.rq`) and writes::

    <out>/report.md                   everything below in one page, with the skipped files
    <out>/tables/<name>.md, .csv      paper_rq1_rq2, paper_rq3_subpaths, paper_rq3_unique_paths (the
                                      paper's figures next to ours, with a reason per disagreement);
                                      rq1_rq2, rq3_subpaths, rq3_unique_paths, hypervolume, runs (the
                                      profile's front); the same with _archive / _final_population
                                      for the other front; rq3_*__<profile> under other classifiers;
                                      <profile>_runs__* for the runs under another profile
    <out>/plots/hv_boxplots.png       HV per approach, a panel per vessel (hv_boxplots_<profile>.png
                                      for the runs under another profile)
    <out>/plots/front_<vessel>.png    the median-HV run's front of each approach
    <out>/plots/paths_<vessel>.png    a typical stable / unstable / missing case, re-simulated

The campaign's profile (the first of its profiles with runs, the paper's when
present) decides the primary front: PlatEMO's final population for the
registered profiles.  RQ3 is given under every classifier the result files
carry (a compact result re-classified its fronts under every profile), so one
campaign answers RQ3 under the paper's and under the authors' reading.

``out`` defaults to ``<folder>/report`` (never read back as input).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import statistics
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pytest_wpgen.files import atomic_write_text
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
    #: every folder of a report on several campaigns (empty for one: ``folder``)
    folders: tuple[Path, ...] = ()

    def headline(self) -> str:
        """One line: runs used, files skipped, where the report is."""
        which = " + ".join(map(str, self.folders)) if self.folders else self.folder
        return (f"report of {which}: {self.used} runs used, {len(self.skipped)} files skipped; "
                f"see {self.out / 'report.md'}")

    def skipped_lines(self) -> list[str]:
        """``"<file>: <reason>"`` per skipped file, then the notes."""
        return [f"{s.file}: {s.reason}" for s in self.skipped] + list(self.notes)


def write_tables(out: Path, tables: Sequence[Table]) -> list[Path]:
    """Each table as ``<out>/tables/<name>.md`` and ``.csv`` (atomically); the files written."""
    written: list[Path] = []
    for t in tables:
        written.append(atomic_write_text(out / "tables" / f"{t.name}.md", to_markdown(t, heading_level=1)))
        written.append(atomic_write_text(out / "tables" / f"{t.name}.csv", to_csv(t)))
    return written


# ---- re-simulating cases ----------------------------------------------------------------
def _vessel_for(name: str, settings: dict[str, Any]):
    """The vessel with the navigation (and profile) the runs used; ValueError when it cannot be rebuilt."""
    from pytest_wpgen.engine.request import vessel_from_settings

    vessel = vessel_from_settings(name, settings)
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
    from pytest_wpgen.engine.classify import ClassifierSettings, classify_trajectory

    notes: list[str] = []
    first = next(iter(vr.runs[a][0] for a in vr.approaches))
    try:
        vessel = _vessel_for(vr.vessel, dict(first.settings))
    except ValueError as exc:
        return None, [f"{vr.vessel}: no path pictures: {exc}"]
    classifier_data = first.settings.get("classifier")
    classifier = ClassifierSettings.from_dict(classifier_data) if isinstance(classifier_data, dict) \
        else ClassifierSettings()
    cases = [c for a in vr.approaches for run in vr.runs[a] for c in run.front_of(vr.front)]
    cases = [c for c in cases if c.leg_classes]
    chosen = {cat: typical_case(cases, cat) for cat in PATH_CATEGORIES}
    trajectories = {}
    for cat, case in chosen.items():
        if case is None:
            notes.append(f"{vr.vessel}: no {cat} case on any {vr.front} front")
            continue
        try:
            traj = vessel.simulate(case.waypoints, stop_at_last_waypoint=classifier.leg_split != "r-switch")
        except Exception as exc:  # noqa: BLE001 -- a picture must not stop the report
            notes.append(f"{vr.vessel}: re-simulating the {cat} case failed ({type(exc).__name__}: {exc})")
            continue
        again = classify_trajectory(traj, classifier, vessel.r_switch)
        if tuple(again) != tuple(case.leg_classes):
            notes.append(f"{vr.vessel}: the re-simulated {cat} case classifies as {short_path_type(again)}, "
                         f"stored {short_path_type(case.leg_classes)} (the simulator changed since the run?)")
        trajectories[cat] = traj
    from .plots import plot_typical_paths

    written = plot_typical_paths(chosen, trajectories, path, plan=first.plan.array,
                                 title=f"{vessel_label(vr.vessel)}: typical paths on the Pareto fronts")
    return written, notes


# ---- the Markdown page ---------------------------------------------------------------------
def _compute_line(data: CampaignData, profile: str | None = None) -> str:
    """The searches' worker time (of the runs under ``profile``, or all): each run's share of its
    batch's wall time, summed and per vessel."""
    per_vessel: dict[str, list[float]] = {}
    for run in data.runs:
        if math.isfinite(run.wall) and (profile is None or run.profile == profile):
            per_vessel.setdefault(run.vessel, []).append(run.wall / run.searches)
    if not per_vessel:
        return ""
    total = sum(sum(walls) for walls in per_vessel.values())
    medians = ", ".join(f"{vessel_label(v)} {statistics.median(per_vessel[v]):.0f} s"
                        for v in data.vessels if v in per_vessel)
    amount = f"{total / 3600:.1f} worker-hours" if total >= 3600 else f"{total:.0f} worker-seconds"
    whose = f" of the {profile} runs" if profile else ""
    return (f"- compute{whose}: {amount} of searching over {sum(map(len, per_vessel.values()))} runs (a batch's "
            f"wall time shared equally among its searches); median per run: {medians}")


def _compute_lines(data: CampaignData) -> list[str]:
    """A compute line for the campaign, or one per profile when it has runs under several (they may
    have run on other machines, and they search other objectives)."""
    lines = [_compute_line(data, p) for p in data.profiles] if len(data.profiles) > 1 else [_compute_line(data)]
    return [line for line in lines if line]


def _usable_runs_lines(data: CampaignData) -> list[str]:
    """The usable runs per vessel and approach: a row per vessel, or per vessel and profile when the
    campaign has runs under several (a profile's runs are a search of their own, not more of the other's)."""
    approaches = data.approaches()
    several = len(data.profiles) > 1
    keys = [(v, p) for v in data.vessels for p in data.profiles] if several else [(v, None) for v in data.vessels]
    lines = ["Usable runs per vessel" + (", profile" if several else "") + " and approach:", "",
             "| AV | " + ("Profile | " if several else "") + " | ".join(approach_label(a) for a in approaches) + " |",
             "|" + "|".join(" --- " for _ in range(len(approaches) + 1 + several)) + "|"]
    for v, profile in keys:
        counts = " | ".join(str(len(data.runs_of(v, a, profile))) for a in approaches)
        lines.append(f"| {vessel_label(v)} | " + (f"{profile} | " if several else "") + counts + " |")
    return lines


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
        paths: dict[str, list[int]] = {}
        for number, session in enumerate(sessions, 1):
            path = (session.get("versions") or {}).get("vector_path")
            if isinstance(path, str):
                paths.setdefault(path, []).append(number)
        if len(paths) > 1:
            lines.append("- vector paths: " + "; ".join(f"{path} in session(s) {', '.join(map(str, numbers))}"
                                                         for path, numbers in paths.items())
                         + " (runs made on different paths can differ in the last bits, hence in their search)")
        lines.append(f"- seeds: {manifest.get('seed_rule', '')}")
        tasks = [t for t in manifest.get("tasks", []) if isinstance(t, dict) and isinstance(t.get("file"), str)]
        absent = [t["file"] for t in tasks if not (data.folder / t["file"]).exists()]
        lines.append(f"- tasks: {len(tasks)} in the manifest, {len(tasks) - len(absent)} with a result file"
                     + (f", {len(absent)} without (not run yet, interrupted or failed; rerun the experiment "
                        f"command to complete them)" if absent else ""))
    else:
        lines.append("- no manifest.json: the runs are whatever result files the folder holds")
    lines += _compute_lines(data)
    lines += ["", *_usable_runs_lines(data), ""]
    if data.skipped:
        lines.append(f"Skipped {len(data.skipped)} file(s):")
        lines.append("")
        lines.extend(f"- `{s.file}`: {s.reason}" for s in data.skipped)
    else:
        lines.append("Skipped files: none.")
    lines.append("")
    return lines


def _normalisation_lines(results: Sequence[VesselResults]) -> list[str]:
    ratio = any(vr.normalisation.kind == "ratio-to-max" for vr in results)
    lines = ["Normalisation per vessel (minimisation form f = (fit_distWPs, −fit_unstable); " +
             ("the authors' calculateHV.m: each point divided by the largest fit_distWPs D and fit_unstable F "
              "of every saved individual of all runs and approaches, (d/D, 1 − f/F), no margin):" if ratio else
              "ideal and nadir over the fronts of all runs and approaches, ×1.1 as PlatEMO's HV):"), ""]
    for vr in results:
        n = vr.normalisation
        ref = n.reference_objectives
        lines.append(f"- {vessel_label(vr.vessel)}: ideal ({n.ideal[0]:.2f} m, {n.ideal[1]:.5f}), nadir "
                     f"({n.nadir[0]:.2f} m, {n.nadir[1]:.5f}); reference point ({ref[0]:.2f} m, {ref[1]:.5f}) "
                     f"= (1, 1) normalised")
    lines.append("")
    return lines


#: What each front kind is, in the report's words.
_FRONT_WORDS = {"final-population": "PlatEMO's: the non-dominated members of the final population",
                "archive": "the non-dominated cases of all evaluations",
                "saved-parents": "the non-dominated members of the parent populations WPgen.m saves"}


def _profile_lines(data: CampaignData, primary: str, front: str) -> list[str]:
    from pytest_wpgen import profiles

    lines = ["## Profiles", ""]
    for name in data.profiles:
        run = next(r for r in data.runs if r.profile == name)
        saved = dict(run.settings.get("profile") or {})
        description = saved.get("description") or (profiles.get(name).description if name in profiles.names() else "")
        modified = saved.get("modified") or []
        lines.append(f"- runs under **{name}**" + (f" ({description})" if description else "")
                     + (f"; modified: {', '.join(modified)}" if modified else ""))
    lines += ["", f"Primary reading: the runs under **{primary}**, on the **{front}** front "
                  f"({_FRONT_WORDS.get(front, front)}). "
                  "The other front and the other classifiers are reported below too.", ""]
    return lines


def _markdown(data: CampaignData, sections: Sequence[tuple[str, Sequence[str]]], tables: dict[str, Table],
              plots: dict[str, Path], out: Path, notes: Sequence[str], head: Sequence[str]) -> str:
    def rel(p: Path) -> str:
        return os.path.relpath(p, out).replace(os.sep, "/")

    lines = ["# WPgen campaign report", "",
             f"Generated by `wpgen report` from the result files in `{data.folder}`.", ""]
    lines += _campaign_section(data)
    lines += list(head)
    for title, names in sections:
        lines += [f"## {title}", ""]
        for name in names:
            if name in tables:
                lines.append(to_markdown(tables[name]))
            elif name.startswith("!"):
                lines.append(name[1:])
                lines.append("")
            elif name in plots:
                lines += [f"![{name}]({rel(plots[name])})", ""]
    if notes:
        lines += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    lines += ["## Files", "", "Tables as Markdown and CSV in `tables/`: "
              + ", ".join(f"`{t.name}`" for t in tables.values()) + " (`runs` lists every run with its HV).", ""]
    return "\n".join(lines)


# ---- the entry point ----------------------------------------------------------------------
def write_report(folder: str | os.PathLike, out: str | os.PathLike | None = None, alpha: float = ALPHA,
                 plots: bool = True, profile: str | None = None) -> ReportSummary:
    """Read ``folder``, write the tables (and plots) to ``out``; returns a :class:`ReportSummary`.

    ``profile``: the runs to report on first (default: the paper profile's when
    present, else the first profile with runs).

    Raises ``ValueError`` when the folder has no usable run at all (the message
    names the first skipped files and why).
    """
    from pytest_wpgen import profiles
    from .sidebyside import Reading, rq1_rq2_side_by_side, rq3_subpaths_side_by_side, rq3_unique_side_by_side

    folder = Path(folder)
    out = folder / DEFAULT_REPORT_DIR if out is None else Path(out)
    data = load_campaign(folder, exclude=[out, folder / DEFAULT_REPORT_DIR])   # never read a report as input
    if not data.runs:
        why = "; ".join(f"{s.file}: {s.reason}" for s in data.skipped[:3])
        raise ValueError(f"no usable search result in {folder}" + (f" ({why}{'; ...' if len(data.skipped) > 3 else ''})"
                                                                   if why else ""))
    if profile is not None and profile not in data.profiles:
        raise ValueError(f"no usable runs under the profile {profile!r}; the campaign has "
                         f"{', '.join(data.profiles)}")
    primary = profile or data.profiles[0]
    main = data.only(primary)
    first = main.runs[0]
    front = str((first.settings.get("profile") or {}).get("front", "archive"))
    other_front = "archive" if front == "final-population" else "final-population"
    results = analyse(main, alpha, front, "run", primary)
    results_other = analyse(main, alpha, other_front, "run", primary)
    notes: list[str] = []
    for vr in results:
        small = [a for a in vr.approaches if len(vr.runs[a]) < 2]
        if small:
            notes.append(f"{vr.vessel}: fewer than 2 usable runs of {', '.join(small)}; "
                         f"its comparisons cannot be significant")
        missing = [a for a in main.approaches() if a not in vr.approaches]
        if missing:
            notes.append(f"{vr.vessel}: no usable runs of {', '.join(missing)}; its comparisons are left out")

    slug = other_front.replace("-", "_")
    made = [rq1_rq2_table(results, alpha), rq3_subpath_table(results), rq3_unique_table(results),
            hypervolume_table(results), runs_table(results)]
    made += [dataclasses.replace(t, name=f"{t.name}_{slug}", title=f"{t.title} — {other_front} front")
             for t in (rq1_rq2_table(results_other, alpha), hypervolume_table(results_other),
                       rq3_subpath_table(results_other), rq3_unique_table(results_other))]
    stored = sorted({c for r in main.runs for c in r.classifiers if c not in ("run", primary)})
    reclassified = {}
    for name in stored:
        reclassified[name] = analyse(main, alpha, front, name, primary)
        made += [dataclasses.replace(t, name=f"{t.name}__{name}",
                                     title=f"{t.title} — {name} classifier on the {primary} runs' {front} fronts")
                 for t in (rq3_subpath_table(reclassified[name]), rq3_unique_table(reclassified[name]))]

    # the paper next to ours
    readings = [Reading(f"ours: {primary}", results, f"runs under the {primary} profile, {front} front")]
    rq3_readings = list(readings) + [Reading(f"ours: {primary}, archive" if front != "archive" else
                                             f"ours: {primary}, final population", results_other,
                                             f"the same runs, {other_front} front")]
    own_runs: list[tuple[str, str, list[VesselResults]]] = []     # (profile, its front, its results)
    for name in profiles.names():
        if name == primary:
            continue
        if name in reclassified:          # the classifier's share of a difference, apart from the objectives'
            rq3_readings.append(Reading(f"ours: {name} classifier", reclassified[name],
                                        f"the {primary} runs' {front} fronts re-simulated and classified as the "
                                        f"{name} profile does"))
        if name in data.profiles:
            own = data.only(name)
            own_front = str((own.runs[0].settings.get("profile") or {}).get("front", "archive"))
            own_results = analyse(own, alpha, own_front, "run", name)
            reading = Reading(f"ours: {name}", own_results, f"runs under the {name} profile, {own_front} front")
            readings.append(reading)
            rq3_readings.append(reading)
            own_runs.append((name, own_front, own_results))
            made += [dataclasses.replace(t, name=f"{name}_runs__{t.name}",
                                         title=f"{t.title} — runs under the {name} profile, {own_front} front")
                     for t in (hypervolume_table(own_results), rq1_rq2_table(own_results, alpha),
                               rq3_subpath_table(own_results), rq3_unique_table(own_results),
                               runs_table(own_results))]
    made += [rq1_rq2_side_by_side(readings), rq3_subpaths_side_by_side(rq3_readings),
             rq3_unique_side_by_side(rq3_readings)]
    tables = {t.name: t for t in made}
    written = write_tables(out, list(tables.values()))

    pictures: dict[str, Path] = {}
    if plots:
        from .plots import plot_example_fronts, plot_hv_boxplots

        pictures["hv_boxplots"] = plot_hv_boxplots(results, out / "plots" / "hv_boxplots.png")
        for name, own_front, own_results in own_runs:
            pictures[f"hv_boxplots_{name}"] = plot_hv_boxplots(
                own_results, out / "plots" / f"hv_boxplots_{name}.png",
                title=f"HV per approach, runs under the {name} profile (larger is better)")
        for vr in results:
            pictures[f"front_{vr.vessel}"] = plot_example_fronts(vr, out / "plots" / f"front_{vr.vessel}.png")
            png, more = _typical_paths(vr, out / "plots" / f"paths_{vr.vessel}.png")
            notes.extend(more)
            if png is not None:
                pictures[f"paths_{vr.vessel}"] = png
        written.extend(pictures.values())

    hv_text = ("Each run's quality is the exact hypervolume of its front in the plane (fit_distWPs, −fit_unstable), "
               "both minimised. Objectives are min–max normalised with one ideal and one nadir per vessel, taken "
               "over the fronts of all runs and all approaches of that vessel, and scaled by 1.1 as PlatEMO does; "
               "the reference point is (1, 1) in normalised space, so every front point counts and HV ∈ [0, 1]. "
               "Larger is better.")
    sections = [
        ("The paper's figures and ours", ["paper_rq1_rq2", "paper_rq3_subpaths", "paper_rq3_unique_paths"]),
        (f"Hypervolume ({front} front)", ["!" + hv_text, "!" + "\n".join(_normalisation_lines(results)),
                                          "hypervolume", "hv_boxplots"]),
        (f"RQ1 and RQ2 ({front} front)", ["rq1_rq2"]),
        (f"RQ3 ({front} front, {primary} classifier)", ["rq3_subpaths", "rq3_unique_paths"]
         + [k for vr in results for k in (f"front_{vr.vessel}", f"paths_{vr.vessel}")]),
        (f"The other front: {other_front}", [f"hypervolume_{slug}", f"rq1_rq2_{slug}", f"rq3_subpaths_{slug}",
                                             f"rq3_unique_paths_{slug}"]),
    ]
    for name, own_front, own_results in own_runs:
        sections.append((f"The runs under the {name} profile ({own_front} front)",
                         [f"!The {name} profile's own searches (its objectives and search space, the same task "
                          f"seeds), normalised over their own fronts, so their HV is not comparable with the "
                          f"{primary} runs' above.", "!" + "\n".join(_normalisation_lines(own_results))]
                         + [f"{name}_runs__hypervolume", f"hv_boxplots_{name}"]
                         + [f"{name}_runs__{t}" for t in ("rq1_rq2", "rq3_subpaths", "rq3_unique_paths")]))
    if stored:
        sections.append(("RQ3 under the other profiles' classifiers",
                         [f"{t}__{name}" for name in stored for t in ("rq3_subpaths", "rq3_unique_paths")]))
    head = _profile_lines(data, primary, front)
    written.append(atomic_write_text(out / "report.md", _markdown(data, sections, tables, pictures, out, notes, head)))
    return ReportSummary(folder=folder, out=out, used=len(data.runs), skipped=data.skipped, notes=tuple(notes),
                         written=tuple(written))
