"""Benchmark the vessel simulators: compile time and wall time per simulation.

Plain script (not a test): ``python benchmarks/bench_vessels.py [--runs 20] [--cold]``.
For each vessel it prints

* first call: wall time of the first ``simulate`` in a fresh process (numba cache
  as it is; with ``--cold`` an empty cache directory, i.e. a full compile);
* median wall time per full simulation (early stop on, as the search runs it) over
  ``--runs`` runs of the default plan and of as many perturbed plans (uniform within
  +-delta, feasible), and the simulated seconds per wall second;
* with ``--adapt PERIOD``: the CPU time of the default plan without and with an
  adaptation callback that changes nothing, called every PERIOD s (the overhead of the
  adaptation hook), as the minimum and median over alternating blocks of runs.

Everything runs on one core (numba code here is single-threaded).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

_FIRST_CALL = """
import time
t0 = time.perf_counter()
from pytest_wpgen import vessels
v = vessels.get({name!r})
t1 = time.perf_counter()
v.simulate()
print(t1 - t0, time.perf_counter() - t1)
"""


def first_call_seconds(name: str, cold: bool) -> tuple[float, float]:
    """(import s, first simulate s) measured in a fresh interpreter."""
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as cache:
        if cold:
            env["NUMBA_CACHE_DIR"] = cache
        out = subprocess.run([sys.executable, "-c", _FIRST_CALL.format(name=name)], env=env,
                             capture_output=True, text=True, check=True)
    imp, first = (float(x) for x in out.stdout.split())
    return imp, first


def perturbed_plans(vessel, count: int, rng: np.random.Generator) -> list[np.ndarray]:
    """Feasible plans with every waypoint but the first moved uniformly within +-delta."""
    plan = vessel.default_waypoints.array
    plans = []
    while len(plans) < count:
        moved = plan.copy()
        moved[1:] += rng.uniform(-vessel.delta, vessel.delta, size=moved[1:].shape)
        if vessel.dim == 3:
            moved[1:, 2] = np.clip(moved[1:, 2], 0.0, vessel.max_depth or np.inf)
        if np.linalg.norm(np.diff(moved, axis=0), axis=1).min() >= vessel.min_wp_distance:
            plans.append(moved)
    return plans


def time_runs(vessel, plans) -> tuple[float, float]:
    """(median wall s per simulation, simulated s per wall s)."""
    walls, simulated = [], []
    for plan in plans:
        t0 = time.perf_counter()
        traj = vessel.simulate(plan)
        walls.append(time.perf_counter() - t0)
        simulated.append(traj.duration)
    return statistics.median(walls), sum(simulated) / sum(walls)


def adaptation_overhead(vessel, period: float, runs: int) -> tuple[float, float, float, float, int]:
    """CPU ms (min, median) without and with a do-nothing callback every ``period`` s, and the calls per run.

    Runs alternate in blocks (plain, adapted, plain, ...), the first run of each block
    discarded: it pays for the allocator's switch between the two kinds of run.
    """
    calls = []
    vessel.simulate(adaptation=calls.append, adaptation_period=period)    # count the calls once
    per_run = len(calls)

    def keep(observation):
        return None
    plain, adapted = [], []
    block = max(2, runs // 4)
    for _ in range(4):
        for sink, kwargs in ((plain, {}), (adapted, {"adaptation": keep, "adaptation_period": period})):
            for j in range(block + 1):
                t0 = time.process_time()
                vessel.simulate(**kwargs)
                if j:
                    sink.append(time.process_time() - t0)
    return (min(plain) * 1e3, statistics.median(plain) * 1e3, min(adapted) * 1e3,
            statistics.median(adapted) * 1e3, per_run)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20, help="runs per plan kind (>= 20 recommended)")
    parser.add_argument("--cold", action="store_true", help="measure the first call with an empty numba cache")
    parser.add_argument("--vessels", default=None, help="comma-separated names (default: all)")
    parser.add_argument("--adapt", type=float, default=None, metavar="PERIOD",
                        help="also measure the adaptation hook's overhead at this period (s)")
    args = parser.parse_args(argv)

    from pytest_wpgen import vessels

    names = args.vessels.split(",") if args.vessels else list(vessels.names())
    rng = np.random.default_rng(0)
    print(f"{'vessel':<10} {'first call (s)':>15} {'median default (ms)':>20} {'median perturbed (ms)':>22} "
          f"{'sim s / wall s':>15}")
    for name in names:
        try:
            vessel = vessels.get(name)
            _, first = first_call_seconds(name, args.cold)
            vessel.simulate()   # warm up this process
            default_ms, _ = time_runs(vessel, [vessel.default_waypoints] * args.runs)
            pert_ms, rate = time_runs(vessel, perturbed_plans(vessel, args.runs, rng))
        except Exception as exc:  # report, keep benchmarking the others
            print(f"{name:<10} unavailable: {type(exc).__name__}: {exc}")
            continue
        print(f"{name:<10} {first:>15.2f} {default_ms * 1e3:>20.1f} {pert_ms * 1e3:>22.1f} {rate:>15.0f}")
    if args.adapt is not None:
        print(f"\nadaptation hook, a do-nothing callback every {args.adapt:g} s (CPU time, default plan):")
        print(f"{'vessel':<10} {'calls':>6} {'unadapted min/med (ms)':>24} {'adapted min/med (ms)':>22} "
              f"{'overhead min/med':>18}")
        for name in names:
            vessel = vessels.get(name)
            p_min, p_med, a_min, a_med, n = adaptation_overhead(vessel, args.adapt, args.runs)
            print(f"{name:<10} {n:>6} {p_min:>11.2f} / {p_med:<10.2f} {a_min:>9.2f} / {a_med:<10.2f} "
                  f"{100 * (a_min / p_min - 1):>7.1f}% / {100 * (a_med / p_med - 1):.1f}%")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
