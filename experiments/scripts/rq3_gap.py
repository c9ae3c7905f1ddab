"""What closes the RQ3 gap on the Mariner: unstable sub-paths on the fronts under classifier variants.

    python experiments/scripts/rq3_gap.py                        # budgets 200 and 1000, 3 seeds, comb
    python experiments/scripts/rq3_gap.py --budgets 200,1000,3000 --seeds 5 --out docs/campaign

For each budget, seed and objective profile (the fit_unstable denominator and
search space of ``paper`` and of ``authors-code``), one NSGA-II search (comb
seeding) runs; the members of its two fronts (PlatEMO's final population and
the archive) are re-simulated and classified under each classifier variant
below, one change at a time from the audit's "authors' code" reading.  The
table gives the share of unstable sub-paths over all front members (pooled
over the seeds).  Written to ``<out>/rq3_gap.md`` and ``.csv`` by this script.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pytest_wpgen import profiles, run_search, vessels  # noqa: E402
from pytest_wpgen.engine.classify import ClassifierSettings, LaneRecord, classify_lanes  # noqa: E402

PAPER = ClassifierSettings()
RAW_GUIDANCE = profiles.AUTHORS_CODE.classifier_for("mariner").replace(leg_split="guidance", peak_rule="paper")

#: name -> (classifier, what changes from the row before it)
VARIANTS = {
    "paper": (PAPER, "roll/pitch/yaw, threshold 0.1, autocovariance, guidance legs"),
    "paper, surge/sway": (PAPER.replace(signals=("surge", "sway")), "the authors' signals, the paper's threshold"),
    "audit: authors' code": (RAW_GUIDANCE, "surge/sway, 0.01, raw xcorr, guidance legs (the audit's reading)"),
    "+ mean removed": (RAW_GUIDANCE.replace(remove_mean=True), "the audit's reading with the autocovariance"),
    "+ their peak rule": (RAW_GUIDANCE.replace(peak_rule="authors-code"), "peaks minus the lag-0 one"),
    "+ their leg split": (RAW_GUIDANCE.replace(peak_rule="authors-code", leg_split="r-switch"),
                          "legs end at the first sample within R_switch: the authors' code in full"),
    "+ spacing 2K/100": (RAW_GUIDANCE.replace(peak_rule="authors-code", leg_split="r-switch",
                                              min_peak_distance=0.02),
                         "peak spacing of 1/100 of the two-sided acf's length"),
    "+ split, mean removed": (RAW_GUIDANCE.replace(peak_rule="authors-code", leg_split="r-switch", remove_mean=True),
                              "the authors' code in full with the autocovariance"),
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budgets", default="200,1000")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--strategy", default="comb")
    parser.add_argument("--out", default="docs/campaign")
    args = parser.parse_args(argv)
    budgets = [int(b) for b in args.budgets.split(",")]
    ship = vessels.get("mariner")
    rows = []
    started = time.perf_counter()
    for objectives in ("paper", "authors-code"):
        for budget in budgets:
            tallies = {(kind, v): [0, 0] for kind in ("final-population", "archive") for v in VARIANTS}
            members = {"final-population": 0, "archive": 0}
            for seed in range(args.seeds):
                res = run_search(ship, strategy=args.strategy, budget=budget, seed=seed, profile=objectives,
                                 classify_cases=False)
                for kind in ("final-population", "archive"):
                    cases = [c for c in res.front_of(kind) if not c.diverged]
                    members[kind] += len(cases)
                    lanes = [LaneRecord.from_trajectory(ship.simulate(c.waypoints, stop_at_last_waypoint=False))
                             for c in cases]
                    for name, (settings, _) in VARIANTS.items():
                        for classes in classify_lanes(lanes, settings, ship.r_switch):
                            tallies[(kind, name)][0] += sum(c == "unstable" for c in classes)
                            tallies[(kind, name)][1] += len(classes)
            for (kind, name), (unstable, total) in tallies.items():
                rows.append((objectives, budget, kind, name, members[kind], 100.0 * unstable / max(total, 1)))
            print(f"{objectives} budget {budget}: done at {time.perf_counter() - started:.0f} s", flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "rq3_gap.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(("objectives", "budget", "front", "classifier", "front_members", "unstable_percent"))
        w.writerows(rows)
    lines = ["# What closes the RQ3 gap on the Mariner", "",
             f"Written by `python experiments/scripts/rq3_gap.py --budgets {args.budgets} --seeds {args.seeds} "
             f"--strategy {args.strategy}` ({time.perf_counter() - started:.0f} s). Share of unstable sub-paths "
             f"(%) over every member of the fronts of {args.seeds} {args.strategy} searches (seeds 0..{args.seeds - 1}),"
             " re-simulated and classified under each variant. The paper: 81–83 %.", ""]
    kinds = ("final-population", "archive")
    header = ["classifier", "what it is"] + [f"{o} obj., {b} ev., {k}" for o in ("paper", "authors-code")
                                             for b in budgets for k in kinds]
    lines += ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    value = {(r[0], r[1], r[2], r[3]): r for r in rows}
    for name, (_, what) in VARIANTS.items():
        cells = [f"{value[(o, b, k, name)][5]:.1f} ({value[(o, b, k, name)][4]})"
                 for o in ("paper", "authors-code") for b in budgets for k in kinds]
        lines.append(f"| {name} | {what} | " + " | ".join(cells) + " |")
    lines += ["", "Cells: unstable % (front members pooled over the seeds). Objectives: the fit_unstable denominator "
              "and search space of that profile (the Mariner has no depth, so only the denominator differs)."]
    (out / "rq3_gap.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
