"""The evaluation campaign: tasks and seeds, resuming, backends, and reports on imperfect folders."""

from __future__ import annotations

import dataclasses
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wpgen_experiments.campaign import (
    MANIFEST_NAME, CampaignSpec, LocalBackend, derive_seed, execute_task, finished_result, group_tasks,
    load_manifest, run_campaign,
)
from wpgen_experiments.commands import main
from wpgen_experiments.report import write_report
from pytest_wpgen.engine import SearchResult, run_search

TINY = dict(vessels=("remus100",), approaches=("comb", "random"), budget=20, result_form="full")


def mtimes(folder: Path) -> dict[str, int]:
    return {p.relative_to(folder).as_posix(): p.stat().st_mtime_ns for p in (folder / "runs").rglob("*.json")}


class Counting:
    """An ``execute`` that counts (and can interrupt) the tasks it runs."""

    def __init__(self, interrupt_at: int | None = None):
        self.keys: list[str] = []
        self.interrupt_at = interrupt_at

    def __call__(self, task):
        if self.interrupt_at is not None and len(self.keys) == self.interrupt_at:
            raise KeyboardInterrupt
        self.keys.append(task.key)
        return execute_task(task)


class KilledWorker:
    """An ``execute`` whose worker process is killed (as by ``kill -9`` or the OOM killer).

    The ``comb`` task's worker dies on its first attempt only; the ``random`` task's
    worker dies on every attempt.
    """

    def __init__(self, folder: Path):
        self.folder = str(folder)

    def __call__(self, task):
        attempts = Path(self.folder) / task.key.replace("/", "_")
        with attempts.open("a") as f:
            f.write("x")
        if task.approach == "random" or len(attempts.read_text()) == 1:
            os.kill(os.getpid(), signal.SIGKILL)
        return execute_task(task)


@pytest.fixture(scope="module")
def campaign(tmp_path_factory) -> Path:
    """A finished tiny campaign: remus100 x (comb, random) x 2 runs x 20 simulations."""
    folder = tmp_path_factory.mktemp("campaign") / "c"
    outcome = run_campaign(CampaignSpec(runs=2, **TINY), folder)
    assert outcome.complete and len(outcome.ran) == 4
    return folder


# ---- tasks and seeds -------------------------------------------------------------------------
def test_task_seeds_are_derived_from_base_vessel_approach_and_run():
    assert derive_seed(0, "mariner", "comb", 3) == derive_seed(0, "mariner", "comb", 3)
    seeds = {derive_seed(b, v, a, r) for b in (0, 1) for v in ("mariner", "remus100")
             for a in ("seed", "comb", "rnd", "random") for r in range(5)}
    assert len(seeds) == 2 * 2 * 4 * 5
    assert all(0 <= s < 2 ** 32 for s in seeds)


def test_tasks_are_run_major_so_a_partial_campaign_stays_balanced():
    spec = CampaignSpec(vessels=("mariner", "remus100"), approaches=("seed", "random"), runs=2, budget=10)
    assert [t.key for t in spec.tasks()] == [
        "paper/mariner/seed/run-000", "paper/mariner/random/run-000", "paper/remus100/seed/run-000",
        "paper/remus100/random/run-000", "paper/mariner/seed/run-001", "paper/mariner/random/run-001",
        "paper/remus100/seed/run-001", "paper/remus100/random/run-001",
    ]
    assert spec.tasks()[0].relpath == "runs/paper/mariner/seed/run-000.json"
    assert spec.tasks()[0].seed == derive_seed(0, "mariner", "seed", 0)


@pytest.mark.parametrize("change, message", [
    (dict(vessels=("titanic",)), "unknown vessel"),
    (dict(approaches=("comb", "comb")), "twice"),
    (dict(approaches=("nsga3",)), "unknown approach"),
    (dict(runs=0), "runs"),
    (dict(budget=5), "smaller than pop_size"),
    (dict(seed=-1), "seed"),
    (dict(profiles=("matlab",)), "unknown profile"),
    (dict(result_form="tiny"), "unknown result form"),
])
def test_bad_specs_are_refused_naming_the_value(change, message):
    with pytest.raises(ValueError, match=message):
        CampaignSpec(**{**dict(runs=1, **TINY), **change})


