"""The paper's published figures (Section 5, Tables "RQ1 and RQ2", "RQ3"), as data.

These are the numbers the side-by-side tables compare with; they are the
paper's, transcribed once here, never computed.  Keys use the project's names:
vessels ``mariner``, ``remus100``, ``npsauv``; approaches ``seed``, ``comb``,
``rnd``, ``random`` (RS); sub-path classes ``stable``, ``unstable``, ``missing``.
"""

from __future__ import annotations

from types import MappingProxyType

__all__ = ["RUNS", "BUDGET", "RQ1_RQ2", "RQ3_SUBPATHS", "RQ3_UNIQUE"]

#: Runs per vessel and approach, and simulations per run, in the paper.
RUNS = 30
BUDGET = 10_000

#: (vessel, A, B) -> (best approach or None for ND, strength or None).
RQ1_RQ2 = MappingProxyType({
    ("mariner", "random", "seed"): ("seed", "large"),
    ("mariner", "random", "comb"): ("comb", "large"),
    ("mariner", "random", "rnd"): ("rnd", "large"),
    ("mariner", "seed", "comb"): (None, None),
    ("mariner", "seed", "rnd"): (None, None),
    ("mariner", "comb", "rnd"): (None, None),
    ("remus100", "random", "seed"): ("random", "large"),
    ("remus100", "random", "comb"): ("comb", "large"),
    ("remus100", "random", "rnd"): ("rnd", "large"),
    ("remus100", "seed", "comb"): ("comb", "large"),
    ("remus100", "seed", "rnd"): ("rnd", "large"),
    ("remus100", "comb", "rnd"): (None, None),
    ("npsauv", "random", "seed"): (None, None),
    ("npsauv", "random", "comb"): (None, None),
    ("npsauv", "random", "rnd"): (None, None),
    ("npsauv", "seed", "comb"): (None, None),
    ("npsauv", "seed", "rnd"): (None, None),
    ("npsauv", "comb", "rnd"): (None, None),
})

#: (vessel, approach, class) -> % of the sub-paths on the Pareto fronts (mean over 30 runs).
RQ3_SUBPATHS = MappingProxyType({
    ("mariner", "seed", "stable"): 16.89, ("mariner", "seed", "unstable"): 83.11, ("mariner", "seed", "missing"): 0.0,
    ("mariner", "comb", "stable"): 17.57, ("mariner", "comb", "unstable"): 82.43, ("mariner", "comb", "missing"): 0.0,
    ("mariner", "rnd", "stable"): 18.72, ("mariner", "rnd", "unstable"): 81.28, ("mariner", "rnd", "missing"): 0.0,
    ("remus100", "seed", "stable"): 74.72, ("remus100", "seed", "unstable"): 20.17,
    ("remus100", "seed", "missing"): 5.12,
    ("remus100", "comb", "stable"): 68.98, ("remus100", "comb", "unstable"): 24.47,
    ("remus100", "comb", "missing"): 6.54,
    ("remus100", "rnd", "stable"): 68.12, ("remus100", "rnd", "unstable"): 25.23,
    ("remus100", "rnd", "missing"): 6.65,
    ("npsauv", "seed", "stable"): 79.84, ("npsauv", "seed", "unstable"): 18.20, ("npsauv", "seed", "missing"): 1.95,
    ("npsauv", "comb", "stable"): 68.88, ("npsauv", "comb", "unstable"): 25.40, ("npsauv", "comb", "missing"): 5.72,
    ("npsauv", "rnd", "stable"): 69.80, ("npsauv", "rnd", "unstable"): 25.30, ("npsauv", "rnd", "missing"): 4.90,
})

#: (vessel, approach) -> mean % of unique path types on a front, of 2^(N-1) + 2(N-2).
RQ3_UNIQUE = MappingProxyType({
    ("mariner", "seed"): 9.65, ("mariner", "comb"): 12.00, ("mariner", "rnd"): 13.15,
    ("remus100", "seed"): 23.24, ("remus100", "comb"): 30.45, ("remus100", "rnd"): 37.88,
    ("npsauv", "seed"): 36.35, ("npsauv", "comb"): 70.62, ("npsauv", "rnd"): 74.81,
})
