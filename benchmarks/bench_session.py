"""The wall time a tester feels: one pytest session of marked tests, one per vessel.

    python benchmarks/bench_session.py                           # budget 2000, 2 workers, 3 vessels
    python benchmarks/bench_session.py --budget 1000 --workers 1 --vessels mariner,npsauv
    PYTHONPATH=/path/to/other/tree python benchmarks/bench_session.py    # another tree: run the two
                                                               # in turn (A B A B), ratios pair by pair
    PYTHONPATH=/tmp/pytest-wpgen-bench-2b476c87ff45 python benchmarks/bench_session.py \\
        --plugin pytest_wpgen.plugin                           # the turn-2 engine (a bench_search.py snapshot)

Writes a throw-away project (one ``@wpgen.search`` test per vessel, oracles that check
nothing but still run on every selected case) and runs ``pytest`` on it in a fresh
interpreter with ``--wpgen-budget``, ``--wpgen-workers``, no recordings, no example
database, no progress (``--plugin`` loads an older tree's plugin module instead of the installed
entry point, without the options that tree did not have); prints the session's wall time (s), the whole process from start to
exit, as the issue's session table measures it.  The tree measured is the one Python imports
``pytest_wpgen`` from (``PYTHONPATH`` picks another).  Compiled kernels are not part of the
time when the tree's numba cache is warm: run it once first.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

PROJECT = """
import pytest_wpgen as wpgen

{tests}
"""

TEST = '''
@wpgen.search(vessel="{vessel}", seed=1)
def test_{vessel}(case):
    assert case.dist >= 0.0
'''


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=2000)
    parser.add_argument("--workers", default="2")
    parser.add_argument("--vessels", default="mariner,remus100,npsauv")
    parser.add_argument("--plugin", default=None, metavar="MODULE",
                        help="the plugin module of an older tree (pytest_wpgen.plugin before the re-cut), "
                             "loaded with -p instead of the installed entry point")
    args = parser.parse_args(argv)
    tests = "\n".join(TEST.format(vessel=v) for v in args.vessels.split(","))
    with tempfile.TemporaryDirectory() as folder:
        (Path(folder) / "test_session.py").write_text(textwrap.dedent(PROJECT.format(tests=tests)))
        plugin = ["-p", "no:wpgen", "-p", args.plugin] if args.plugin else []
        quiet = [] if args.plugin else ["--wpgen-no-progress"]          # an option the turn-2 plugin lacks
        command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist", *plugin,
                   f"--wpgen-budget={args.budget}", f"--wpgen-workers={args.workers}", "--wpgen-record=none",
                   "--wpgen-db=none", *quiet, "test_session.py"]
        began = time.perf_counter()
        proc = subprocess.run(command, cwd=folder, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - began
    if proc.returncode != 0:
        print(proc.stdout[-2000:] + proc.stderr[-2000:], file=sys.stderr)
        return proc.returncode
    print(f"session of {len(args.vessels.split(','))} marked tests, budget {args.budget}, "
          f"workers {args.workers}: {wall:.2f} s wall")
    return 0


if __name__ == "__main__":
    sys.exit(main())
