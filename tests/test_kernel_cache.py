"""The compiled kernels' on-disk cache stays right when several processes compile at once.

pytest-xdist workers, a search's process pool and a campaign's workers all compile and
cache the same kernels, often for different argument types at the same moment.  numba
saves a new signature by reading the function's index, taking the first free data file
number, writing the index and then the data: two processes doing that at once both take
number 1, and an entry ends up lost or, worse, naming the other signature's machine code.
"""

from __future__ import annotations

import os
import sys
import threading

import pytest

from pytest_wpgen.vessels.kernel.jit import SerialisedCacheFile

STAMP = (1.0, 100)          # the (mtime, size) stamp numba keeps of a function's source


def _process_view(folder) -> SerialisedCacheFile:
    """One process's cache file object of one function (each process has its own)."""
    return SerialisedCacheFile(cache_path=str(folder), filename_base="kernel-12.py311", source_stamp=STAMP)


def test_two_processes_saving_two_signatures_at_once_keep_both(tmp_path):
    first, second = _process_view(tmp_path), _process_view(tmp_path)
    others = []
    read_index = first._load_index

    def read_then_let_the_other_process_save():
        # the first save has read the index (no entries yet) when the second process saves
        overloads = read_index()
        other = threading.Thread(target=second.save, args=("int64[:]", b"code for int64 arrays"))
        other.start()
        other.join(timeout=1.0)            # a serialised save waits for the first to finish
        others.append(other)
        return overloads

    first._load_index = read_then_let_the_other_process_save
    first.save("float64[:]", b"code for float64 arrays")
    others[0].join()
    reader = _process_view(tmp_path)       # a third process, later
    assert reader.load("float64[:]") == b"code for float64 arrays"
    assert reader.load("int64[:]") == b"code for int64 arrays"
    assert len(set(reader._load_index().values())) == 2


def test_an_entry_names_its_data_only_once_the_data_is_written(tmp_path):
    cache = _process_view(tmp_path)
    seen = []
    write_data = cache._save_data

    def write_data_and_look_at_the_index(name, data):
        write_data(name, data)
        seen.append(dict(_process_view(tmp_path)._load_index()))

    cache._save_data = write_data_and_look_at_the_index
    cache.save("float64[:]", b"code")
    assert seen == [{}]                    # the index did not name the data before it was there
    assert _process_view(tmp_path).load("float64[:]") == b"code"


def test_the_project_kernels_cache_through_the_serialised_files():
    from pytest_wpgen.vessels.mariner import step as mariner

    kernels = [value for value in vars(mariner).values() if hasattr(value, "_cache")]
    assert kernels
    assert {type(k._cache._cache_file) for k in kernels} == {SerialisedCacheFile}


def test_each_vector_path_keeps_its_own_entries(tmp_path):
    # the finding: the vector path changes the machine code but not numba's key (signature, CPU);
    # a process with WPGEN_VECMATH=scalar cleared the whole cache, and a running 256-bit process
    # then saved its code where the next scalar process loaded it
    wide, scalar = (SerialisedCacheFile(str(tmp_path), "kernel-12.py311", STAMP, variant=f"vecmath={path}")
                    for path in ("256", "scalar"))
    wide.save("float64[:]", b"4-wide code")
    assert scalar.load("float64[:]") is None
    scalar.save("float64[:]", b"scalar code")
    assert wide.load("float64[:]") == b"4-wide code" and scalar.load("float64[:]") == b"scalar code"


def test_a_kernel_cache_entry_carries_this_process_vector_path():
    from pytest_wpgen.vessels.kernel import vecmath
    from pytest_wpgen.vessels.mariner import step as mariner

    kernel = next(value for value in vars(mariner).values() if hasattr(value, "_cache"))
    assert kernel._cache._cache_file._variant == f"vecmath={vecmath.vector_path()}"


_COMPILE_ONE = r"""
import sys
from pytest_wpgen import vessels
auv = vessels.get("remus100")
plan = auv.default_waypoints
if sys.argv[1] == "single":
    auv.simulate(plan, t_final=30.0)                              # the 1-lane full-log loop
else:
    auv.simulate_batch([plan] * 6, t_final=30.0, log="lean")     # the 8-lane lean loop
"""

_LOAD_BOTH = r"""
import numpy as np
from pytest_wpgen import vessels
auv = vessels.get("remus100")
plan = auv.default_waypoints
single = auv.simulate(plan, t_final=30.0)
lane = auv.simulate_batch([plan] * 6, t_final=30.0, log="lean")[3]
same = np.array_equal(lane.yaw, single.attitude[:, 2]) and np.array_equal(lane.x, single.position[:, 0])
print("same" if same else "different")
"""


