"""Where the paper's share of unique path types can come from: the fronts against every evaluation.

    python experiments/scripts/rq3_unique_paths.py --out docs/campaign     # run 0 of the full campaign, 10,000 evaluations
    python experiments/scripts/rq3_unique_paths.py --budget 1000 --runs 2 --out /tmp/u

The paper's RQ3 table of unique full paths gives, for the NPS AUV, up to 75 % of the
74 path types an N = 7 plan can have, "from all the solutions on a Pareto front": about
52 types, where PlatEMO's front (the non-dominated members of a final population of 10)
holds at most 10.  This script runs the full campaign's searches again (its seeds, so
the same searches: the objectives never read the classes; the archive front is checked
against the committed result file) with every evaluation classified, and counts the
unique path types (a leg's classes, in order) among three sets of solutions:

* PlatEMO's front, as the report does;
* the archive front (every non-dominated evaluation);
* every evaluation of the search.

Each count is a percentage of the paper's number of possible types, 2^(N-1) + 2(N-2).
Counted under the paper's classifier, and for the vessels named by
``--authors-code-vessels`` (the Mariner by default, whose roll and pitch are zero, so
that the paper's classifier gives it almost no types) under the authors' classifier
too (a second search with the same seed).  Written to ``<out>/rq3_unique_paths.md`` and
``.csv`` by this script.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pytest_wpgen import profiles, run_searches, vessels  # noqa: E402
from wpgen_experiments import paper  # noqa: E402
from wpgen_experiments.campaign import CampaignSpec  # noqa: E402
from wpgen_experiments.pathtypes import max_path_types  # noqa: E402

APPROACHES = ("seed", "comb", "rnd", "random")
COLUMNS = ("vessel", "approach", "run", "classifier", "final_front_pct", "archive_pct", "all_evaluations_pct",
           "paper_pct", "final_front_size", "archive_size", "archive_matches_campaign")


def _unique_pct(cases, n_waypoints: int) -> float:
    return 100.0 * len({tuple(c.leg_classes) for c in cases}) / max_path_types(n_waypoints)


def _matches_campaign(result, campaign: Path, relpath: str) -> str:
    """Whether the archive front equals the committed run's (waypoints to 1e-5 m): yes / no / not committed."""
    path = campaign / relpath
    if not path.exists():
        return "not committed"
    data = json.loads(path.read_text())
    stored = [data["members"][k]["waypoints"] for k in data["archive_front"]]
    ours = [c.waypoints.tolist() for c in result.front]
    same = len(stored) == len(ours) and all(
        abs(a - b) <= 1e-5 for s, o in zip(stored, ours) for p, q in zip(s, o) for a, b in zip(p, q))
    return "yes" if same else "no"


