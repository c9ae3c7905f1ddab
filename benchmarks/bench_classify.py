"""Classification cost per evaluation: the per-leg reference against the batched classifier, side by side.

    python benchmarks/bench_classify.py                  # every vessel, a population of 10 lanes, 5 rounds
    python benchmarks/bench_classify.py --vessels npsauv --lanes 10 --rounds 9

A population of ``--lanes`` waypoint sets drawn uniformly in the vessel's search
space is simulated once; then, alternating in one process (A/B/A/B, so that
other load hits both alike), the lanes are classified

* A: one leg and one signal at a time (``leg_classes``: an FFT and scipy's
  ``find_peaks`` per leg and signal, the classifier before the batched path);
* B: as one batch (``classify_lanes``: batched FFTs over lanes and legs, the peak
  test vectorised, a leg found unstable not looked at again).

Both must give the same classes (checked).  Printed: ms per evaluation
(median over the rounds) of A and B, their ratio, and — measured in the same
rounds — the simulation of the same lanes (S), so that classification can be
read as a share of an evaluation on this machine at this load.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pytest_wpgen import profiles, vessels  # noqa: E402
from pytest_wpgen.engine.classify import (LaneRecord, classify_lanes, leg_classes,  # noqa: E402
                                           trajectory_signals)
from pytest_wpgen.engine.space import SearchSpace  # noqa: E402


def reference(trajectories, settings):
    return [leg_classes(trajectory_signals(t, settings.signals), t.leg, t.n_legs,
                        min(len(t.switch_times), t.n_legs), settings) for t in trajectories]


def batched(trajectories, settings):
    return classify_lanes([LaneRecord.from_trajectory(t, settings.signals) for t in trajectories], settings)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vessels", default="mariner,remus100,npsauv")
    parser.add_argument("--lanes", type=int, default=10)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    print(f"{'vessel':9} {'profile':13} {'S ms/eval':>10} {'A ms/eval':>10} {'B ms/eval':>10} {'A/B':>6} "
          f"{'A/S':>6} {'B/S':>6}  classes equal")
    for name in args.vessels.split(","):
        vessel = vessels.get(name)
        space = SearchSpace.for_vessel(vessel)
        rng = np.random.default_rng(args.seed)
        plans = space.points(space.sample_uniform(rng, args.lanes))
        runs = [vessel.simulate(w) for w in plans]
        keep = [i for i, t in enumerate(runs) if not t.diverged]
        runs, plans = [runs[i] for i in keep], [plans[i] for i in keep]
        for profile_name in profiles.names():
            settings = profiles.get(profile_name).classifier_for(name).replace(leg_split="guidance")
            a_times, b_times, s_times = [], [], []
            same = True
            for _ in range(args.rounds):
                t0 = time.perf_counter()
                a = reference(runs, settings)
                t1 = time.perf_counter()
                b = batched(runs, settings)
                t2 = time.perf_counter()
                for w in plans:
                    vessel.simulate(w)
                t3 = time.perf_counter()
                a_times.append((t1 - t0) / len(runs))
                b_times.append((t2 - t1) / len(runs))
                s_times.append((t3 - t2) / len(runs))
                same &= a == b
            a_ms, b_ms, s_ms = (1e3 * statistics.median(x) for x in (a_times, b_times, s_times))
            print(f"{name:9} {profile_name:13} {s_ms:10.3f} {a_ms:10.3f} {b_ms:10.3f} {a_ms / b_ms:6.1f} "
                  f"{a_ms / s_ms:6.2f} {b_ms / s_ms:6.2f}  {same}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