# ---- resuming --------------------------------------------------------------------------------
def test_the_campaign_writes_one_result_per_task_and_a_manifest(campaign):
    spec = CampaignSpec(runs=2, **TINY)
    for task in spec.tasks():
        ok, why = finished_result(task, campaign / task.relpath)
        assert ok, why
        res = SearchResult.load(campaign / task.relpath)
        assert (res.vessel, res.strategy, res.seed, res.n_evaluations) == (task.vessel, task.approach, task.seed, 20)
    manifest = load_manifest(campaign)
    assert manifest["spec"] == spec.to_dict()
    assert [t["status"] for t in manifest["tasks"]] == ["done"] * 4
    assert [t["seed"] for t in manifest["tasks"]] == [t.seed for t in spec.tasks()]
    assert "SeedSequence" in manifest["seed_rule"] and manifest["versions"]["pymoo"]


def test_rerunning_a_finished_campaign_recomputes_nothing(campaign, tmp_path):
    folder = tmp_path / "c"
    shutil.copytree(campaign, folder)
    before = mtimes(folder)
    counting = Counting()
    outcome = run_campaign(CampaignSpec(runs=2, **TINY), folder, execute=counting)
    assert counting.keys == [] and outcome.ran == ()
    assert len(outcome.skipped) == 4
    assert mtimes(folder) == before


def test_more_runs_only_run_the_new_tasks(campaign, tmp_path):
    folder = tmp_path / "c"
    shutil.copytree(campaign, folder)
    before = mtimes(folder)
    counting = Counting()
    run_campaign(CampaignSpec(runs=3, **TINY), folder, execute=counting)
    assert counting.keys == ["paper/remus100/comb/run-002", "paper/remus100/random/run-002"]
    after = mtimes(folder)
    assert {k: after[k] for k in before} == before


def test_an_interrupted_campaign_keeps_finished_runs_and_resumes(tmp_path):
    folder = tmp_path / "c"
    spec = CampaignSpec(runs=1, **TINY)
    first = run_campaign(spec, folder, execute=Counting(interrupt_at=1))       # Ctrl-C during task 2
    assert first.interrupted and first.ran == ("paper/remus100/comb/run-000",)
    assert list(mtimes(folder)) == ["runs/paper/remus100/comb/run-000.json"]
    before = mtimes(folder)
    counting = Counting()
    second = run_campaign(spec, folder, execute=counting)
    assert counting.keys == ["paper/remus100/random/run-000"] and second.complete
    assert mtimes(folder)["runs/paper/remus100/comb/run-000.json"] \
        == before["runs/paper/remus100/comb/run-000.json"]
    sessions = load_manifest(folder)["sessions"]
    assert [s["interrupted"] for s in sessions] == [True, False]
    assert [s["skipped"] for s in sessions] == [0, 1]


def test_a_killed_campaign_process_resumes_without_rerunning_finished_tasks(tmp_path):
    folder = tmp_path / "c"
    cmd = [sys.executable, "-m", "wpgen_experiments", "experiment", "--vessels", "remus100",
           "--approaches", "comb,random", "--runs", "2", "--budget", "20", "--workers", "1",
           "--result-form", "full", "--out", str(folder)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not ((folder / "runs").exists() and mtimes(folder)):
            assert proc.poll() is None, "the campaign ended before it could be killed"
            assert time.monotonic() < deadline, "no result file within 120 s"
            time.sleep(0.02)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    finished = mtimes(folder)
    assert 0 < len(finished) < 4
    for rel in finished:
        SearchResult.load(folder / rel)                   # complete, readable
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    after = mtimes(folder)
    assert len(after) == 4
    assert {k: after[k] for k in finished} == finished    # not recomputed
    assert load_manifest(folder)["sessions"][-1]["skipped"] == len(finished)


def test_an_invalid_file_in_place_of_a_result_is_set_aside_and_rerun(tmp_path):
    folder = tmp_path / "c"
    spec = CampaignSpec(runs=1, **TINY)
    task = spec.tasks()[0]
    (folder / task.relpath).parent.mkdir(parents=True)
    (folder / task.relpath).write_text('{"format": "pytest-wpgen/search-result/1", "vess')
    (folder / MANIFEST_NAME).write_text(json.dumps({"format": "pytest-wpgen/campaign/1", "spec": spec.to_dict()}))
    outcome = run_campaign(spec, folder)
    assert set(outcome.replaced) == {task.key} and "unreadable" in outcome.replaced[task.key]
    assert finished_result(task, folder / task.relpath)[0]
    assert (folder / (task.relpath + ".bad")).exists()


def test_a_result_with_non_numeric_fields_is_not_taken_for_finished(campaign, tmp_path):
    folder = tmp_path / "c"
    shutil.copytree(campaign, folder)
    task = CampaignSpec(runs=2, **TINY).tasks()[0]
    data = json.loads((folder / task.relpath).read_text())
    data["cases"][3]["dist"] = "far"                # the counts are right, a value is not a number
    (folder / task.relpath).write_text(json.dumps(data))
    assert not finished_result(task, folder / task.relpath)[0]
    outcome = run_campaign(CampaignSpec(runs=2, **TINY), folder)
    assert tuple(outcome.ran) == (task.key,) and "far" in outcome.replaced[task.key]
    assert finished_result(task, folder / task.relpath)[0]


def test_a_folder_of_another_campaign_is_refused(campaign):
    with pytest.raises(ValueError, match="budget 30 .the campaign has 20"):
        run_campaign(CampaignSpec(runs=1, **{**TINY, "budget": 30}), campaign)


def test_a_non_empty_folder_without_manifest_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="no manifest.json"):
        run_campaign(CampaignSpec(runs=1, **TINY), tmp_path)


