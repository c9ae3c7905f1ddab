"""The ``wpgen`` command.

Specification: ``simulate`` prints a one-paragraph summary and writes a PNG;
``search`` writes the result JSON and a PNG and reports progress on stderr
(plain lines when stderr is not a terminal); bad input exits with status 2 and
a one-line message, never a traceback.
"""

from __future__ import annotations

import io
import subprocess
import sys

import pytest

from pytest_wpgen import SearchResult, vessels
from pytest_wpgen.cli import ProgressBar, main
from pytest_wpgen.engine import SearchProgress

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    status = main(list(argv), stdout=out, stderr=err)
    return status, out.getvalue(), err.getvalue()


def test_simulate_summarises_the_run_and_plots_it(tmp_path):
    png = tmp_path / "mariner.png"
    status, out, _ = run("simulate", "mariner", "--plot", str(png))
    assert status == 0
    summary = out.splitlines()[0]
    for fact in ("switched waypoint 5 times", "reached all waypoints: yes", "max |y_e| = 370.2 m", "wall time"):
        assert fact in summary
    assert png.read_bytes().startswith(PNG_MAGIC)


def test_search_writes_the_result_json_and_a_png(tmp_path):
    out_dir = tmp_path / "runs" / "m1"
    status, out, err = run("search", "mariner", "--strategy", "comb", "--budget", "20", "--seed", "1",
                           "--out", str(out_dir))
    assert status == 0, err
    res = SearchResult.load(out_dir / "result.json")
    assert (res.vessel, res.strategy, res.budget, res.seed, res.n_evaluations) == ("mariner", "comb", 20, 1, 20)
    assert (out_dir / "search.png").read_bytes().startswith(PNG_MAGIC)
    assert "20 evaluations" in out and "front of" in out
    # stderr is not a terminal here: plain progress lines, the last one at the budget
    assert err.splitlines()[-1].startswith("20/20 evaluations")
    assert "\r" not in err


def test_the_search_picture_re_simulates_cases_beyond_the_remus_rating(tmp_path):
    # the finding: under the paper's depth range a front case went 100.15 m deep, and the picture
    # re-simulated it with the rated Remus 100 (100 m): "wpgen search" failed after the search
    status, out, err = run("search", "remus100", "--budget", "30", "--seed", "3", "--quiet", "--out", str(tmp_path))
    assert status == 0, err
    res = SearchResult.load(tmp_path / "result.json")
    assert max(c.waypoints.array[:, 2].max() for c in res.front_of()) > vessels.get("remus100").max_depth
    assert (tmp_path / "search.png").read_bytes().startswith(PNG_MAGIC)


class ClosedPipe(io.StringIO):
    """The stdout of ``wpgen search ... | head -1`` once ``head`` has gone."""

    def write(self, text):
        raise BrokenPipeError(32, "Broken pipe")

    def flush(self):
        raise BrokenPipeError(32, "Broken pipe")


def test_a_reader_that_goes_away_loses_no_file_and_gets_no_error(tmp_path):
    # the finding: "wpgen search ... | head" printed "error: Broken pipe" and never wrote search.png
    err = io.StringIO()
    status = main(["search", "remus100", "--budget", "20", "--seed", "1", "--quiet", "--out", str(tmp_path)],
                  stdout=ClosedPipe(), stderr=err)
    assert status == 141 and err.getvalue() == ""                  # 128 + SIGPIPE, as `yes | head` ends
    assert SearchResult.load(tmp_path / "result.json").n_evaluations == 20
    assert (tmp_path / "search.png").read_bytes().startswith(PNG_MAGIC)


def test_a_broken_pipe_to_a_worker_is_an_error_not_a_silent_exit(tmp_path, monkeypatch):
    # the finding: any BrokenPipeError was taken for "stdout's reader went away": a dead worker pool
    # made `wpgen search` exit 141 with nothing said
    import pytest_wpgen.engine as engine

    def broken(*args, **kwargs):
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(engine, "run_requests", broken)
    out, err = io.StringIO(), io.StringIO()
    status = main(["search", "mariner", "--budget", "20", "--quiet", "--no-plot", "--out", str(tmp_path)],
                  stdout=out, stderr=err)
    assert status == 1
    assert "wpgen search: error: a pipe to another process broke" in err.getvalue()


def test_quiet_search_prints_no_progress(tmp_path):
    status, _, err = run("search", "mariner", "--strategy", "rnd", "--budget", "4", "--pop-size", "2",
                         "--out", str(tmp_path), "--no-plot", "--quiet")
    assert status == 0 and err == ""
    assert (tmp_path / "result.json").exists() and not (tmp_path / "search.png").exists()


