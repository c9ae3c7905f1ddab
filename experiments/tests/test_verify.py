"""``wpgen verify``: a campaign's committed front members, simulated again, agree with their files."""

from __future__ import annotations

import io
import json
import shutil
from fnmatch import fnmatch
from pathlib import Path

import pytest

from wpgen_experiments.verify import verify_campaign
from pytest_wpgen.cli import main
from pytest_wpgen.vessels.kernel import vecmath
from pytest_wpgen.vessels.kernel import supported_paths, vector_path

SMOKE = Path(__file__).resolve().parents[2] / "docs" / "campaign" / "smoke"   # the committed campaign
#: a small committed run (12 members) of the smoke campaign
RUN = "runs/paper/remus100/rnd/run-000.json"
#: what the summary adds for a file that does not say which vector path it was made on
UNRECORDED = f"; 1 made on an unrecorded vector path, checked on {vector_path()}"


def _verify(folder) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    status = main(["verify", str(folder)], stdout=out, stderr=err)
    return status, out.getvalue(), err.getvalue()


@pytest.fixture
def campaign(tmp_path):
    folder = tmp_path / "c"
    (folder / RUN).parent.mkdir(parents=True)
    shutil.copy(SMOKE / RUN, folder / RUN)
    return folder


def _edit(folder: Path, change) -> None:
    path = folder / RUN
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def test_the_committed_members_agree_with_this_engine(campaign):
    status, out, err = _verify(campaign)
    assert status == 0, err
    assert out == f"all 12 members of 1 result files agree with this engine{UNRECORDED}\n"
    assert f"[1/1] {RUN}: 12 members, ok (made on an unrecorded path, checked on {vector_path()})" in err


@pytest.mark.parametrize("change, problem", [
    (lambda d: d["members"][3]["leg_counts"].__setitem__(0, d["members"][3]["leg_counts"][0] + 1),
     "member 3: leg counts [[]*[]] now, [[]*[]] stored"),
    (lambda d: d["members"][5].__setitem__("dist", d["members"][5]["dist"] + 1e-3),
     "member 5: fit_distWPs * m now, * m stored"),
    (lambda d: d["members"][0].__setitem__("unstable", d["members"][0]["unstable"] * (1 + 1e-6)),
     "member 0: fit_unstable * now, * stored"),
    (lambda d: d["classes"]["authors-code"].__setitem__(2, "M" * 6),
     "member 2: classes under 'authors-code' * now, MMMMMM stored"),
])
def test_a_member_that_differs_from_its_file_is_named_and_fails(campaign, change, problem):
    _edit(campaign, change)
    status, out, err = _verify(campaign)
    assert status == 1
    assert out.startswith("1 of 1 result files disagree with this engine (1 problems; 12 members checked")
    lines = [line for line in err.splitlines() if line.startswith(f"wpgen verify: {RUN}: ")]
    assert len(lines) == 1
    assert fnmatch(lines[0], f"wpgen verify: {RUN}: {problem}"), lines[0]


def test_a_file_that_is_not_compact_is_reported_as_not_checked(campaign):
    other = campaign / "runs" / "paper" / "remus100" / "rnd" / "run-001.json"
    other.write_text(json.dumps({"format": "pytest-wpgen/search-result/1"}))
    status, out, err = _verify(campaign)
    assert status == 0
    assert out == f"all 12 members of 1 result files agree with this engine; 1 not checked{UNRECORDED}\n"
    assert "not checked runs/paper/remus100/rnd/run-001.json: not a compact result" in err
    assert "[2/2] runs/paper/remus100/rnd/run-001.json: 0 members, not checked\n" in err   # no path: not checked


def test_a_folder_without_results_is_a_clear_error(tmp_path):
    status, out, err = _verify(tmp_path)
    assert status == 2 and out == ""
    assert err == f"wpgen verify: error: {tmp_path} has no result files (runs/**/run-*.json)\n"
    status, _, err = _verify(tmp_path / "nope")
    assert status == 2 and "is not a folder" in err


def test_workers_check_files_side_by_side_with_the_same_outcome(campaign):
    second = "runs/paper/remus100/random/run-001.json"
    (campaign / second).parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(SMOKE / second, campaign / second)
    _edit(campaign, lambda d: d["members"][1]["leg_counts"].__setitem__(0, 0))
    serial = _verify(campaign)
    out, err = io.StringIO(), io.StringIO()
    status = main(["verify", str(campaign), "--workers", "2"], stdout=out, stderr=err)
    assert (status, out.getvalue()) == serial[:2]
    assert status == 1 and "1 of 2 result files disagree" in out.getvalue()
    problems = [line for line in err.getvalue().splitlines() if line.startswith("wpgen verify: runs/")]
    assert problems == [line for line in serial[2].splitlines() if line.startswith("wpgen verify: runs/")]
    assert len(problems) == 1 and "member 1: leg counts" in problems[0]