# ---- backends --------------------------------------------------------------------------------
def test_local_processes_give_the_same_results_as_in_process(campaign, tmp_path):
    spec = CampaignSpec(runs=1, **TINY)
    outcome = run_campaign(spec, tmp_path / "p", backend=LocalBackend(2))
    assert outcome.complete and sorted(outcome.ran) == sorted(t.key for t in spec.tasks())
    for task in spec.tasks():
        assert SearchResult.load(tmp_path / "p" / task.relpath) == SearchResult.load(campaign / task.relpath)
    assert load_manifest(tmp_path / "p")["sessions"][0]["backend"] == "local processes (2)"


class Sleeping:
    """An ``execute`` that notes its worker's pid and then sleeps (a long search)."""

    def __init__(self, folder: Path):
        self.folder = str(folder)

    def __call__(self, task):
        (Path(self.folder) / f"pid-{os.getpid()}").write_text(task.key)
        time.sleep(120)
        return execute_task(task)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as f:                 # a zombie is not running
        return f.read().rsplit(")", 1)[1].split()[0] != "Z"


@pytest.mark.timeout(120)
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_an_interrupt_ends_the_running_worker_processes_at_once(tmp_path):
    # the finding: `kill` of `wpgen experiment` printed "interrupted" and then waited for the
    # running searches to end (the pool had forgotten its processes when asked to end them)
    spec = CampaignSpec(runs=2, **TINY)

    def interrupt_once_both_workers_sleep(*_):
        # a loaded machine (or Python 3.13's slower start) may take long to start them: wait for both
        if len(list(tmp_path.glob("pid-*"))) >= 2:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, interrupt_once_both_workers_sleep)
    started = time.perf_counter()
    try:
        signal.setitimer(signal.ITIMER_REAL, 1.0, 0.2)
        outcome = run_campaign(spec, tmp_path / "c", backend=LocalBackend(2), execute=Sleeping(tmp_path))
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)
    assert outcome.interrupted and not outcome.ran
    pids = [int(p.name.split("-")[1]) for p in tmp_path.glob("pid-*")]
    assert len(pids) == 2
    deadline = time.perf_counter() + 10.0
    while any(_alive(pid) for pid in pids) and time.perf_counter() < deadline:
        time.sleep(0.1)
    assert not any(_alive(pid) for pid in pids)
    assert time.perf_counter() - started < 40.0


@pytest.mark.timeout(240)
def test_a_killed_worker_process_is_rerun_or_failed_clearly_never_a_hang(tmp_path):
    spec = CampaignSpec(runs=1, **TINY)
    outcome = run_campaign(spec, tmp_path / "c", backend=LocalBackend(2), execute=KilledWorker(tmp_path))
    assert outcome.ran == (spec.tasks()[0].key,)                    # re-run after its worker was killed
    assert finished_result(spec.tasks()[0], tmp_path / "c" / spec.tasks()[0].relpath)[0]
    (error,) = outcome.failed.values()
    assert "worker process died" in error and "3 times" in error


