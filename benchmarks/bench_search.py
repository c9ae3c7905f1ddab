"""Search throughput: evaluations per second of a WPgen search, per vessel, serial and with workers.

    python benchmarks/bench_search.py                 # 1000 evaluations, every vessel, 1 and 2 workers
    python benchmarks/bench_search.py --budget 200 --vessels mariner --workers 1 2 4

For each run the table shows the evaluations per second, the wall time, the time
spent outside simulation (the search itself: NSGA-II, operators, bookkeeping,
inter-process traffic not overlapped with simulation) and the projected time of
the paper's 10,000 evaluations.  On a shared machine the wall time includes
other load: "cpu ms/eval" is the CPU time per evaluation of the serial run
(simulation, classification and search together) and "10k if idle" the
projection from it for that many workers, as if the cores were free.
Worker start-up (spawning processes, importing,
loading the compiled code) is measured once per pool and reported apart: a
search pays it once.  Target: 10,000 evaluations of any vessel in <= 2 min with
2 workers.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pytest_wpgen as wpgen  # noqa: E402
from pytest_wpgen import vessels  # noqa: E402
from pytest_wpgen.evaluate import EvaluationTask, ProcessEvaluator, SerialEvaluator  # noqa: E402
from pytest_wpgen.search.space import SearchSpace  # noqa: E402

TARGET_S = 120.0


def warm_evaluator(vessel, workers: int):
    """An evaluator with its workers started and the compiled code loaded; returns (evaluator, seconds)."""
    space = SearchSpace.for_vessel(vessel)
    task = EvaluationTask(vessel=vessel, plan=space.plan, worst_dist=space.max_distance)
    t0 = time.perf_counter()
    evaluator = SerialEvaluator() if workers == 1 else ProcessEvaluator(workers)
    evaluator.evaluate(task, [space.plan.array] * max(2, workers))
    return evaluator, time.perf_counter() - t0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--budget", type=int, default=1000)
    parser.add_argument("--vessels", nargs="*", default=list(vessels.names()))
    parser.add_argument("--workers", nargs="*", type=int, default=[1, 2])
    parser.add_argument("--strategy", default="comb")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    header = (f"{'vessel':<9} {'workers':>7} {'evals':>6} {'evals/s':>8} {'wall s':>7} {'outside sim s':>13} "
              f"{'overhead %':>10} {'startup s':>9} {'10k evals':>9} {'target':>6} {'cpu ms/eval':>11} "
              f"{'10k if idle':>12}")
    print(header)
    print("-" * len(header))
    for name in args.vessels:
        try:
            vessel = vessels.get(name)
        except Exception as exc:  # a vessel not ported yet
            print(f"{name:<9} unavailable: {type(exc).__name__}: {exc}")
            continue
        cpu_per_eval = None
        for workers in sorted(args.workers):
            evaluator, startup = warm_evaluator(vessel, workers)
            cpu0 = time.process_time()
            try:
                res = wpgen.run_search(vessel, strategy=args.strategy, budget=args.budget, pop_size=10,
                                       seed=args.seed, workers=evaluator)
            finally:
                evaluator.close()
            if workers == 1:                 # all the work ran in this process: its CPU time is exact
                cpu_per_eval = (time.process_time() - cpu0) / res.n_evaluations
            wall = res.timing["wall"]
            outside = res.timing["search"]
            rate = res.n_evaluations / wall
            projected = 10_000 / rate + startup
            ok = "ok" if projected <= TARGET_S else "MISS"
            if cpu_per_eval is None:
                cpu_text, ideal_text = f"{'-':>11}", f"{'-':>12}"
            else:
                ideal = 10_000 * cpu_per_eval / workers + startup
                cpu_text, ideal_text = f"{1000 * cpu_per_eval:>11.1f}", f"{ideal / 60:>10.1f} m"
            print(f"{name:<9} {workers:>7} {res.n_evaluations:>6} {rate:>8.1f} {wall:>7.1f} {outside:>13.2f} "
                  f"{100 * outside / wall:>9.1f}% {startup:>9.1f} {projected / 60:>7.1f} m {ok:>6} "
                  f"{cpu_text} {ideal_text}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
