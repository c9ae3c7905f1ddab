"""The example database: a folder per test, a create-only file per example, replay bookkeeping,
corrupted files set aside, concurrent writers that never lose each other's failures."""

from __future__ import annotations

import json
import multiprocessing

from pytest_wpgen.testing.database import KEEP_PASSING_RUNS, MAX_EXAMPLES, ExampleDatabase, StoredExample

CONFIG = {"vessel": "mariner", "navigation": "MarinerNavigation()"}


def test_round_trip(tmp_path):
    db = ExampleDatabase(tmp_path)
    example = StoredExample.new([[0, 0], [1, 2]])
    folder = db.save("tests/test_a.py::test_x[1]", CONFIG, [example])
    assert folder.is_dir() and "[" not in folder.name and "/" not in folder.name
    assert db.path_for("tests/test_a.py::test_x[1]", CONFIG, example).exists()
    loaded, problems = db.load("tests/test_a.py::test_x[1]", CONFIG)
    assert problems == [] and loaded == [example]
    assert not list(tmp_path.rglob("*.tmp"))


def test_keyed_by_test_and_configuration(tmp_path):
    db = ExampleDatabase(tmp_path)
    db.save("t::a", CONFIG, [StoredExample.new([[0, 0], [1, 2]])])
    assert db.load("t::b", CONFIG) == ([], [])
    assert db.load("t::a", {**CONFIG, "navigation": "other"}) == ([], [])


def test_ids_that_sanitise_alike_get_folders_of_their_own(tmp_path):
    db = ExampleDatabase(tmp_path)
    ids = ["t.py::x[a b]", "t.py::x[a_b]", "t.py::x[a/b]", "a/b/t.py::x", "a_b/t.py::x", ".."]
    assert len({db.folder_for(i, CONFIG) for i in ids}) == len(ids)


def test_an_example_file_is_named_by_its_waypoints_and_never_rewritten(tmp_path):
    db = ExampleDatabase(tmp_path)
    example = StoredExample.new([[0, 0], [1, 2]])
    db.save("t::a", CONFIG, [example])
    path = db.path_for("t::a", CONFIG, example)
    before = (path.read_text(), path.stat().st_ino)
    db.save("t::a", CONFIG, [example.failed_again(), example.passed()])
    assert (path.read_text(), path.stat().st_ino) == before          # only the history changed
    assert db.load("t::a", CONFIG)[0][0].passes == 1


def test_a_passing_example_expires_after_the_configured_runs(tmp_path):
    db = ExampleDatabase(tmp_path)
    example = StoredExample.new([[0, 0], [1, 2]])
    for _ in range(KEEP_PASSING_RUNS - 1):
        example = example.passed()
    db.save("t::a", CONFIG, [example])
    assert db.load("t::a", CONFIG)[0] == [example]
    assert db.save("t::a", CONFIG, [example.passed()]) is None
    assert db.load("t::a", CONFIG) == ([], [])
    assert not any(tmp_path.iterdir())
    assert example.passed().failed_again().passes == 0


def test_keeps_at_most_the_newest_examples(tmp_path):
    db = ExampleDatabase(tmp_path)
    examples = [StoredExample(((0.0, 0.0), (float(i), 1.0)), "2026", f"2026-01-{i:02d}") for i in range(1, 31)]
    db.save("t::a", CONFIG, examples)
    kept, _ = db.load("t::a", CONFIG)
    assert len(kept) == MAX_EXAMPLES and max(e.last_failed for e in kept) == "2026-01-30"


def test_saving_never_removes_an_example_it_was_not_given(tmp_path):
    # the finding: two pytest processes on one project at once; the file ended with the second's
    # examples only (read-modify-write without a lock): the first's failures, "stored", were gone
    first, second = ExampleDatabase(tmp_path), ExampleDatabase(tmp_path)
    seen_by_first, _ = first.load("t::a", CONFIG)                       # both start with nothing stored
    seen_by_second, _ = second.load("t::a", CONFIG)
    mine = [StoredExample.new([[0, 0], [float(i), 1.0]]) for i in range(6)]
    theirs = [StoredExample.new([[0, 0], [float(i), 2.0]]) for i in range(7)]
    first.save("t::a", CONFIG, [*seen_by_first, *mine])
    second.save("t::a", CONFIG, [*seen_by_second, *theirs])
    kept, _ = ExampleDatabase(tmp_path).load("t::a", CONFIG)
    assert {e.waypoints for e in kept} == {e.waypoints for e in mine + theirs}


