"""Search throughput: today's engine and the batched engine side by side, per vessel.

    python benchmarks/bench_search.py                        # every vessel, today vs batch, 1000 evaluations
    python benchmarks/bench_search.py --budget 300 --vessels remus100 --engines today per-case batch
    python benchmarks/bench_search.py --workers 0 --engines batch --share 4  # do shared batches pay?

Engines (each measurement runs in a fresh interpreter, so that none inherits
another's caches or memory; engines alternate per vessel, A/B/A/B with
``--repeats``, because the machine may be shared):

* ``today``    the package at ``--today-ref`` (default: the last commit before
  the batched engine), from a ``git archive`` snapshot: scalar loops, one
  simulation per case with its full log, one case per worker task;
* ``per-case`` this tree, one case at a time as today: ``simulate`` (the batch
  of one, full log), one case per worker task;
* ``batch``    this tree as the search runs it: every population one
  ``simulate_batch`` (lean log), one contiguous share per worker;
* ``gate``     ``batch`` as the plugin runs a test of the front (its default
  ``cases="front"``): ``classify_cases="front"``, only the front and the final
  population classified, after the search (re-simulated, in the timing).

For each vessel and engine the table gives, from a serial ``comb`` search of
``--budget`` evaluations (CPU time of this process, so other load on the
machine inflates it less than wall time):

* sim ms: simulation CPU per evaluation (the search's cases re-simulated the
  engine's way: populations of 10 as batches, or one by one);
* cls ms: turning a run into a case (classification, objectives; ``gate``: the objectives only);
* eval ms: CPU per evaluation of the whole search (simulation, classification,
  NSGA-II and bookkeeping); evals/s/core = 1000 / eval ms and "x today" its
  ratio to the ``today`` engine measured in the same run;

and from the same search on 2 worker processes: the evaluations per second
(wall), the projected 10,000-evaluation search (from that rate plus the
pool's start-up, which a search pays once), the 2-worker scaling over the
serial run's wall rate, and the same two "if idle": what the CPU times say a
search would take with two free cores (the coordinator's CPU, which is serial,
plus the workers' CPU shared by two).  Targets (issue 10): >= 6x today's
evaluations/s per core, 10,000 evaluations in <= 30 s on 2 cores, scaling >= 1.8.

``--share K`` also measures whether searches sharing batches pays: K searches
(of different approaches and seeds) one after the other, then the same K
together (``run_searches``: one batch of 10 K lanes per generation), serial,
alternating; it checks that the results are identical.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The package the measuring process imports (set for a snapshot of another commit).
_PACKAGE_ENV = "WPGEN_BENCH_PACKAGE"
if _PACKAGE_ENV not in os.environ:
    sys.path.insert(0, str(ROOT))

#: The last commit before the batched engine (issue 10): scalar loops, one case per task.
TODAY_REF = "2b476c8"
ENGINES = ("today", "per-case", "batch", "gate")
TARGET_RATIO, TARGET_10K_S, TARGET_SCALING = 6.0, 30.0, 1.8
POP_SIZE = 10


# ---- what runs in the measuring process ---------------------------------------------------
def _one_case(task, point):
    """Today's unit of work: one simulation with its full log, summarised (importable by workers)."""
    from pytest_wpgen.engine.evaluate import summarise
    from pytest_wpgen.waypoints import Waypoints

    return summarise(task, task.vessel.simulate(Waypoints(point)))


class PerCaseEvaluator:
    """Today's evaluator: one case at a time; with workers, one case per pool task."""

    def __init__(self, workers: int):
        self.backend, self.n_workers = "per-case", workers
        self._pool = None
        if workers > 1:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))

    def evaluate(self, task, points):
        if self._pool is None:
            return [_one_case(task, p) for p in points]
        return [f.result() for f in [self._pool.submit(_one_case, task, p) for p in points]]

    def close(self):
        if self._pool is not None:
            self._pool.shutdown(wait=True)


def _evaluator(engine: str, workers: int):
    if engine in ("today", "per-case"):
        return PerCaseEvaluator(workers)
    from pytest_wpgen.engine.evaluate import ProcessEvaluator, SerialEvaluator

    return SerialEvaluator() if workers == 1 else ProcessEvaluator(workers)


def _workers_cpu(evaluator) -> float:
    """CPU seconds the evaluator's worker processes have used so far (Linux: /proc/<pid>/stat)."""
    pool = getattr(evaluator, "_pool", None)
    total = 0.0
    for pid in list(getattr(pool, "_processes", None) or {}):
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")      # utime + stime
    return total


