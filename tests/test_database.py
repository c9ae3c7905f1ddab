"""The example database: atomic JSON files, replay bookkeeping, corrupted files skipped."""

from __future__ import annotations

import json

from pytest_wpgen.database import KEEP_PASSING_RUNS, MAX_EXAMPLES, ExampleDatabase, StoredExample

CONFIG = {"vessel": "mariner", "navigation": "MarinerNavigation()"}


def test_round_trip(tmp_path):
    db = ExampleDatabase(tmp_path)
    example = StoredExample.new([[0, 0], [1, 2]])
    path = db.save("tests/test_a.py::test_x[1]", CONFIG, [example])
    assert path.exists() and "[" not in path.name and "/" not in path.name
    loaded, problems = db.load("tests/test_a.py::test_x[1]", CONFIG)
    assert problems == [] and loaded == [example]
    assert not list(tmp_path.glob(".tmp-*"))


def test_keyed_by_test_and_configuration(tmp_path):
    db = ExampleDatabase(tmp_path)
    db.save("t::a", CONFIG, [StoredExample.new([[0, 0], [1, 2]])])
    assert db.load("t::b", CONFIG) == ([], [])
    assert db.load("t::a", {**CONFIG, "navigation": "other"}) == ([], [])


def test_a_passing_example_expires_after_the_configured_runs(tmp_path):
    db = ExampleDatabase(tmp_path)
    example = StoredExample.new([[0, 0], [1, 2]])
    for _ in range(KEEP_PASSING_RUNS - 1):
        example = example.passed()
    db.save("t::a", CONFIG, [example])
    assert db.load("t::a", CONFIG)[0] == [example]
    assert db.save("t::a", CONFIG, [example.passed()]) is None
    assert db.load("t::a", CONFIG) == ([], [])
    assert example.passed().failed_again().passes == 0


def test_keeps_at_most_the_newest_examples(tmp_path):
    db = ExampleDatabase(tmp_path)
    examples = [StoredExample([[0.0, 0.0], [float(i), 1.0]], "2026", f"2026-01-{i:02d}") for i in range(1, 31)]
    db.save("t::a", CONFIG, examples)
    kept, _ = db.load("t::a", CONFIG)
    assert len(kept) == MAX_EXAMPLES and kept[-1].last_failed == "2026-01-30"


def test_a_corrupted_file_is_reported_not_fatal_and_kept_aside(tmp_path):
    db = ExampleDatabase(tmp_path)
    path = db.path_for("t::a", CONFIG)
    tmp_path.mkdir(exist_ok=True)
    path.write_text("{ not json")
    examples, problems = db.load("t::a", CONFIG)
    assert examples == [] and "skipped corrupted example file" in problems[0]
    db.save("t::a", CONFIG, [StoredExample.new([[0, 0], [1, 2]])])
    assert path.with_suffix(".json.corrupt").read_text() == "{ not json"
    assert json.loads(path.read_text())["version"] == 1


def test_a_deeply_nested_file_is_set_aside_like_any_corrupted_one(tmp_path):
    # the finding: '[' * 100000 + ']' * 100000 raised RecursionError before any case was
    # checked, on every run (the file was never set aside)
    db = ExampleDatabase(tmp_path)
    path = db.path_for("t::a", CONFIG)
    path.write_text("[" * 100_000 + "]" * 100_000)
    examples, problems = db.load("t::a", CONFIG)
    assert examples == [] and "skipped corrupted example file" in problems[0]
    db.save("t::a", CONFIG, [StoredExample.new([[0, 0], [1, 2]])])
    assert path.with_suffix(".json.corrupt").exists() and json.loads(path.read_text())["version"] == 1
