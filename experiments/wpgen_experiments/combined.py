"""``wpgen report A B ... --out DIR``: one report over several campaign folders, a reading per profile.

Each folder is read as :func:`~wpgen_experiments.results.load_campaign` reads it, with
``by_definition``: a run's *reading* is the registered profile whose definition its file
records, not the name it records.  So the runs of ``docs/campaign/full/runs/authors-code``,
made before ``authors-code`` followed the authors' seeding, distance, duplicates, front and
hypervolume, are read as ``authors-objectives`` (whose definition they have), next to the
runs of the re-run under ``authors-code`` as it is now.  A run whose recorded definition is
no registered profile's is skipped, with the reason, and never mixed with others.

The runs of one reading may come from several folders; they are pooled, after these checks:

* a folder is a campaign folder (it has a ``manifest.json``), given once, not inside another;
* no two folders hold the same run (one reading, vessel, approach and run index, or seed):
  that is an error, naming both files, since which of the two to use is not the report's
  choice;
* within a reading and vessel, the settings agree across folders (as within one folder).

Every number rests on the runs it says: the side-by-side tables give, per reading, the runs
of each approach a cell rests on; a pair is compared only where both approaches have runs;
each folder's section says how many of its manifest's tasks have a result (a partial
campaign is named as such).  ::

    <out>/report.md                        the readings, the campaigns, the tables, skipped files
    <out>/tables/paper_rq1_rq2, paper_rq3_subpaths, paper_rq3_unique_paths   (.md, .csv)
                                           the paper's figures, then a column group per reading
    <out>/tables/readings                  per reading and vessel: runs, RQ1/RQ2 pairs agreeing
    <out>/tables/<reading>_runs__*         each reading's hypervolume, RQ1/RQ2, RQ3 and runs tables
    <out>/plots/hv_boxplots_<reading>.png  each reading's HV per approach
"""

from __future__ import annotations

import dataclasses
import os
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pytest_wpgen.files import atomic_write_text
from . import paper
from .campaign import MANIFEST_NAME, load_manifest
from .results import CampaignData, RunSummary, Skipped, consistent_runs, load_campaign
from .rq import VesselResults, analyse
from .statistics import ALPHA
from .tables import (Table, approach_label, hypervolume_table, rq1_rq2_table, rq3_subpath_table, rq3_unique_table,
                     runs_table, to_markdown, vessel_label)

__all__ = ["Source", "CombinedData", "load_campaigns", "write_combined_report"]


@dataclass(frozen=True)
class Source:
    """One campaign folder of a combined report: ``label`` is the folder as given (it prefixes its files)."""

    folder: Path
    label: str
    data: CampaignData


@dataclass(frozen=True)
class CombinedData:
    """The usable runs of several campaign folders, each under its reading (``RunSummary.profile``).

    runs / skipped : files named ``<folder label>/<file in the folder>``.
    readings : the readings with runs: ``paper`` first, then in the order of the folders.
    """

    sources: tuple[Source, ...]
    runs: tuple[RunSummary, ...]
    skipped: tuple[Skipped, ...]
    readings: tuple[str, ...]

    def only(self, reading: str) -> CampaignData:
        """The runs of ``reading`` as one campaign (its vessels in the manifests' order)."""
        vessels: list[str] = []
        for s in self.sources:
            vessels += [v for v in (s.data.manifest or {}).get("spec", {}).get("vessels", []) if v not in vessels]
        return CampaignData(folder=Path("."), runs=tuple(r for r in self.runs if r.profile == reading),
                            skipped=(), manifest={"spec": {"vessels": vessels}})

    def source_of(self, run: RunSummary) -> Source:
        return next(s for s in self.sources if run.file.startswith(s.label + "/"))


def _label(folder: Path) -> str:
    return folder.as_posix().rstrip("/") or "."


def _check_folders(folders: Sequence[Path]) -> None:
    """Each a campaign folder, none twice, none inside another; ``ValueError`` naming the first that is not."""
    for folder in folders:
        if not folder.is_dir():
            raise ValueError(f"{folder} is not a folder")
        if load_manifest(folder) is None:
            raise ValueError(f"{folder} is not a campaign folder: it has no {MANIFEST_NAME} (a folder written by "
                             f"wpgen experiment)")
    resolved = [f.resolve() for f in folders]
    for i, a in enumerate(resolved):
        for j, b in enumerate(resolved):
            if i < j and a == b:
                raise ValueError(f"{folders[i]} and {folders[j]} are the same folder")
            if i != j and b in a.parents:
                raise ValueError(f"{folders[i]} is inside {folders[j]}: its runs would be read twice")