def _started(engine: str, workers: int, task, plan):
    """An evaluator whose workers have started and loaded the compiled code; and the seconds it took.

    It evaluates one population first, so that the kernels of the batch sizes the
    search uses (one per lane capacity) are loaded (or compiled) before the clock runs.
    """
    t0 = time.perf_counter()
    evaluator = _evaluator(engine, workers)
    evaluator.evaluate(task, [plan.array] * POP_SIZE)
    return evaluator, time.perf_counter() - t0


def _breakdown(engine: str, task, cases, sample: int) -> tuple[float, float]:
    """(simulation, summary) CPU seconds per case, re-simulating the first ``sample`` cases the engine's way."""
    from pytest_wpgen.engine.evaluate import summarise

    points = [c.waypoints for c in cases[:sample]]
    vessel = task.vessel
    sim = summ = 0.0
    if engine in ("batch", "gate"):
        from pytest_wpgen.engine.evaluate import summarise_lanes

        from pytest_wpgen.engine.evaluate import simulate_lanes

        for i in range(0, len(points), POP_SIZE):
            t0 = time.process_time()
            lanes = simulate_lanes(task, points[i:i + POP_SIZE])     # as the search does: its lockstep calls
            t1 = time.process_time()
            summarise_lanes(task, lanes)
            sim, summ = sim + t1 - t0, summ + time.process_time() - t1
    else:
        for w in points:
            t0 = time.process_time()
            trajectory = vessel.simulate(w)
            t1 = time.process_time()
            summarise(task, trajectory)
            sim, summ = sim + t1 - t0, summ + time.process_time() - t1
    return sim / len(points), summ / len(points)


def _vector_path() -> str:
    try:
        from pytest_wpgen.vessels.kernel import vecmath
    except ImportError:
        return "scalar loops (no vecmath)"
    return vecmath.vector_path()


def measure(vessel_name: str, engine: str, workers: int, budget: int, strategy: str, seed: int,
            sample: int) -> dict:
    """One search of ``budget`` evaluations with ``workers``: wall and CPU seconds (and, serially, the breakdown)."""
    from pytest_wpgen import run_search, vessels
    from pytest_wpgen.engine.evaluate import EvaluationTask
    from pytest_wpgen.engine.space import SearchSpace

    vessel = vessels.get(vessel_name)
    try:                                  # the search's own reading of the method (not in older packages)
        from pytest_wpgen import profiles
    except ImportError:
        space = SearchSpace.for_vessel(vessel)
        task = EvaluationTask(vessel=vessel, plan=space.plan, worst_dist=space.max_distance)
    else:
        profile = profiles.get("paper")
        vessel = profile.vessel_for(vessel)          # e.g. the paper's depth range beyond the Remus 100 rating
        space = SearchSpace.for_vessel(vessel, depth_bounds=profile.depth_bounds)
        task = EvaluationTask(vessel=vessel, plan=space.plan, worst_dist=space.max_distance,
                              classifier=profile.classifier_for(vessel.name),
                              unstable_denominator=profile.unstable_denominator)
    out = {"vessel": vessel_name, "engine": engine, "workers": workers, "vector_path": _vector_path()}
    classify = {"classify_cases": "front"} if engine == "gate" else {}
    if engine == "gate":                  # what the search's own evaluations do: no classification
        import dataclasses

        task = dataclasses.replace(task, classify=False)
    evaluator, startup = _started(engine, workers, task, space.plan)
    w0, cpu0, t0 = _workers_cpu(evaluator), time.process_time(), time.perf_counter()
    try:
        result = run_search(vessel, strategy=strategy, budget=budget, pop_size=POP_SIZE, seed=seed, workers=evaluator,
                            **classify)
        wall, cpu, workers_cpu = time.perf_counter() - t0, time.process_time() - cpu0, _workers_cpu(evaluator) - w0
    finally:
        evaluator.close()
    out.update(n=result.n_evaluations, wall=wall, cpu=cpu, startup=startup)
    if workers > 1:
        out["workers_cpu"] = workers_cpu
    else:
        out["sim"], out["summary"] = _breakdown(engine, task, result.cases, sample)
    return out


