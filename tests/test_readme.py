"""The README runs as written: its code blocks are executed and what it says they print is checked.

Each fenced block of the README, in order, and where it runs (``BLOCKS`` below; a block added to the
README fails ``test_every_readme_block_is_run_or_says_why_not`` until it is given a place here):

* ``pip install -e ".[test,docs]" -e ./experiments && wpgen search mariner ... --out runs/m1`` / ``pytest``:
  the ``wpgen search`` runs as written (slow: 1,000 simulations) and prints the finding the README
  quotes, and writes ``result.json`` and ``search.png``.  Not run: the ``pip install`` (it would change
  the environment this suite runs in; ``.ci/run`` runs it from a fresh clone) and ``pytest`` (this suite).
* the Python search (``wpgen.run_search``): fast at budget 20 (the text changed in one place, checked),
  slow as written (budget 1000).
* the pytest example (``test_navigation.py``) with ``pytest --wpgen-budget=200``: through ``pytester``,
  fast at ``--wpgen-budget=20``, slow as written.
* the failure report (``text``): slow, every line but ``...`` is printed by the command the README
  names, ``pytest example_tests/custom_navigation --wpgen-budget=200``.
* ``mkdocs build --strict``: not run here; ``tests/test_docs.py`` builds the site with it.
* the Development commands (``pytest``, ``pytest -n0``, ``pytest -m slow``, ``bash .ci/run``): not run:
  they are this suite and CI (three venvs installed from nothing, about 22 min).

What ``pytest example_tests --wpgen-budget=200`` gives (the README's outcome table) is checked by
``tests/test_examples_slow.py``.
"""

from __future__ import annotations

import contextlib
import io
import json
import shlex
import shutil
import subprocess
import sys

import pytest

from .readme import ROOT, block_starting, code_blocks, readme_text

#: first line of each README block -> how this suite runs it (or why it does not).
BLOCKS = {
    'pip install -e ".[test,docs]"': "wpgen search runs as written (slow); pip install and pytest are not run",
    "import pytest_wpgen as wpgen": "runs at budget 20, and as written (slow)",
    "# test_navigation.py": "runs through pytester at --wpgen-budget=20, and at 200 as written (slow)",
    "pytest --wpgen-budget=200": "the command the pytest example runs with",
    "________________________ test_ship_settles_on_every_leg": "checked against its command's output (slow)",
    'python -m pip install -e ".[docs]"': "not run: tests/test_docs.py builds the site with mkdocs build --strict",
    "pytest                                    # default suite": "not run: this suite and CI",
}

#: The finding the README quotes for its first command.
SEARCH_FINDING = "no unstable or missing leg found: all 10 front cases are stable on every leg"


def test_every_readme_block_is_run_or_says_why_not():
    blocks = code_blocks()
    for block in blocks:
        handled = [key for key in BLOCKS if block.first_line.startswith(key)]
        assert len(handled) == 1, (f"README line {block.line}: the block starting {block.first_line!r} is "
                                   "neither run by tests/test_readme.py nor named there as not run")
    for key in BLOCKS:
        assert sum(b.first_line.startswith(key) for b in blocks) == 1, f"no README block starts {key!r} any more"


def _run_python_block(code: str, folder) -> str:
    out = io.StringIO()
    with contextlib.chdir(folder), contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {"__name__": "__readme__"})
    return out.getvalue()


def _check_first_search(printed: str, folder) -> None:
    import pytest_wpgen as wpgen

    saved = folder / "runs" / "m1" / "result.json"
    result = wpgen.SearchResult.load(saved)
    front = result.front_of()
    rows = printed.splitlines()
    assert len(rows) == len(front) > 0, printed
    for row, case in zip(rows, front):
        assert row.split()[:2] == [f"{case.dist:.1f}", "m"], row
        assert str(case.leg_classes) in row


def test_the_python_search_runs(tmp_path):
    code = block_starting("import pytest_wpgen as wpgen", "python").code
    assert code.count("budget=1000") == 1
    printed = _run_python_block(code.replace("budget=1000", "budget=20"), tmp_path)
    _check_first_search(printed, tmp_path)
    assert json.loads((tmp_path / "runs" / "m1" / "result.json").read_text())["budget"] == 20


@pytest.mark.slow
def test_the_python_search_runs_as_written(tmp_path):
    code = block_starting("import pytest_wpgen as wpgen", "python").code
    _check_first_search(_run_python_block(code, tmp_path), tmp_path)


def _run_pytest_example(pytester, budget_flag: str):
    pytester.makepyfile(test_navigation=block_starting("# test_navigation.py", "python").code)
    result = pytester.runpytest(budget_flag, "-p", "no:cacheprovider", "--wpgen-db=none", "--wpgen-record=none")
    outcomes = result.parseoutcomes()
    assert outcomes.get("errors", 0) == 0, result.stdout.str()[-3000:]
    assert outcomes.get("passed", 0) + outcomes.get("failed", 0) == 3, outcomes
    result.stdout.no_fnmatch_line("*INTERNALERROR*")
    result.stdout.no_fnmatch_line("*fixture 'my_monitor' not found*")
    return result


def test_the_pytest_example_runs(pytester):
    command = shlex.split(block_starting("pytest --wpgen-budget=200", "bash").code)
    assert command == ["pytest", "--wpgen-budget=200"]
    _run_pytest_example(pytester, "--wpgen-budget=20")


@pytest.mark.slow
def test_the_pytest_example_runs_as_written(pytester):
    flag = shlex.split(block_starting("pytest --wpgen-budget=200", "bash").code)[1]
    _run_pytest_example(pytester, flag)


@pytest.mark.slow
def test_the_first_command_finds_what_the_readme_says(tmp_path):
    first = block_starting('pip install -e ".[test,docs]"', "bash").code.splitlines()[0]
    command = shlex.split(first.split("&&", 1)[1])
    assert command[:2] == ["wpgen", "search"]
    run = subprocess.run([sys.executable, "-m", "pytest_wpgen", *command[1:]], cwd=tmp_path,
                         capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr[-3000:]
    assert f'"{SEARCH_FINDING}"' in " ".join(readme_text().split()), "the README no longer quotes the finding"
    assert SEARCH_FINDING in run.stdout, run.stdout[-2000:]
    assert (tmp_path / "runs" / "m1" / "result.json").is_file()
    assert (tmp_path / "runs" / "m1" / "search.png").is_file()


@pytest.mark.slow
def test_the_failure_report_is_what_its_command_prints(tmp_path):
    text = readme_text()
    named = "`pytest example_tests/custom_navigation --wpgen-budget=200`"
    assert named in text
    shutil.copytree(ROOT / "example_tests", tmp_path / "example_tests",
                    ignore=shutil.ignore_patterns("__pycache__"))
    (tmp_path / "pyproject.toml").write_text("[tool.pytest.ini_options]\n")   # the rootdir, as in this folder
    args = shlex.split(named.strip("`"))[1:]
    run = subprocess.run([sys.executable, "-m", "pytest", *args, "-p", "no:cacheprovider", "-p", "no:xdist"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=900)
    printed = run.stdout.splitlines()
    report = block_starting("________________________ test_ship_settles_on_every_leg", "text").code.splitlines()
    shown = [line for line in report if line != "..."]
    assert len(shown) >= 10
    at = 0
    for line in shown:                      # in order, each verbatim
        assert line in printed[at:], f"the README's report line is not printed:\n{line}\n\n{run.stdout[-4000:]}"
        at = printed.index(line, at) + 1
