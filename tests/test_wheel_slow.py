"""The wheel a user installs (``pytest -m slow``): built with ``pip wheel``, installed
non-editable into a fresh venv whose site-packages the user cannot write, it searches and
runs a marked test, and its search gives the editable install's ``result.json``.

numba cannot cache next to a read-only package: it falls back to the user's cache
(``~/.cache/numba``), and the stale-cache refresh of :mod:`pytest_wpgen.vessels.kernel.jit`
leaves a folder it cannot write alone.  As root every folder is writable, so the
installed package is then used as the unprivileged ``nobody``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import pytest

from pytest_wpgen.engine import SearchResult

ROOT = Path(__file__).resolve().parents[1]

MARKED_TEST = """
import pytest_wpgen as wpgen


@wpgen.search(vessel="mariner", budget=20, seed=1, cases="all", max_cases=2)
def test_the_ship_reaches_every_waypoint(case):
    assert case.trajectory.reached_all, case.describe()
"""

SEARCH = ["search", "mariner", "--budget", "20", "--seed", "1", "--no-plot"]


def _as_user(command: list[str]) -> list[str]:
    """``command`` run by someone who cannot write the installed package (``nobody`` when we are root)."""
    if os.geteuid() != 0:
        return command
    if shutil.which("setpriv") is None:
        pytest.skip("running as root without setpriv: cannot drop the right to write site-packages")
    return ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", *command]


def _skip_unless_the_user_can_run(python: Path) -> None:
    """Skip when the unprivileged user cannot run the venv's interpreter (a base Python under a
    private HOME, such as pyenv's under a ``/root`` of mode 700): then nothing here can be run as
    someone who cannot write the package, and a failure would say nothing about the wheel."""
    probe = subprocess.run(_as_user([str(python), "-c", "pass"]), capture_output=True, text=True, timeout=60)
    if probe.returncode != 0:
        pytest.skip(f"the unprivileged user cannot run {python} (its base interpreter is {Path(sys.base_prefix)}): "
                    f"{probe.stderr.strip()[:200]}")


def _same_cases(a: SearchResult, b: SearchResult) -> bool:
    return [(c.waypoints, c.dist, c.unstable, c.leg_classes) for c in a.cases] == \
        [(c.waypoints, c.dist, c.unstable, c.leg_classes) for c in b.cases]


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_the_wheel_installed_read_only_searches_and_runs_a_marked_test(tmp_path):
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(dist), str(ROOT)],
                   check=True, timeout=600)
    (wheel,) = dist.glob("pytest_wpgen-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    packaged = {n for n in names if n.startswith("pytest_wpgen/") and n.endswith(".py")}
    in_tree = {str(p.relative_to(ROOT)) for p in (ROOT / "pytest_wpgen").rglob("*.py")}
    assert packaged == in_tree, "the wheel lacks modules"
    assert not any(n.startswith(("tests/", "docs/")) for n in names), "the wheel carries test data"
    assert not any(n.startswith(("wpgen_experiments/", "experiments/")) for n in names), \
        "the plugin's wheel carries the paper's evaluation (a distribution of its own)"

    # a folder everyone may read (pytest's tmp_path is private to us) for the venv and the project
    shared = Path(tempfile.mkdtemp(prefix="wpgen-wheel-"))
    try:
        shared.chmod(0o755)
        venv = shared / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
        python = venv / "bin" / "python"
        _skip_unless_the_user_can_run(python)
        subprocess.run([python, "-m", "pip", "install", "--quiet", str(wheel)], check=True, timeout=1200)
        site = Path(subprocess.run([python, "-c", "import pytest_wpgen, pathlib; "
                                    "print(pathlib.Path(pytest_wpgen.__file__).parent)"],
                                   cwd=shared, check=True, capture_output=True, text=True).stdout.strip())
        assert site.is_relative_to(venv), "not the installed copy"
        for path in [venv, *venv.rglob("*")]:
            if not path.is_symlink():
                path.chmod(path.stat().st_mode & ~0o222)        # read-only for everyone

        project, home = shared / "project", shared / "home"
        for folder in (project, home):
            folder.mkdir()
        (project / "test_navigation.py").write_text(MARKED_TEST)
        if os.geteuid() == 0:
            for folder in (project, home):
                os.chown(folder, 65534, 65534)
                for path in folder.rglob("*"):
                    os.chown(path, 65534, 65534)
        env = {"PATH": f"{venv / 'bin'}:/usr/bin:/bin", "HOME": str(home), "LANG": "C.UTF-8"}

        search = subprocess.run(_as_user([str(venv / "bin" / "wpgen"), *SEARCH, "--out", "run"]), cwd=project,
                                env=env, capture_output=True, text=True, timeout=900)
        assert search.returncode == 0, search.stderr
        assert "Traceback" not in search.stderr
        assert list((home / ".cache").rglob("*.nbi")), "numba did not fall back to the user's cache"
        assert not list(site.rglob("*.nbi")), "wrote into the read-only package"

        marked = subprocess.run(_as_user([str(python), "-m", "pytest", "-p", "no:cacheprovider", "-q",
                                          "test_navigation.py"]),
                                cwd=project, env=env, capture_output=True, text=True, timeout=900)
        assert marked.returncode == 0, marked.stdout + marked.stderr
        assert "1 passed" in marked.stdout

        editable = tmp_path / "editable"
        subprocess.run([sys.executable, "-m", "pytest_wpgen", *SEARCH, "--out", str(editable)], check=True,
                       capture_output=True, timeout=900)
        assert _same_cases(SearchResult.load(project / "run" / "result.json"),
                           SearchResult.load(editable / "result.json"))
    finally:
        for path in [shared, *shared.rglob("*")]:
            if not path.is_symlink():
                path.chmod(0o755)
        shutil.rmtree(shared, ignore_errors=True)