def measure_share(vessel_name: str, share: int, budget: int, seed: int, repeats: int) -> dict:
    """CPU seconds per evaluation of ``share`` searches run one after the other vs together (``run_searches``)."""
    from pytest_wpgen import run_search, run_searches

    approaches = ("comb", "seed", "rnd", "random")
    searches = [{"vessel": vessel_name, "strategy": approaches[i % 4], "budget": budget, "pop_size": POP_SIZE,
                 "seed": seed + i} for i in range(share)]
    warm = [{**search, "budget": POP_SIZE} for search in searches]                 # load both batch sizes' kernels
    run_searches(warm)
    run_search(**warm[0])
    alone, together = [], []
    for _ in range(repeats):                                                        # A/B/A/B
        cpu0 = time.process_time()
        results = [run_search(**s) for s in searches]
        alone.append((time.process_time() - cpu0) / (share * budget))
        cpu0 = time.process_time()
        shared = run_searches(searches)
        together.append((time.process_time() - cpu0) / (share * budget))
        if shared != results:
            raise AssertionError("searches run together differ from the same searches alone")
    return {"vessel": vessel_name, "share": share, "alone": alone, "together": together,
            "vector_path": _vector_path()}


# ---- the orchestrating process -----------------------------------------------------------
def _snapshot(ref: str) -> Path:
    """A directory holding ``pytest_wpgen`` as it was at ``ref`` (kept between runs: its numba cache too)."""
    sha = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--verify", f"{ref}^{{commit}}"], check=True,
                         capture_output=True, text=True).stdout.strip()
    folder = Path(tempfile.gettempdir()) / f"pytest-wpgen-bench-{sha[:12]}"
    if not (folder / "pytest_wpgen" / "__init__.py").exists():
        folder.mkdir(parents=True, exist_ok=True)
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", sha, "pytest_wpgen"], check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(folder)], input=archive, check=True)
    return folder