@pytest.mark.parametrize("argv, message", [
    (["search", "mariner", "--budget", "0", "--out", "x"], "budget must be >= 1; got 0"),
    (["search", "mariner", "--budget", "5", "--out", "x"], "budget = 5 is smaller than pop_size = 10"),
    (["search", "mariner", "--pop-size", "1", "--out", "x"], "pop_size must be >= 2"),
    (["search", "mariner", "--workers", "0", "--out", "x"], "workers must be >= 1"),
    (["search", "titanic", "--out", "x"], "invalid choice: 'titanic'"),
    (["search", "mariner", "--strategy", "best", "--out", "x"], "invalid choice: 'best'"),
    (["search", "mariner", "--budget", "lots", "--out", "x"], "invalid int value: 'lots'"),
    (["simulate", "mariner", "--waypoints", "[[0, 0], [100, 0]]"], "R_switch"),
    ([], "required"),
])
def test_bad_input_exits_2_with_one_line(argv, message, capsys):
    status, _, err = run(*argv)
    captured = capsys.readouterr()            # argparse writes its own errors to sys.stderr
    text = err + captured.err
    assert status == 2
    assert message in text
    assert len(text.strip().splitlines()) == 1
    assert "Traceback" not in text


def test_the_module_runs_as_a_command_without_traceback():
    proc = subprocess.run([sys.executable, "-m", "pytest_wpgen", "search", "mariner", "--budget", "-1",
                           "--out", "x"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "wpgen search: error: budget must be >= 1; got -1"


def test_progress_bar_redraws_one_line_on_a_terminal():
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    stream = Terminal()
    bar = ProgressBar(stream, width=10)
    for n in (5, 10):
        bar(SearchProgress(n_evaluations=n, budget=10, front_size=2, best_dist=0.0, best_unstable=1.5,
                           n_diverged=0, elapsed=1.0))
    text = stream.getvalue()
    assert text.count("\r") == 2 and text.endswith("\n")
    assert "[##########] 10/10 evaluations" in text


def test_progress_bar_writes_a_plain_line_per_tenth_otherwise():
    stream = io.StringIO()
    bar = ProgressBar(stream)
    for n in range(10, 1001, 10):
        bar(SearchProgress(n_evaluations=n, budget=1000, front_size=1, best_dist=0.0, best_unstable=1.0,
                           n_diverged=0, elapsed=n / 100))
    lines = stream.getvalue().splitlines()
    assert len(lines) == 11                     # at 1 %, then every 10 %, the last at 100 %
    assert lines[-1].startswith("1000/1000 evaluations")


def test_progress_lines_say_when_the_most_unstable_case_missed_a_waypoint():
    # fit_unstable of a case that lost WP 2 counts every sample on leg 1 (~139 on a Remus 100)
    stream = io.StringIO()
    ProgressBar(stream)(SearchProgress(n_evaluations=10, budget=10, front_size=3, best_dist=0.0, best_unstable=139.1,
                                       n_diverged=0, elapsed=1.0, best_missed_waypoint=2))
    assert "best unstable 139.1000 (missed WP 2)" in stream.getvalue()


def test_a_search_reports_the_waypoint_its_most_unstable_case_missed():
    from pytest_wpgen.testing.describe import missed_waypoint
    from pytest_wpgen.engine import run_search

    seen = []
    result = run_search(vessels.get("remus100"), strategy="rnd", budget=10, seed=1, progress=seen.append)
    most = max(result.front, key=lambda c: c.unstable)
    assert seen[-1].best_missed_waypoint == missed_waypoint(most.leg_classes)


def test_search_checks_that_out_is_writable_before_searching(tmp_path):
    # a million simulations would run for hours: the error must come before the search
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    proc = subprocess.run([sys.executable, "-m", "pytest_wpgen", "search", "mariner", "--budget", "1000000",
                           "--quiet", "--out", str(blocker / "run")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.strip() == (f"wpgen search: error: cannot write to '{blocker / 'run'}': "
                                   f"'{blocker}' is not a folder")


def test_time_left_is_extrapolated_from_the_batches_after_the_first():
    # the finding: 19 s of compiling in the first batch made a 39 s search announce 1919 s
    stream = io.StringIO()
    bar = ProgressBar(stream)
    for n, elapsed in ((10, 19.0), (110, 20.0), (1000, 28.9)):
        bar(SearchProgress(n_evaluations=n, budget=1000, front_size=1, best_dist=0.0, best_unstable=1.0,
                           n_diverged=0, elapsed=elapsed))
    first, second, last = stream.getvalue().splitlines()
    assert "time left known after the next batch" in first
    assert "~9 s left" in second                # 890 evaluations at 100 per second
    assert "~0 s left" in last


def test_the_evaluation_commands_say_where_they_come_from_when_wpgen_experiments_is_missing(monkeypatch, capsys):
    import pytest_wpgen.cli as cli

    monkeypatch.setattr(cli, "_added_subcommands", lambda subparsers: None)     # no package adds commands
    status, _, _ = run("report", ".")
    assert status == 2
    err = capsys.readouterr().err                   # argparse writes its error itself
    assert "invalid choice: 'report'" in err and "wpgen-experiments" in err and "pip install -e ./experiments" in err


def test_installed_packages_add_their_subcommands(capsys):
    status, _, _ = run("--help")
    assert status == 0
    out = capsys.readouterr().out                   # argparse prints the help itself
    for command in ("simulate", "search", "experiment", "report", "verify"):
        assert command in out