def _read_rows(path: Path) -> list[dict]:
    """The rows of a CSV this script wrote (numbers as numbers)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["run"] = int(r["run"])
        for key in ("final_front_pct", "archive_pct", "all_evaluations_pct"):
            r[key] = float(r[key])
        r["paper_pct"] = float(r["paper_pct"]) if r["paper_pct"] else None
        r["final_front_size"], r["archive_size"] = int(r["final_front_size"]), int(r["archive_size"])
    return rows


def _cell(pct: float, n_types: int) -> str:
    return f"{pct:.1f}% ({round(pct * n_types / 100)})"


def _write_markdown(rows: list[dict], args, out: Path, how: str) -> None:
    options = (f"--budget {args.budget} --runs {args.runs} --vessels {args.vessels} "
               f"--authors-code-vessels {args.authors_code_vessels} --out {args.out}")
    lines = [
        "# RQ3: unique path types on the fronts and among every evaluation",
        "",
        f"Written by `python experiments/scripts/rq3_unique_paths.py {options}` ({how}). The searches are runs 0..{args.runs - 1} of the full campaign (its "
        f"seeds; paper profile), every evaluation classified. A cell is the number of unique path types in that "
        f"set of solutions as a % of the paper's possible types, 2^(N-1) + 2(N-2) (40 for the Mariner, N = 6; "
        f"74 for the AUVs, N = 7), and in brackets the number of types. \"paper\" is the paper's mean % of unique "
        f"paths on a front. A path's legs are classified up to the first waypoint it misses and missing after "
        f"it, so 2^N - 1 types can occur (63 for N = 6, 127 for N = 7): more than the paper's count, which a "
        f"cell above 100 % shows.",
        "",
        "| AV | approach | run | classifier | PlatEMO's front | archive front | every evaluation | paper "
        "| front sizes (PlatEMO's / archive) | archive = campaign's |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        n_types = max_path_types(vessels.get(r["vessel"]).default_waypoints.n)
        target = "–" if r["paper_pct"] is None else f"{r['paper_pct']:.2f}%"
        lines.append(f"| {r['vessel']} | {r['approach']} | {r['run']} | {r['classifier']} | "
                     f"{_cell(r['final_front_pct'], n_types)} | {_cell(r['archive_pct'], n_types)} | "
                     f"{_cell(r['all_evaluations_pct'], n_types)} | {target} | "
                     f"{r['final_front_size']} / {r['archive_size']} | {r['archive_matches_campaign']} |")
    (out / "rq3_unique_paths.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out / 'rq3_unique_paths.md'} and {out / 'rq3_unique_paths.csv'}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=10_000)
    parser.add_argument("--runs", type=int, default=1, help="runs 0 .. runs-1 of the campaign (default 1)")
    parser.add_argument("--vessels", default="mariner,remus100,npsauv")
    parser.add_argument("--authors-code-vessels", default="mariner",
                        help="vessels also counted under the authors' classifier (default: mariner)")
    parser.add_argument("--campaign", default="docs/campaign/full", help="the campaign whose seeds are used")
    parser.add_argument("--out", default="docs/campaign")
    parser.add_argument("--render", action="store_true",
                        help="no searching: rewrite <out>/rq3_unique_paths.md from its CSV (give the options it ran with)")
    args = parser.parse_args(argv)
    if args.render:
        out = Path(args.out)
        _write_markdown(_read_rows(out / "rq3_unique_paths.csv"), args, out, "the table rendered from `rq3_unique_paths.csv` by `--render`")
        return 0
    names = args.vessels.split(",")
    spec = CampaignSpec(vessels=tuple(names), approaches=APPROACHES, runs=args.runs, budget=args.budget)
    tasks = [t for t in spec.tasks() if t.run < args.runs]
    rows = []
    started = time.perf_counter()
    for vessel in names:
        ship = profiles.get("paper").vessel_for(vessels.get(vessel))
        classifiers = {"paper": None}
        if vessel in args.authors_code_vessels.split(","):
            classifiers["authors-code"] = profiles.get("authors-code").classifier_for(vessel)
        mine = [t for t in tasks if t.vessel == vessel]
        for name, classifier in classifiers.items():
            extra = {} if classifier is None else {"classifier": classifier}
            results = run_searches([{"vessel": ship, "strategy": t.approach, "budget": t.budget, "seed": t.seed,
                                     "profile": "paper", "classify_cases": "all", **extra} for t in mine])
            for task, result in zip(mine, results):
                n = result.plan.n
                rows.append({
                    "vessel": vessel, "approach": task.approach, "run": task.run, "classifier": name,
                    "final_front_pct": _unique_pct(result.final_front, n),
                    "archive_pct": _unique_pct(result.front, n),
                    "all_evaluations_pct": _unique_pct(result.cases, n),
                    "paper_pct": paper.RQ3_UNIQUE.get((vessel, task.approach)),
                    "final_front_size": len(result.final_front), "archive_size": len(result.front),
                    "archive_matches_campaign": _matches_campaign(result, Path(args.campaign), task.relpath),
                })
                print(f"{vessel} {task.approach} run {task.run} ({name}): " + ", ".join(
                    f"{k} {rows[-1][k]:.1f}" for k in ("final_front_pct", "archive_pct", "all_evaluations_pct"))
                    + f"; matches the campaign: {rows[-1]['archive_matches_campaign']}"
                    + f" [{time.perf_counter() - started:.0f} s]", flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "rq3_unique_paths.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    _write_markdown(rows, args, out, f"{time.perf_counter() - started:.0f} s of searching; `--render` rewrites "
                                      f"this table from `rq3_unique_paths.csv`")
    return 0


if __name__ == "__main__":
    sys.exit(main())