def _subprocess(what: str, arguments: dict, snapshot: Path | None = None) -> dict:
    """``measure`` / ``measure_share`` with ``arguments`` in a fresh interpreter (of ``snapshot``'s package)."""
    env = dict(os.environ)
    if snapshot is not None:
        env[_PACKAGE_ENV] = str(snapshot)
        env["PYTHONPATH"] = os.pathsep.join([str(snapshot), *filter(None, [env.get("PYTHONPATH")])])
    call = [sys.executable, __file__, f"--{what}", json.dumps(arguments)]
    done = subprocess.run(call, env=env, capture_output=True, text=True, cwd=str(ROOT))
    if done.returncode != 0:
        raise RuntimeError(f"{what} {arguments} failed:\n{done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def _run(engine: str, snapshot: Path | None, args, vessel: str, workers: int) -> dict:
    return _subprocess("measure", {"vessel_name": vessel, "engine": engine, "workers": workers,
                                   "budget": args.budget, "strategy": args.strategy, "seed": args.seed,
                                   "sample": args.sample}, snapshot if engine == "today" else None)


def _row(serial: list[dict], pooled: dict | None, today: dict | None) -> dict:
    """The table's numbers from the serial repeats and the 2-worker run."""
    eval_ms = statistics.median(1e3 * r["cpu"] / r["n"] for r in serial)
    row = {
        "sim_ms": statistics.median(1e3 * r["sim"] for r in serial),
        "cls_ms": statistics.median(1e3 * r["summary"] for r in serial),
        "eval_ms": eval_ms,
        "per_core": 1e3 / eval_ms,
        "serial_rate": statistics.median(r["n"] / r["wall"] for r in serial),
        "vector_path": serial[0]["vector_path"],
    }
    row["ratio"] = row["per_core"] / today["per_core"] if today else None
    if pooled is not None:
        rate = pooled["n"] / pooled["wall"]
        idle = (pooled["cpu"] + pooled["workers_cpu"] / pooled["workers"]) / pooled["n"]   # s per evaluation
        row.update(rate2=rate, startup=pooled["startup"], ten_k=1e4 / rate + pooled["startup"],
                   ten_k_idle=1e4 * idle + pooled["startup"], scaling=rate / row["serial_rate"],
                   scaling_idle=(eval_ms / 1e3) / idle)
    return row


def _fmt(value, spec: str, width: int) -> str:
    return f"{'-':>{width}}" if value is None else f"{value:>{width}{spec}}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--budget", type=int, default=1000, help="evaluations per search (default 1000)")
    parser.add_argument("--vessels", nargs="*", default=None, help="default: every registered vessel")
    parser.add_argument("--engines", nargs="*", default=["today", "batch"], choices=ENGINES)
    parser.add_argument("--workers", type=int, default=2, help="the pooled run's workers (0: serial only)")
    parser.add_argument("--repeats", type=int, default=2, help="serial runs per engine, alternating (A/B/A/B)")
    parser.add_argument("--sample", type=int, default=200, help="cases re-simulated for the sim/cls breakdown")
    parser.add_argument("--today-ref", default=TODAY_REF, help=f"the commit measured as 'today' ({TODAY_REF})")
    parser.add_argument("--strategy", default="comb")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", default=None, help="also write every measurement to this file")
    parser.add_argument("--share", type=int, default=0, metavar="K",
                        help="also measure K searches run together (run_searches) against the same K alone")
    parser.add_argument("--measure", default=None, help=argparse.SUPPRESS)     # internal: one measurement
    parser.add_argument("--measure-share", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.measure is not None:
        print(json.dumps(measure(**json.loads(args.measure))))
        return 0
    if args.measure_share is not None:
        print(json.dumps(measure_share(**json.loads(args.measure_share))))
        return 0

    from pytest_wpgen import vessels

    names = args.vessels or list(vessels.names())
    snapshot = _snapshot(args.today_ref) if "today" in args.engines else None
    load = os.getloadavg()[0]
    print(f"{args.budget}-evaluation {args.strategy} searches, population {POP_SIZE}, seed {args.seed}; "
          f"'today' = {args.today_ref}; load average at start {load:.1f} on {os.cpu_count()} cores", flush=True)
    header = (f"{'vessel':<9} {'engine':<8} {'sim ms':>7} {'cls ms':>7} {'eval ms':>8} {'evals/s/core':>12} "
              f"{'x today':>7} | {args.workers}w evals/s {'10k s':>6} {'scaling':>7} | {'10k s idle':>10} "
              f"{'scaling idle':>12} | vector path")
    print(header)
    print("-" * len(header), flush=True)
    records = []
    for name in names:
        serial = {e: [] for e in args.engines}
        for _ in range(args.repeats):
            for engine in args.engines:
                serial[engine].append(_run(engine, snapshot, args, name, 1))
        pooled = {e: _run(e, snapshot, args, name, args.workers) if args.workers > 1 else None
                  for e in args.engines}
        records += [r for runs in serial.values() for r in runs] + [r for r in pooled.values() if r]
        today = _row(serial["today"], None, None) if "today" in serial else None
        for engine in args.engines:
            row = _row(serial[engine], pooled[engine], today if engine != "today" else None)
            verdict = ""
            if row["ratio"] is not None:
                verdict = " ok" if row["ratio"] >= TARGET_RATIO else " MISS"
            pool_text = (f"{row['rate2']:>11.1f} {row['ten_k']:>6.1f} {row['scaling']:>7.2f} | "
                         f"{row['ten_k_idle']:>10.1f} {row['scaling_idle']:>12.2f}") if pooled[engine] else \
                f"{'-':>11} {'-':>6} {'-':>7} | {'-':>10} {'-':>12}"
            print(f"{name:<9} {engine:<8} {row['sim_ms']:>7.2f} {row['cls_ms']:>7.2f} {row['eval_ms']:>8.2f} "
                  f"{row['per_core']:>12.1f} {_fmt(row['ratio'], '.1f', 6)}{verdict:<1} | {pool_text} | "
                  f"{row['vector_path']}", flush=True)
    print(f"targets: x today >= {TARGET_RATIO:g}, 10k s <= {TARGET_10K_S:g} on 2 cores, scaling >= {TARGET_SCALING:g}; "
          f"load average {os.getloadavg()[0]:.1f}")
    if args.share > 1:
        print(f"\n{args.share} searches of {args.budget} evaluations together (one batch of {args.share * POP_SIZE} "
              f"lanes per generation) vs one after the other, serial, CPU ms per evaluation, A/B x {args.repeats}:")
        for name in names:
            shared = _subprocess("measure-share", {"vessel_name": name, "share": args.share, "budget": args.budget,
                                                   "seed": args.seed, "repeats": args.repeats})
            records.append(shared)
            alone, together = (statistics.median(shared[k]) for k in ("alone", "together"))
            print(f"{name:<9} alone {1e3 * alone:6.2f}  together {1e3 * together:6.2f}  "
                  f"together / alone {together / alone:.2f}  ({shared['vector_path']}; identical results)", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(records, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