# ---- searches sharing batches -------------------------------------------------------------------
def test_tasks_are_grouped_by_vessel_in_campaign_order():
    spec = CampaignSpec(vessels=("remus100", "npsauv"), approaches=("comb", "rnd", "random"), runs=2, budget=10)
    tasks = spec.tasks()
    groups = group_tasks(tasks, 4)
    assert [t for g in groups for t in g.tasks] != list(tasks)        # regrouped ...
    assert sorted(t.key for g in groups for t in g.tasks) == sorted(t.key for t in tasks)   # ... every task once
    assert all(len({t.vessel for t in g.tasks}) == 1 and 1 <= len(g.tasks) <= 4 for g in groups)
    assert [len(g.tasks) for g in groups] == [4, 4, 2, 2]
    assert [g.key for g in groups][:2] == ["paper/remus100/comb/run-000 (+3)", "paper/npsauv/comb/run-000 (+3)"]
    assert [g.tasks[0] for g in group_tasks(tasks, 1)] == list(tasks)


def test_searches_run_together_give_the_results_they_give_alone(campaign, tmp_path):
    spec = CampaignSpec(runs=2, **TINY)
    outcome = run_campaign(spec, tmp_path / "s", share=3)
    assert outcome.complete and sorted(outcome.ran) == sorted(t.key for t in spec.tasks())
    for task in spec.tasks():
        together, alone = (json.loads((root / task.relpath).read_text()) for root in (tmp_path / "s", campaign))
        together.pop("timing", None)
        alone.pop("timing", None)
        assert together == alone


def test_the_command_line_runs_shared_searches(campaign, tmp_path, capsys):
    status = main(["experiment", "--vessels", "remus100", "--approaches", "comb,random", "--runs", "1",
                   "--budget", "20", "--workers", "1", "--share", "2", "--quiet", "--result-form", "full",
                   "--out", str(tmp_path / "s")])
    assert status == 0, capsys.readouterr().err
    for task in CampaignSpec(runs=1, **TINY).tasks():
        assert SearchResult.load(tmp_path / "s" / task.relpath) == SearchResult.load(campaign / task.relpath)
    assert "--share 2" in " ".join(load_manifest(tmp_path / "s")["sessions"][0]["command"])
    write_report(tmp_path / "s", tmp_path / "report", plots=False)
    runs = (tmp_path / "report" / "tables" / "runs.md").read_text()
    assert runs.count(" (2 together) |") == 2                  # one wall time for the two searches, said so


def test_each_session_records_its_vector_path_and_the_report_tells_mixed_paths_apart(campaign, tmp_path):
    from pytest_wpgen.vessels.kernel import vector_path

    sessions = load_manifest(campaign)["sessions"]
    assert sessions[-1]["versions"]["vector_path"] == vector_path()      # results differ across paths
    folder = tmp_path / "mixed"
    shutil.copytree(campaign, folder)
    manifest = load_manifest(folder)
    other = "256" if vector_path() == "512" else "512"                  # a path this machine is not on
    first = dict(manifest["sessions"][0], versions={**manifest["sessions"][0]["versions"], "vector_path": other})
    manifest["sessions"] = [first, *manifest["sessions"]]
    (folder / "manifest.json").write_text(json.dumps(manifest))
    write_report(folder, tmp_path / "report", plots=False)
    report = (tmp_path / "report" / "report.md").read_text()
    assert f"- vector paths: {other} in session(s) 1; {vector_path()} in session(s) 2" in report


def test_sharing_needs_the_default_searches(tmp_path):
    with pytest.raises(ValueError, match="a custom execute runs one task at a time"):
        run_campaign(CampaignSpec(runs=1, **TINY), tmp_path / "x", execute=Counting(), share=2)
    with pytest.raises(ValueError, match="share must be >= 1"):
        run_campaign(CampaignSpec(runs=1, **TINY), tmp_path / "y", share=0)


def test_dask_local_cluster_backend_through_the_command_line(campaign, tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) \
            as cluster:
        status = main(["experiment", "--vessels", "remus100", "--approaches", "comb,random", "--runs", "1",
                       "--budget", "20", "--scheduler", cluster.scheduler_address, "--quiet", "--result-form", "full",
                       "--out", str(tmp_path / "d")])
    assert status == 0, capsys.readouterr().err
    for task in CampaignSpec(runs=1, **TINY).tasks():
        assert SearchResult.load(tmp_path / "d" / task.relpath) == SearchResult.load(campaign / task.relpath)
    manifest = load_manifest(tmp_path / "d")
    assert manifest["sessions"][0]["backend"].startswith("dask.distributed (tcp://")
    assert "--scheduler" in manifest["sessions"][0]["command"]