def load_campaigns(folders: Sequence[str | os.PathLike], exclude: Sequence[str | os.PathLike] = ()) -> CombinedData:
    """Read every folder by definition and pool the runs of each reading (see the module's checks).

    Raises ``ValueError`` for a folder that is not a campaign folder, a folder given twice or inside
    another, and for a run two folders both hold.
    """
    from pytest_wpgen import profiles

    paths = [Path(f) for f in folders]
    _check_folders(paths)
    sources, runs, skipped = [], [], []
    for folder in paths:
        label = _label(folder)
        data = load_campaign(folder, exclude=[*exclude, folder / "report"], by_definition=True)
        sources.append(Source(folder=folder, label=label, data=data))
        runs += [dataclasses.replace(r, file=f"{label}/{r.file}") for r in data.runs]
        skipped += [Skipped(f"{label}/{s.file}", s.reason) for s in data.skipped]

    # the same run in two folders: which one counts is not the report's choice
    seen: dict[tuple, RunSummary] = {}
    for run in runs:
        for key in ((run.profile, run.vessel, run.approach, "run", run.run),
                    (run.profile, run.vessel, run.approach, "seed", run.seed)):
            if key[-1] is None:
                continue
            other = seen.setdefault(key, run)
            if other is not run:
                what = f"run {run.run}" if key[3] == "run" else f"the search with seed {run.seed}"
                raise ValueError(f"{other.file} and {run.file} are both {what} of {run.vessel} {run.approach} "
                                 f"under {run.profile}: the folders overlap; report on them one at a time, or "
                                 f"leave one of the two files out")

    # within a reading and vessel, the folders' settings must agree (as a folder's own runs do)
    consistent = consistent_runs(runs, skipped, across=" in the other folders")
    present = {r.profile for r in consistent}
    order = [p for p in (profiles.DEFAULT,) if p in present]
    for s in sources:
        order += [p for p in s.data.profiles if p in present and p not in order]
    return CombinedData(sources=tuple(sources), runs=tuple(consistent), skipped=tuple(sorted(skipped, key=lambda s: s.file)),
                        readings=tuple(order))


# ---- the page ------------------------------------------------------------------------------------
def _tasks_line(source: Source) -> str:
    """One line per folder: complete or partial (tasks with a result file of the manifest's), spec, sessions."""
    manifest = source.data.manifest or {}
    tasks = [t for t in manifest.get("tasks", []) if isinstance(t, dict) and isinstance(t.get("file"), str)]
    done = sum((source.folder / t["file"]).exists() for t in tasks)
    sessions = manifest.get("sessions", [])
    open_sessions = sum("finished" not in s for s in sessions)
    spec = manifest.get("spec", {})
    state = (f"complete: all {len(tasks)} tasks of its manifest have a result file" if tasks and done == len(tasks)
             else f"**partial**: {done} of the {len(tasks)} tasks of its manifest have a result file")
    return (f"- `{source.label}`: {state}; spec: profile(s) {', '.join(spec.get('profiles') or ['paper'])}, "
            f"{spec.get('runs')} runs × {spec.get('budget')} evaluations per vessel and approach; "
            f"{len(sessions)} session(s)" + (f", {open_sessions} not finished (running or killed)" if open_sessions
                                             else "")
            + f"; {len(source.data.runs)} usable runs, {len(source.data.skipped)} file(s) skipped")


def _relabel_lines(combined: CombinedData) -> list[str]:
    """Per folder, recorded name and reason: how many runs were read as another profile."""
    groups: dict[tuple[str, str, str, str], int] = defaultdict(int)
    for s in combined.sources:
        by_file = {r.file: r for r in s.data.runs}
        for file, why in s.data.relabelled.items():
            run = by_file[file]
            recorded = str((run.settings.get("profile") or {}).get("name", "paper"))
            groups[(s.label, recorded, run.profile, why)] += 1
    return [f"- `{label}`: {n} runs recorded as **{recorded}**, read as **{reading}**: {why}"
            for (label, recorded, reading, why), n in sorted(groups.items())]


def _reading_description(reading: str) -> str:
    from pytest_wpgen import profiles

    return profiles.get(reading).description if reading in profiles.names() else ""