def test_a_bad_worker_count_is_a_usage_error(campaign, capsys):
    assert main(["verify", str(campaign), "--workers", "0"], stdout=io.StringIO(), stderr=io.StringIO()) == 2
    assert "error: argument --workers: workers must be >= 1; got 0" in capsys.readouterr().err


# ---- vector paths: a result is reproducible bit for bit on the path it was made on -------------------
def _stamp(folder: Path, path: str) -> None:
    _edit(folder, lambda d: d["settings"]["versions"].__setitem__("vector_path", path))


def test_a_file_made_on_this_path_is_checked_here_without_a_remark(campaign):
    _stamp(campaign, vector_path())
    status, out, err = _verify(campaign)
    assert status == 0, err
    assert out == "all 12 members of 1 result files agree with this engine\n"
    assert f"[1/1] {RUN}: 12 members, ok (on {vector_path()})" in err


@pytest.mark.slow          # compiles every kernel again for the other vector path (~40 s)
def test_a_file_made_on_another_path_this_cpu_has_is_checked_on_that_path(campaign):
    other = next(p for p in supported_paths() if p != vector_path())      # there is always "scalar"
    _stamp(campaign, other)
    [check] = verify_campaign(campaign)
    assert (check.made_on, check.checked_on, check.ok) == (other, other, True), check.problems
    status, out, err = _verify(campaign)
    assert (status, out) == (0, "all 12 members of 1 result files agree with this engine\n")
    assert f"[1/1] {RUN}: 12 members, ok (on {other})" in err


def test_a_file_made_on_a_path_this_cpu_lacks_is_checked_here_and_the_summary_says_so(campaign, monkeypatch):
    other = "256" if vector_path() == "512" else "512"
    monkeypatch.setattr(vecmath, "supported_paths", lambda: (vector_path(), "scalar"))
    _stamp(campaign, other)
    status, out, err = _verify(campaign)
    assert status == 0, err
    assert out == (f"all 12 members of 1 result files agree with this engine; 1 made on the {other} vector path, "
                   f"checked on {vector_path()} (this CPU has no {other} path: a difference there may be the "
                   f"last bits of the vector maths)\n")
    assert f"[1/1] {RUN}: 12 members, ok (made on {other}, checked on {vector_path()})" in err


def test_this_path_checks_every_file_here(campaign):
    other = next(p for p in supported_paths() if p != vector_path())
    _stamp(campaign, other)
    out, err = io.StringIO(), io.StringIO()
    assert main(["verify", str(campaign), "--this-path"], stdout=out, stderr=err) == 0, err.getvalue()
    assert f"1 made on the {other} vector path, checked on {vector_path()} (as asked: " in out.getvalue()


def test_the_manifest_tells_the_path_of_a_file_that_does_not(campaign):
    manifest = json.loads((SMOKE / "manifest.json").read_text())
    session = next(s for s in manifest["sessions"] if s["started"] <= "2026-12-18T00:28:33" <= s["finished"])
    session["versions"] = {"vector_path": vector_path()}      # the smoke sessions predate the record
    (campaign / "manifest.json").write_text(json.dumps(manifest))
    [check] = verify_campaign(campaign)
    assert (check.made_on, check.checked_on, check.ok) == (vector_path(), vector_path(), True)


def test_the_verify_workers_end_with_wpgen_verify(campaign, monkeypatch):
    # the finding: `wpgen verify --workers 2` killed left its two workers checking files at full
    # CPU, parent 1 (its pool had no initialiser; the plugin's had)
    import wpgen_experiments.verify as verify_module
    from pytest_wpgen.engine.workers import end_with_parent

    initialisers = []
    real = verify_module.ProcessPoolExecutor

    def recording(*args, **kwargs):
        initialisers.append(kwargs.get("initializer"))
        return real(*args, **kwargs)

    monkeypatch.setattr(verify_module, "ProcessPoolExecutor", recording)
    (check,) = verify_campaign(campaign, workers=2)
    assert not check.problems
    assert initialisers == [end_with_parent]