def _store(root: str, offset: float, count: int) -> None:
    db = ExampleDatabase(root)
    for i in range(count):
        seen, _ = db.load("t::a", CONFIG)
        db.save("t::a", CONFIG, [*seen, StoredExample.new([[0, 0], [float(i), offset]])])


def test_concurrent_processes_keep_every_failure(tmp_path):
    context = multiprocessing.get_context("spawn")
    workers = [context.Process(target=_store, args=(str(tmp_path), float(k), 5)) for k in range(3)]
    for w in workers:
        w.start()
    for w in workers:
        w.join(60)
    assert all(w.exitcode == 0 for w in workers)
    kept, problems = ExampleDatabase(tmp_path).load("t::a", CONFIG)
    assert problems == [] and len(kept) == 15


def test_two_ci_jobs_folders_merge_by_copying(tmp_path):
    import shutil

    a, b = tmp_path / "a", tmp_path / "b"
    ExampleDatabase(a).save("t::a", CONFIG, [StoredExample.new([[0, 0], [1, 1]])])
    ExampleDatabase(b).save("t::a", CONFIG, [StoredExample.new([[0, 0], [2, 2]])])
    shutil.copytree(b, a, dirs_exist_ok=True)
    assert len(ExampleDatabase(a).load("t::a", CONFIG)[0]) == 2


def test_a_corrupted_file_is_reported_not_fatal_and_set_aside(tmp_path):
    db = ExampleDatabase(tmp_path)
    good = StoredExample.new([[0, 0], [1, 2]])
    folder = db.save("t::a", CONFIG, [good])
    (folder / "0123.json").write_text("{ not json")
    examples, problems = db.load("t::a", CONFIG)
    assert examples == [good] and "skipped corrupted example file" in problems[0]
    assert (folder / "0123.json.corrupt").read_text() == "{ not json"
    assert db.load("t::a", CONFIG) == ([good], [])


def test_a_deeply_nested_file_is_set_aside_like_any_corrupted_one(tmp_path):
    # the finding: '[' * 100000 + ']' * 100000 raised RecursionError before any case was
    # checked, on every run (the file was never set aside)
    db = ExampleDatabase(tmp_path)
    folder = db.folder_for("t::a", CONFIG)
    folder.mkdir(parents=True)
    (folder / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    examples, problems = db.load("t::a", CONFIG)
    assert examples == [] and "skipped corrupted example file" in problems[0]
    assert (folder / "deep.json.corrupt").exists() and db.load("t::a", CONFIG) == ([], [])


def test_an_example_of_another_test_is_not_replayed(tmp_path):
    db = ExampleDatabase(tmp_path)
    example = StoredExample.new([[0, 0], [1, 2]])
    db.save("t::a", CONFIG, [example])
    path = db.path_for("t::a", CONFIG, example)
    data = json.loads(path.read_text())
    data["test"] = "t::other"
    path.write_text(json.dumps(data))
    examples, problems = db.load("t::a", CONFIG)
    assert examples == [] and "belongs to t::other" in problems[0]


def test_a_version_1_file_is_read_and_moved_into_the_folder(tmp_path):
    db = ExampleDatabase(tmp_path)
    old = db._v1_paths("t::a", CONFIG)[0]
    old.write_text(json.dumps({"version": 1, "test": "t::a", "configuration": CONFIG, "examples": [
        {"waypoints": [[0, 0], [1, 2]], "first_failed": "2026-01-01", "last_failed": "2026-01-02", "passes": 1}]}))
    (example,), problems = db.load("t::a", CONFIG)
    assert problems == [] and example.passes == 1 and example.last_failed == "2026-01-02"
    db.save("t::a", CONFIG, [example])
    assert not old.exists() and db.load("t::a", CONFIG) == ([example], [])
