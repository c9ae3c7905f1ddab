"""Benchmark the simulation engine: ns per useful lane-step and simulations per second, per batch size.

Plain script (not a test)::

    python benchmarks/bench_engine.py [--vessel mariner] [--batch 1,8,10,16] [--log lean] [--repeat 5]

For each batch size B it simulates B feasible perturbed plans of the vessel's default
plan (uniform within +-delta, seeded; early stop on, as the search runs them) with
``simulate_batch`` (or, for an engine without it, one ``simulate`` per plan: the same
script measures the engine before the lockstep kernels, e.g. with ``PYTHONPATH`` set to
an export of an older commit) and prints the median over ``--repeat`` timed calls of

* ns per useful lane-step: wall time / the samples the lanes logged (a lane that has
  finished while others run costs time but counts no step);
* simulations per second (B / wall time).

It also prints the vector path (``WPGEN_VECMATH``, :mod:`pytest_wpgen.vessels.kernel.vecmath`).
Use a separate ``NUMBA_CACHE_DIR`` per path when switching paths by the environment.
One core: the kernels are single-threaded.  Timings on a shared machine are noisy;
compare engines or paths only as ratios of runs alternated in one session.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def perturbed_plans(vessel, n: int, seed: int) -> list:
    rng = np.random.default_rng(seed)
    base = np.asarray(vessel.default_waypoints.array, dtype=float)
    plans = []
    while len(plans) < n:
        moved = base.copy()
        moved[1:, :2] += rng.uniform(-1.0, 1.0, moved[1:, :2].shape) * vessel.delta
        try:
            plans.append(vessel.validate_plan(moved))
        except ValueError:
            continue
    return plans


def run_batch(vessel, plans, log: str):
    if hasattr(vessel, "simulate_batch"):
        return vessel.simulate_batch(plans, log=log)
    return [vessel.simulate(plan) for plan in plans]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vessel", default="mariner")
    parser.add_argument("--batch", default="1,8,10,16")
    parser.add_argument("--log", default="lean", choices=("lean", "full"))
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)

    from pytest_wpgen import vessels
    try:
        from pytest_wpgen.vessels.kernel import vecmath
        path = vecmath.vector_path()
    except ImportError:
        path = "none (engine before vecmath)"
    vessel = vessels.get(args.vessel)
    t0 = time.perf_counter()
    run_batch(vessel, perturbed_plans(vessel, 1, 0), args.log)
    first = time.perf_counter() - t0
    print(f"vessel={args.vessel} path={path} log={args.log} first call {first:.2f} s")
    print(f"{'B':>4} {'ns/lane-step':>13} {'sims/s':>9} {'ms/batch':>9}")
    for size in (int(b) for b in args.batch.split(",")):
        plans = perturbed_plans(vessel, size, args.seed)
        run_batch(vessel, plans, args.log)               # warm (compile for this shape if needed)
        times, steps = [], 0
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            lanes = run_batch(vessel, plans, args.log)
            times.append(time.perf_counter() - t0)
            steps = sum(len(lane.t) for lane in lanes)
        wall = statistics.median(times)
        print(f"{size:>4} {wall / steps * 1e9:>13.1f} {size / wall:>9.1f} {wall * 1e3:>9.2f}")


if __name__ == "__main__":
    main()
