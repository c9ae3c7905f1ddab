"""``wpgen report A B --out DIR``: several campaigns in one report, a run's reading by the definition it records."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import pytest

from wpgen_experiments.campaign import MANIFEST_NAME, CampaignSpec, run_campaign
from wpgen_experiments.commands import main
from wpgen_experiments.results import load_campaign

SMALL = dict(vessels=("remus100",), approaches=("comb", "random"), runs=2, budget=20, result_form="compact")
#: The fields the authors-code profile gained when it began to follow the authors' code (2026-12-21):
#: a file made before them records none of them.
LATER_FIELDS = ("distance", "seeding", "eliminate_duplicates", "hypervolume", "min_span")
OLD_DESCRIPTION = ("the authors' MATLAB code: Mariner surge/sway, threshold 0.01, raw xcorr, peaks minus lag 0, legs "
                   "ended by the first sample within R_switch, switch-position denominator, depth in [0, z+Δ], "
                   "PlatEMO's final-population front")


def _as_old_authors_code(folder: Path) -> None:
    """Make ``folder``'s authors-objectives runs look like the committed campaign's first authors-code runs:
    recorded under the name authors-code with its old description and without the later fields, filed
    under runs/authors-code/ (the manifest's tasks pointing there)."""
    old, new = folder / "runs" / "authors-objectives", folder / "runs" / "authors-code"
    for path in sorted(old.rglob("*.json")):
        data = json.loads(path.read_text())
        recorded = data["settings"]["profile"]
        for key in LATER_FIELDS:
            recorded.pop(key)
        recorded.update(name="authors-code", description=OLD_DESCRIPTION)
        target = new / path.relative_to(old)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(data))
    shutil.rmtree(old)
    manifest = folder / MANIFEST_NAME
    manifest.write_text(manifest.read_text().replace("authors-objectives", "authors-code"))


@pytest.fixture(scope="module")
def campaigns(tmp_path_factory) -> tuple[Path, Path]:
    """``full``: paper and (old) authors-code runs, complete; ``rerun``: authors-code as now, partial
    (3 of its 4 tasks: comb run 1 never finished)."""
    root = tmp_path_factory.mktemp("campaigns")
    full, rerun = root / "full", root / "rerun"
    assert run_campaign(CampaignSpec(profiles=("paper", "authors-objectives"), **SMALL), full).complete
    _as_old_authors_code(full)
    assert run_campaign(CampaignSpec(profiles=("authors-code",), **SMALL), rerun).complete
    (rerun / "runs" / "authors-code" / "remus100" / "comb" / "run-001.json").unlink()
    return full, rerun


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def _copy(folder: Path, to: Path) -> Path:
    shutil.copytree(folder, to)
    return to


# ---- the reading is the definition a file records -------------------------------------------------
def test_runs_under_an_earlier_definition_are_read_as_the_profile_whose_definition_they_have(campaigns):
    full, _ = campaigns
    data = load_campaign(full, by_definition=True)
    assert data.profiles == ("paper", "authors-objectives")
    read_as = {r.file: r.profile for r in data.runs}
    old = [f for f in read_as if f.startswith("runs/authors-code/")]
    assert len(old) == 4 and {read_as[f] for f in old} == {"authors-objectives"}      # not by the folder's name
    assert set(data.relabelled) == set(old)
    assert all("earlier definition of 'authors-code' (distance, eliminate_duplicates, front, hypervolume, seeding "
               "differ from the registered one); its definition is that of 'authors-objectives'" in why
               for why in data.relabelled.values())
    assert load_campaign(full).profiles == ("paper", "authors-code")       # one folder's report: the names recorded