# ---- the command line ---------------------------------------------------------------------------
@pytest.mark.parametrize("argv, message", [
    (["experiment", "--vessels", "titanic"], "unknown vessel titanic"),
    (["experiment", "--approaches", "comb,nsga3"], "unknown approach nsga3"),
    (["experiment", "--runs", "0"], "--runs"),
    (["experiment", "--budget", "ten"], "--budget"),
    (["experiment", "--budget", "5"], "smaller than pop_size"),
    (["experiment", "--workers", "0"], "--workers"),
    (["experiment", "--share", "0"], "--share"),
    (["experiment", "--scheduler", "nowhere"], "scheduler address"),
    (["report", "/no/such/folder"], "not a folder"),
    (["report", ".", "--alpha", "2"], "--alpha"),
])
def test_bad_command_line_values_exit_2_with_one_line(argv, message, tmp_path, capsys):
    if argv[0] == "experiment":
        argv = argv + ["--out", str(tmp_path / "x")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_experiment_in_a_folder_of_another_campaign_exits_2(campaign, capsys):
    assert main(["experiment", "--vessels", "remus100", "--approaches", "comb", "--runs", "1", "--budget", "30",
                 "--out", str(campaign)]) == 2
    err = capsys.readouterr().err
    assert "other settings" in err and err.count("\n") == 1


# ---- reports ---------------------------------------------------------------------------------------
@pytest.fixture
def messy(campaign, tmp_path) -> Path:
    """The tiny campaign plus every kind of file a report must skip."""
    folder = tmp_path / "c"
    shutil.copytree(campaign, folder)
    runs = folder / "runs" / "paper" / "remus100"
    good = SearchResult.load(runs / "comb" / "run-000.json")
    (folder / "notes.txt").write_text("my notes")                                         # foreign
    (runs / "comb" / "run-000.json.x1y2.tmp").write_text('{"format": "pytest')            # partial write
    (runs / "comb" / "other.json").write_text(json.dumps({"format": "someone/else", "x": 1}))   # foreign JSON
    text = (runs / "random" / "run-000.json").read_text()
    (runs / "random" / "run-007.json").write_text(text[: len(text) // 2])                  # truncated
    shutil.copy(runs / "random" / "run-001.json", runs / "random" / "copy.json")          # duplicate
    diverged = dataclasses.replace(good, seed=111, cases=tuple(dataclasses.replace(c, diverged=True)
                                                               for c in good.cases))
    diverged.save(runs / "comb" / "run-008.json")                                          # no feasible case
    delta = dataclasses.replace(good, seed=222, settings={**good.settings, "delta": 99.0})
    delta.save(runs / "comb" / "run-009.json")                                             # other settings
    short = run_search("remus100", strategy="random", budget=10, seed=333)
    short.save(runs / "random" / "run-010.json")                                           # other budget
    cut = dataclasses.replace(good, seed=444, cases=good.cases[:15],
                              final_population=tuple(i for i in good.final_population if i < 15))
    cut.save(runs / "comb" / "run-011.json")                                               # incomplete
    return folder


def test_report_uses_the_valid_runs_and_says_what_it_skipped(messy):
    summary = write_report(messy, plots=False)
    assert summary.used == 4
    reasons = {s.file: s.reason for s in summary.skipped}
    r = "runs/paper/remus100"
    assert set(reasons) == {
        "notes.txt", f"{r}/comb/run-000.json.x1y2.tmp", f"{r}/comb/other.json",
        f"{r}/random/run-007.json", f"{r}/random/run-001.json", f"{r}/comb/run-008.json",
        f"{r}/comb/run-009.json", f"{r}/random/run-010.json", f"{r}/comb/run-011.json",
    }
    assert "foreign file" in reasons["notes.txt"]
    assert "partial file" in reasons[f"{r}/comb/run-000.json.x1y2.tmp"]
    assert "not a pytest-wpgen search result" in reasons[f"{r}/comb/other.json"]
    assert "not valid JSON" in reasons[f"{r}/random/run-007.json"]
    assert f"duplicate of {r}/random/copy.json" in reasons[f"{r}/random/run-001.json"]
    assert "no feasible case" in reasons[f"{r}/comb/run-008.json"]
    assert "settings differ" in reasons[f"{r}/comb/run-009.json"] and "delta" in reasons[f"{r}/comb/run-009.json"]
    assert "budget 10 (the manifest says 20)" in reasons[f"{r}/random/run-010.json"]
    assert "incomplete run: 15 of 20" in reasons[f"{r}/comb/run-011.json"]
    page = (summary.out / "report.md").read_text()
    assert "Skipped 9 file(s)" in page and "no feasible case" in page


def test_report_writes_the_tables_and_plots(campaign, tmp_path):
    out = tmp_path / "report"
    summary = write_report(campaign, out)
    names = {p.relative_to(out).as_posix() for p in summary.written}
    for table in ("rq1_rq2", "rq3_subpaths", "rq3_unique_paths", "hypervolume", "runs"):
        assert {f"tables/{table}.md", f"tables/{table}.csv"} <= names
    assert {"plots/hv_boxplots.png", "plots/front_remus100.png", "plots/paths_remus100.png", "report.md"} <= names
    assert all((out / n).stat().st_size > 0 for n in names)
    rq = (out / "tables" / "rq1_rq2.csv").read_text().splitlines()
    assert rq[0].startswith("vessel,a,b,best,strength,p_value,a12")
    assert rq[1].startswith("remus100,random,comb,")                # the paper's pair order: RS first
    md = (out / "tables" / "rq1_rq2.md").read_text()
    assert "| AV | A | B | Best approach | Strength |" in md and "| Remus100 | RS | WPgen_comb |" in md
    unique = (out / "tables" / "rq3_unique_paths.csv").read_text()
    assert ",74,7," in unique                                        # 2^6 + 2 * 5 path types for N = 7


def test_report_is_the_same_from_the_files_alone(campaign, tmp_path):
    a = write_report(campaign, tmp_path / "a", plots=False)
    b = write_report(campaign, tmp_path / "b", plots=False)
    for p in a.written:
        rel = p.relative_to(a.out)
        assert (b.out / rel).read_text() == p.read_text()


def test_the_report_says_how_much_searching_the_campaign_took(campaign, tmp_path):
    files = sorted((campaign / "runs").rglob("run-*.json"))
    timings = [json.loads(f.read_text())["timing"] for f in files]
    total = sum(t["wall"] / t.get("searches", 1) for t in timings)
    write_report(campaign, tmp_path / "r", plots=False)
    page = (tmp_path / "r" / "report.md").read_text()
    assert total < 3600                                              # a small campaign says seconds
    assert (f"- compute: {total:.0f} worker-seconds of searching over {len(files)} runs (a batch's wall "
            f"time shared equally among its searches); median per run: Remus100 ") in page


def test_report_of_a_folder_without_results_exits_2(tmp_path, capsys):
    (tmp_path / "junk.json").write_text("[]")
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "no usable search result" in err and "junk.json" in err and err.count("\n") == 1


def test_the_reports_fast_reader_agrees_with_search_result(campaign):
    from wpgen_experiments.results import summarise_result, summarise_result_json

    path = campaign / "runs" / "paper" / "remus100" / "comb" / "run-000.json"
    fast = summarise_result_json(json.loads(path.read_text()), "x/run-000.json")
    full = summarise_result(SearchResult.load(path), "x/run-000.json")
    # the JSON also carries the front members' classes under every profile (a SearchResult does not)
    assert dataclasses.replace(fast, classes={}) == dataclasses.replace(full, classes={})
    assert {k: fast.classes[k] for k in full.classes} == full.classes
    assert {("final-population", "authors-code"), ("archive", "paper")} <= set(fast.classes)
    assert fast.front == SearchResult.load(path).archive_front and fast.run == 0
    assert fast.final_front == SearchResult.load(path).final_front


# ---- untrusted files stay untrusted (issue 21) ------------------------------------------------
DEEP = "[" * 100_000 + "]" * 100_000


def test_a_crafted_vessel_name_never_writes_outside_the_campaign(campaign, tmp_path):
    # the finding: a run file whose "vessel" was "x/../../../../../elsewhere/PWNED" made
    # `wpgen report` write PWNED.png outside the campaign folder
    folder = tmp_path / "nest" / "deeper" / "c"
    shutil.copytree(campaign, folder)
    run = folder / "runs" / "paper" / "remus100" / "comb" / "run-000.json"
    data = json.loads(run.read_text())
    data["vessel"] = "x/../../../../../elsewhere/PWNED"
    run.write_text(json.dumps(data))
    summary = write_report(folder, plots=True)
    reasons = {s.file: s.reason for s in summary.skipped}
    assert "is not a plain name" in reasons["runs/paper/remus100/comb/run-000.json"]
    assert not [p for p in tmp_path.rglob("*PWNED*")]
    assert not (tmp_path / "elsewhere").exists()


def test_a_deeply_nested_run_file_is_skipped_and_the_campaign_resumes(campaign, tmp_path, capsys):
    # the finding: '[' * 100000 + ']' * 100000 as a run file: a RecursionError traceback from
    # wpgen report, verify and the resumed experiment - the campaign could not resume
    from pytest_wpgen.cli import main as wpgen

    folder = tmp_path / "c"
    shutil.copytree(campaign, folder)
    run = folder / "runs" / "paper" / "remus100" / "random" / "run-001.json"
    run.write_text(DEEP)
    summary = write_report(folder, plots=False)
    assert "not valid JSON" in {s.file: s.reason for s in summary.skipped}["runs/paper/remus100/random/run-001.json"]
    assert wpgen(["verify", str(folder)]) in (0, 1)
    outcome = run_campaign(CampaignSpec(runs=2, **TINY), folder)
    assert outcome.complete and tuple(outcome.ran) == ("paper/remus100/random/run-001",)
    assert "RecursionError" not in capsys.readouterr().err


def test_workers_read_a_scheduler_address_as_wpgen_search_does(monkeypatch, tmp_path):
    """``--workers`` has one reading for every command: an address means that cluster (``--scheduler``)."""
    from wpgen_experiments import campaign, commands

    chosen = {}

    def make_backend(workers="auto", scheduler=None):
        chosen.update(workers=workers, scheduler=scheduler)
        raise ValueError("stop here")
    monkeypatch.setattr(campaign, "make_backend", make_backend)
    err = io.StringIO()
    parser = commands.build_parser()
    args = parser.parse_args(["experiment", "--workers", "tcp://10.0.0.1:8786", "--out", str(tmp_path)])
    assert commands.experiment_command(args, io.StringIO(), err) == 2
    assert chosen == {"workers": 1, "scheduler": "tcp://10.0.0.1:8786"}
    args = parser.parse_args(["experiment", "--workers", "tcp://10.0.0.1:8786", "--scheduler", "tcp://10.0.0.2:8786",
                              "--out", str(tmp_path)])
    assert commands.experiment_command(args, io.StringIO(), err) == 2
    assert "name two clusters" in err.getvalue()


def test_a_run_made_under_an_earlier_reading_of_its_profile_is_made_again(campaign, tmp_path):
    # the finding: a campaign checked a run file's profile by name only, so resuming after the
    # authors-code profile began to follow their seeding and front would have kept the old runs
    folder = tmp_path / "c"
    shutil.copytree(campaign, folder)
    task = CampaignSpec(runs=2, **TINY).tasks()[0]
    data = json.loads((folder / task.relpath).read_text())
    data["settings"]["profile"]["seeding"] = "plan-mutants"         # another reading, the same name
    (folder / task.relpath).write_text(json.dumps(data))
    ok, why = finished_result(task, folder / task.relpath)
    assert not ok and "made under an earlier reading of profile 'paper' (seeding differ" in why
    data["settings"]["profile"].pop("seeding")                      # a file from before the field: its default
    (folder / task.relpath).write_text(json.dumps(data))
    assert finished_result(task, folder / task.relpath)[0]
    data["settings"]["profile"]["hypervolume"] = "ratio-to-max"      # how results are read: the run stands
    (folder / task.relpath).write_text(json.dumps(data))
    assert finished_result(task, folder / task.relpath)[0]


def test_a_campaign_worker_ends_with_its_coordinator(monkeypatch):
    # the finding: a coordinator killed outright (not Ctrl-C) left its workers running, parent 1
    import signal

    import pytest_wpgen.engine.workers as workers
    from wpgen_experiments import campaign as campaign_module

    called = []
    monkeypatch.setattr(workers, "end_with_parent", lambda: called.append(True))
    previous = signal.getsignal(signal.SIGINT)
    try:
        campaign_module._ignore_sigint()          # the initialiser of every LocalBackend pool
    finally:
        signal.signal(signal.SIGINT, previous)
    assert called == [True]