@pytest.mark.slow          # two processes compile from empty caches (~30 s)
@pytest.mark.timeout(600)
def test_kernels_cached_by_two_processes_run_right_in_a_third(tmp_path):
    # the finding: the steps of one factory shared a symbol name; two processes that each compiled
    # one (a 1-lane full log, an 8-lane lean log) cached loops that a third process, loading both,
    # linked to one step: its batch lanes differed from its single runs (and could crash)
    import shutil
    import subprocess

    # each compiles from an empty cache (so numba numbers their functions alike), as two xdist
    # workers starting together do; their caches are then one (as a shared __pycache__ is)
    for which in ("single", "batch"):
        env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / which))
        subprocess.run([sys.executable, "-c", _COMPILE_ONE, which], env=env, check=True, timeout=300)
        shutil.copytree(tmp_path / which, tmp_path / "shared", dirs_exist_ok=True)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "shared"))
    out = subprocess.run([sys.executable, "-c", _LOAD_BOTH], env=env, check=True, timeout=300,
                         capture_output=True, text=True).stdout.split()
    assert out[-1] == "same"


# ---- a first run that talks: is the machine code there before we run? ------------------------
_TOY_KERNEL = '''
import sys
from pytest_wpgen.vessels.kernel.jit import compiled, is_cached

@compiled
def double(x):
    return 2.0 * x

print("cached" if is_cached(double, (1.0,)) else "compiles")
double(1.0)
print("cached" if is_cached(double, (1.0,)) else "compiles")
print("cached" if is_cached(double, (1,)) else "compiles")      # another signature: compiles
'''


def test_is_cached_tells_a_compile_from_a_load_without_doing_either(tmp_path):
    import subprocess

    (tmp_path / "toy_kernel.py").write_text(_TOY_KERNEL)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))

    def run() -> list[str]:
        return subprocess.run([sys.executable, "toy_kernel.py"], cwd=tmp_path, env=env, check=True, timeout=120,
                              capture_output=True, text=True).stdout.split()

    assert run() == ["compiles", "cached", "compiles"]      # an empty cache; then compiled in-process
    assert run() == ["cached", "cached", "compiles"]        # a new process finds it on disk


def test_is_cached_says_may_compile_when_numba_cannot_tell():
    from pytest_wpgen.vessels.kernel.jit import is_cached

    assert is_cached(object(), (1.0,)) is False


def test_a_vessel_says_it_will_compile_only_until_its_loop_is_loaded():
    from pytest_wpgen import vessels

    mariner = vessels.get("mariner")
    mariner.simulate(mariner.default_waypoints, t_final=1.0)
    assert mariner.kernel_ready(1, "full")
    assert vessels.compile_notice(mariner, (1, "full")) is None


def test_the_notice_names_the_vessel_and_what_compiling_costs():
    from pytest_wpgen import vessels

    class NeverCompiled(type(vessels.get("mariner"))):
        def kernel_ready(self, lanes=1, log="lean"):
            return False

    notice = vessels.compile_notice(NeverCompiled(), (10, "lean"), (1, "full"), (10, "lean"))
    assert notice == "compiling the mariner simulator (once per machine, ~20 s)"     # two loops, 10 s each


def test_a_vessel_simulated_in_python_has_nothing_to_compile():
    from nomoto import NomotoShip

    from pytest_wpgen import vessels

    assert vessels.compile_notice(NomotoShip(), (10, "lean")) is None


# ---- a cache even where the package and HOME are read-only ------------------------------------
_NO_LOCATOR = '''
import os, sys, warnings
warnings.simplefilter("always")
import numba.core.caching as caching

writable = os.environ["TMPDIR"]
ensure = caching._CacheLocator.ensure_cache_path


def read_only_but_the_temporary_folder(self):
    # what a read-only site-packages and HOME do to numba's locators (root could write anywhere)
    if not self.get_cache_path().startswith(writable):
        raise PermissionError(13, "Read-only file system", self.get_cache_path())
    return ensure(self)


caching._CacheLocator.ensure_cache_path = read_only_but_the_temporary_folder
from pytest_wpgen.vessels.adaptation import step_status
print("status", step_status(True, 0, 2, True))
'''


def test_a_read_only_package_and_home_fall_back_to_a_per_user_temporary_cache(tmp_path):
    # the finding: with site-packages and HOME read-only, "RuntimeError: cannot cache function
    # 'step_status': no locator available" as a raw traceback; nothing said NUMBA_CACHE_DIR fixes it
    import subprocess

    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["TMPDIR"] = str(tmp_path)
    proc = subprocess.run([sys.executable, "-c", _NO_LOCATOR], env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("status ")
    assert "no locator available" not in proc.stderr
    folder = tmp_path / f"pytest-wpgen-numba-{os.getuid()}"
    assert f"caching the compiled simulators in {folder}" in proc.stderr and "NUMBA_CACHE_DIR" in proc.stderr
    assert list(folder.rglob("*.nbi"))