def test_a_run_whose_definition_no_profile_has_is_refused_with_the_reason(campaigns, tmp_path, capsys):
    full, rerun = campaigns
    rerun = _copy(rerun, tmp_path / "rerun")
    odd = rerun / "runs" / "authors-code" / "remus100" / "random" / "run-000.json"
    data = json.loads(odd.read_text())
    data["settings"]["profile"]["threshold"] = 0.5
    odd.write_text(json.dumps(data))
    assert main(["report", str(full), str(rerun), "--out", str(tmp_path / "r"), "--no-plots"]) == 0
    err = capsys.readouterr().err
    assert (f"skipped {rerun.as_posix()}/runs/authors-code/remus100/random/run-000.json: made under an earlier "
            f"definition of 'authors-code' (threshold differ from the registered one), and its definition is no "
            f"registered profile's") in err
    page = (tmp_path / "r" / "report.md").read_text()
    assert "| Remus100 | authors-code | 1 | 1 |" in page                                # comb 1, RS 1: not mixed in
    assert "Skipped 1 file(s)" in page


# ---- several folders in one report ----------------------------------------------------------------
def test_two_campaigns_give_the_paper_tables_a_column_group_per_reading(campaigns, tmp_path, capsys):
    full, rerun = campaigns
    out = tmp_path / "r"
    assert main(["report", str(full), str(rerun), "--out", str(out), "--no-plots"]) == 0
    std = capsys.readouterr()
    assert "runs used" in std.out and str(full) in std.out and str(rerun) in std.out
    assert "runs recorded as authors-code, read as authors-objectives" in std.err
    rows = {(r["vessel"], r["a"], r["b"]): r for r in _rows(out / "tables" / "paper_rq1_rq2.csv")}
    pair = rows[("remus100", "random", "comb")]
    for reading, runs in (("paper", ("2", "2")), ("authors-objectives", ("2", "2")), ("authors-code", ("2", "1"))):
        assert (pair[f"ours: {reading} runs_a"], pair[f"ours: {reading} runs_b"]) == runs
        assert pair[f"ours: {reading} p_value"] != ""
    md = (out / "tables" / "paper_rq1_rq2.md").read_text()
    assert ("| Paper | ours: paper | ours: paper runs A/B | ours: authors-objectives | ours: authors-objectives "
            "runs A/B | ours: authors-code | ours: authors-code runs A/B |") in md
    unique = _rows(out / "tables" / "paper_rq3_unique_paths.csv")
    comb = next(r for r in unique if (r["vessel"], r["approach"]) == ("remus100", "comb"))
    assert (comb["ours: paper runs"], comb["ours: authors-objectives runs"], comb["ours: authors-code runs"]) == \
        ("2", "2", "1")
    sub = _rows(out / "tables" / "paper_rq3_subpaths.csv")
    assert {(r["ours: paper runs"], r["ours: authors-code runs"]) for r in sub
            if (r["vessel"], r["approach"]) == ("remus100", "comb")} == {("2", "1")}        # stable, unstable, missing
    for reading in ("paper", "authors-objectives", "authors-code"):
        assert (out / "tables" / f"{reading}_runs__rq1_rq2.md").exists()
    page = (out / "report.md").read_text()
    assert "- **authors-objectives** (" in page and "4 runs, from" in page


def test_a_partial_campaign_says_how_many_runs_each_figure_rests_on(campaigns, tmp_path):
    full, rerun = campaigns
    out = tmp_path / "r"
    assert main(["report", str(full), str(rerun), "--out", str(out), "--no-plots"]) == 0
    page = (out / "report.md").read_text()
    assert f"- `{rerun.as_posix()}`: **partial**: 3 of the 4 tasks of its manifest have a result file" in page
    assert f"- `{full.as_posix()}`: complete: all 8 tasks of its manifest have a result file" in page
    assert "| Remus100 | authors-code | 1 | 2 |" in page and "| Remus100 | paper | 2 | 2 |" in page
    readings = {(r["reading"], r["vessel"]): r for r in _rows(out / "tables" / "readings.csv")}
    code = readings[("ours: authors-code", "remus100")]
    assert (code["runs_comb"], code["runs_random"], code["runs_seed"], code["pairs_compared"]) == ("1", "2", "0", "1")