def _runs_by_cell(combined: CombinedData) -> list[str]:
    approaches = sorted({r.approach for r in combined.runs}, key=lambda a: (_APPROACH_ORDER.index(a)
                                                                         if a in _APPROACH_ORDER else 99, a))
    vessels = combined.only(combined.readings[0]).vessels if combined.readings else ()
    vessels = tuple(dict.fromkeys([*vessels, *sorted({r.vessel for r in combined.runs})]))
    lines = ["Usable runs per vessel, reading and approach (the paper: "
             f"{paper.RUNS} per cell):", "",
             "| AV | Reading | " + " | ".join(approach_label(a) for a in approaches) + " |",
             "|" + "|".join(" --- " for _ in range(len(approaches) + 2)) + "|"]
    for v in vessels:
        for reading in combined.readings:
            counts = [sum(r.vessel == v and r.approach == a and r.profile == reading for r in combined.runs)
                      for a in approaches]
            lines.append(f"| {vessel_label(v)} | {reading} | " + " | ".join(map(str, counts)) + " |")
    return lines + [""]


def _agreement_table(readings: Sequence[tuple[str, tuple[VesselResults, ...]]]) -> Table:
    """Per reading and vessel: the runs per approach and how many of the paper's RQ1/RQ2 verdicts agree."""
    rows, csv_rows = [], []
    for label, results in readings:
        total = [0, 0, 0, 0]
        for vr in results:
            runs = {a: len(vr.runs.get(a, ())) for a in _APPROACH_ORDER}
            compared = agree = winner = both_nd = 0
            for c in vr.comparisons:
                expected = paper.RQ1_RQ2.get((vr.vessel, c.a, c.b))
                if expected is None:
                    continue
                compared += 1
                agree += (c.best, c.strength) == expected
                winner += c.best == expected[0]
                both_nd += c.best is None and expected[0] is None
            total = [t + n for t, n in zip(total, (compared, agree, winner, both_nd))]
            counts = ", ".join(f"{approach_label(a)} {n}" for a, n in runs.items())
            pairs = sum(1 for k in paper.RQ1_RQ2 if k[0] == vr.vessel)
            rows.append((label, vessel_label(vr.vessel), counts, f"{compared} of {pairs}", f"{agree} of {compared}",
                         f"{winner} of {compared}", str(both_nd)))
            csv_rows.append((label, vr.vessel, *runs.values(), compared, agree, winner, both_nd))
        rows.append((label, "all", "", f"{total[0]} of {len(paper.RQ1_RQ2)}", f"{total[1]} of {total[0]}",
                     f"{total[2]} of {total[0]}", str(total[3])))
        csv_rows.append((label, "all", *([""] * len(_APPROACH_ORDER)), *total))
    return Table(
        name="readings",
        title="The readings: runs per approach and the paper's RQ1/RQ2 verdicts they agree with",
        columns=("Reading", "AV", "Usable runs", "Pairs compared", "Agree (winner and strength)",
                 "Same winner (or both ND)", "Of them both ND"),
        rows=tuple(rows),
        csv_columns=("reading", "vessel", *(f"runs_{a}" for a in _APPROACH_ORDER), "pairs_compared",
                     "pairs_agreeing", "pairs_same_winner", "pairs_both_nd"),
        csv_rows=tuple(csv_rows),
        notes=("A pair is compared only where both of its approaches have runs; with fewer runs than the "
               f"paper's {paper.RUNS} a difference is harder to find significant (ND is then the likelier "
               "verdict, and agrees with the paper's ND by default), so a partial reading's agreement is "
               "provisional.",),
    )


_APPROACH_ORDER = ("seed", "comb", "rnd", "random")