def test_a_pair_is_compared_only_where_both_approaches_have_runs(campaigns, tmp_path):
    full, rerun = campaigns
    rerun = _copy(rerun, tmp_path / "rerun")
    shutil.rmtree(rerun / "runs" / "authors-code" / "remus100" / "random")            # no RS run yet
    out = tmp_path / "r"
    assert main(["report", str(full), str(rerun), "--out", str(out), "--no-plots"]) == 0
    row = next(r for r in _rows(out / "tables" / "paper_rq1_rq2.csv") if (r["vessel"], r["a"], r["b"]) ==
               ("remus100", "random", "comb"))
    assert (row["ours: authors-code best"], row["ours: authors-code p_value"]) == ("", "")
    assert (row["ours: authors-code runs_a"], row["ours: authors-code runs_b"]) == ("0", "1")
    assert "ours: authors-code: not compared (RS 0 runs, WPgen_comb 1 runs)" in row["reason"]
    assert row["ours: paper p_value"] != ""


def test_two_folders_holding_the_same_run_are_an_error_naming_both_files(campaigns, tmp_path, capsys):
    full, rerun = campaigns
    other = tmp_path / "other"
    other.mkdir()
    shutil.copy(rerun / MANIFEST_NAME, other / MANIFEST_NAME)
    source = rerun / "runs" / "authors-code" / "remus100" / "random" / "run-001.json"
    target = other / "runs" / "authors-code" / "remus100" / "random" / "run-001.json"
    target.parent.mkdir(parents=True)
    shutil.copy(source, target)
    assert main(["report", str(rerun), str(other), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert (f"{rerun.as_posix()}/runs/authors-code/remus100/random/run-001.json and {other.as_posix()}/runs/"
            f"authors-code/remus100/random/run-001.json are both run 1 of remus100 random under authors-code") in err
    assert err.count("\n") == 1 and not (tmp_path / "r").exists()


def test_runs_of_one_reading_from_two_folders_are_pooled_and_counted(campaigns, tmp_path):
    # the re-run's comb run 1, finished in another folder, completes the cell
    full, rerun = campaigns
    rest = tmp_path / "rest"
    assert run_campaign(CampaignSpec(profiles=("authors-code",), **{**SMALL, "approaches": ("comb",)}), rest).complete
    for path in (rest / "runs" / "authors-code" / "remus100" / "comb").glob("run-000.json"):
        path.unlink()
    out = tmp_path / "r"
    assert main(["report", str(full), str(rerun), str(rest), "--out", str(out), "--no-plots"]) == 0
    assert "| Remus100 | authors-code | 2 | 2 |" in (out / "report.md").read_text()


@pytest.mark.parametrize("case, message", [
    ("plain", "is not a campaign folder: it has no manifest.json"),
    ("missing", "is not a folder"),
    ("inside", "is inside"),
    ("twice", "are the same folder"),
])
def test_a_folder_that_is_not_a_campaign_is_refused_in_one_line(campaigns, tmp_path, capsys, case, message):
    full, rerun = campaigns
    second = {"plain": tmp_path / "plain", "missing": tmp_path / "missing", "inside": tmp_path / "full" / "rerun",
              "twice": full}[case]
    if case == "plain":
        second.mkdir()
        shutil.copytree(full / "runs", second / "runs")              # result files, but no campaign
    if case == "inside":                                              # a campaign within another's folder
        full = _copy(full, tmp_path / "full")
        _copy(rerun, second)
    assert main(["report", str(full), str(second), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.startswith("wpgen report: error: ") and err.count("\n") == 1


def test_several_campaigns_need_an_output_folder_and_no_primary_profile(campaigns, tmp_path, capsys):
    full, rerun = campaigns
    assert main(["report", str(full), str(rerun)]) == 2
    assert "several campaigns need --out DIR" in capsys.readouterr().err
    assert main(["report", str(full), str(rerun), "--out", str(tmp_path / "r"), "--profile", "paper"]) == 2
    assert "--profile" in capsys.readouterr().err