def write_combined_report(folders: Sequence[str | os.PathLike], out: str | os.PathLike, alpha: float = ALPHA,
                          plots: bool = True):
    """Read the campaign folders by definition (:func:`load_campaigns`), write one report to ``out``.

    Returns a :class:`~wpgen_experiments.report.ReportSummary`; raises ``ValueError`` when a folder
    is not a campaign folder, two folders hold the same run, or no folder has a usable run.
    """
    from pytest_wpgen import profiles
    from .report import ReportSummary, _normalisation_lines, write_tables
    from .sidebyside import Reading, rq1_rq2_side_by_side, rq3_subpaths_side_by_side, rq3_unique_side_by_side

    out = Path(out)
    combined = load_campaigns(folders, exclude=[out])
    if not combined.runs:
        why = "; ".join(f"{s.file}: {s.reason}" for s in combined.skipped[:3])
        raise ValueError("no usable search result in " + ", ".join(s.label for s in combined.sources)
                         + (f" ({why}{'; ...' if len(combined.skipped) > 3 else ''})" if why else ""))
    notes: list[str] = []
    analysed: list[tuple[str, str, tuple[VesselResults, ...]]] = []
    made: list[Table] = []
    for reading in combined.readings:
        front = profiles.get(reading).front
        results = analyse(combined.only(reading), alpha, front, "run", reading)
        analysed.append((reading, front, results))
        for vr in results:
            small = [a for a in vr.approaches if len(vr.runs[a]) < 2]
            if small:
                notes.append(f"{reading}, {vr.vessel}: fewer than 2 usable runs of {', '.join(small)}; "
                             f"its comparisons cannot be significant")
        made += [dataclasses.replace(t, name=f"{reading}_runs__{t.name}",
                                     title=f"{t.title} — runs read as {reading}, {front} front")
                 for t in (hypervolume_table(results), rq1_rq2_table(results, alpha), rq3_subpath_table(results),
                           rq3_unique_table(results), runs_table(results))]
    readings = [Reading(f"ours: {reading}", results, f"runs read as the {reading} profile (by the definition their "
                                                     f"files record), {front} front, its own classifier")
                for reading, front, results in analysed]
    made = [rq1_rq2_side_by_side(readings, counts=True), rq3_subpaths_side_by_side(readings, counts=True),
            rq3_unique_side_by_side(readings, counts=True),
            _agreement_table([(r.label, results) for r, (_, _, results) in zip(readings, analysed)])] + made
    tables = {t.name: t for t in made}
    written = write_tables(out, list(tables.values()))
    pictures: dict[str, Path] = {}
    if plots:
        from .plots import plot_hv_boxplots

        for reading, front, results in analysed:
            pictures[reading] = plot_hv_boxplots(results, out / "plots" / f"hv_boxplots_{reading}.png",
                                                 title=f"HV per approach, runs read as {reading} (larger is better)")
        written.extend(pictures.values())

    def rel(p: Path) -> str:
        return os.path.relpath(p, out).replace(os.sep, "/")

    lines = ["# WPgen report: several campaigns, a reading per profile", "",
             "Generated by `wpgen report` from the result files in "
             + ", ".join(f"`{s.label}`" for s in combined.sources) + ".", "",
             "## Readings", "",
             "A run's reading is the registered profile whose definition its file records (its settings' "
             "`profile`; a field a file predates counts at its default), not the name it records, nor its "
             "folder. Readings are never pooled with one another; the runs of one reading from several "
             "folders are.", ""]
    for reading in combined.readings:
        n = sum(r.profile == reading for r in combined.runs)
        origin = sorted({combined.source_of(r).label for r in combined.runs if r.profile == reading})
        lines.append(f"- **{reading}** ({_reading_description(reading)}): {n} runs, from "
                     + ", ".join(f"`{o}`" for o in origin))
    relabels = _relabel_lines(combined)
    lines += ["", *(["Runs read as another profile than the one their file names:", "", *relabels, ""]
                    if relabels else ["No run was read as another profile than the one its file names.", ""])]
    lines += ["## Campaigns", "", *(_tasks_line(s) for s in combined.sources), "", *_runs_by_cell(combined)]
    if combined.skipped:
        lines += [f"Skipped {len(combined.skipped)} file(s):", ""]
        lines += [f"- `{s.file}`: {s.reason}" for s in combined.skipped]
    else:
        lines.append("Skipped files: none.")
    lines += ["", "## The paper's figures and ours", "",
              "Each reading is a column group: its figure, then the runs it rests on. The statistics of a "
              "reading with fewer runs than the paper's are provisional; a pair is compared only where both "
              "approaches have runs.", ""]
    for name in ("readings", "paper_rq1_rq2", "paper_rq3_subpaths", "paper_rq3_unique_paths"):
        lines.append(to_markdown(tables[name]))
    for (reading, front, results) in analysed:
        lines += [f"## The runs read as {reading} ({front} front)", "",
                  f"Normalised over this reading's own fronts, so its HV is not comparable with another "
                  f"reading's.", "", *_normalisation_lines(results)]
        lines.append(to_markdown(tables[f"{reading}_runs__hypervolume"]))
        if reading in pictures:
            lines += [f"![hv_boxplots_{reading}]({rel(pictures[reading])})", ""]
        for t in ("rq1_rq2", "rq3_subpaths", "rq3_unique_paths"):
            lines.append(to_markdown(tables[f"{reading}_runs__{t}"]))
    if notes:
        lines += ["## Notes", "", *(f"- {n}" for n in notes), ""]
    lines += ["## Files", "", "Tables as Markdown and CSV in `tables/`: "
              + ", ".join(f"`{t}`" for t in tables) + " (`<reading>_runs__runs` lists every run with its HV).", ""]
    written.append(atomic_write_text(out / "report.md", "\n".join(lines)))
    return ReportSummary(folder=combined.sources[0].folder, out=out, used=len(combined.runs),
                         skipped=combined.skipped, notes=tuple(r[2:].replace("**", "").replace("`", "") for r in relabels) + tuple(notes),
                         written=tuple(written),
                         folders=tuple(s.folder for s in combined.sources))
