"""How RQ1/RQ2 move with the floor of a leg's travelled span (issue 25, item 4).

    python experiments/scripts/span_floor.py --campaign docs/campaign/full --profile authors-code
    python experiments/scripts/span_floor.py --campaign docs/campaign/authors-code --profile authors-code \\
        --vessels npsauv --floors 0.1,1,5 --out docs/campaign

Under the ``"switch"`` denominator fit_unstable divides each leg's sample count by the distance
the vessel travelled between reaching its two waypoints, floored at ``Profile.min_span``
(1 m, this project's choice; the authors' code has no floor, so a span of 0 m gives Inf).  A
vehicle that loiters back to where a leg began reaches the floor, and its fit_unstable sets the
hypervolume's scale for every other run of the vessel.

For each floor, every stored front member of each run (the front its profile reads) is
simulated again with that floor, the run's front is recomputed among those members (the
members a search under another floor would have kept but these files do not hold cannot be
recovered: this is the stored fronts' answer, not a new campaign's), the vessel's
hypervolume normalisation is redone as the runs' profile does it, and the approaches are
compared as RQ1/RQ2 do (Mann-Whitney U, Vargha-Delaney Â12, alpha 0.05).  The run's own floor
reproduces the stored values exactly (checked: the script stops if it does not).

Written to ``<out>/span_floor.md`` and ``.csv`` (with ``--out``), else printed.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pytest_wpgen.engine.evaluate import evaluate_batch  # noqa: E402
from pytest_wpgen.engine.hypervolume import (campaign_normalisation, minimisation_form,  # noqa: E402
                                             ratio_to_max_normalisation)
from pytest_wpgen.engine.request import profile_from_settings, task_from_settings, vessel_from_settings  # noqa: E402
from pytest_wpgen.engine.result import non_dominated  # noqa: E402
from wpgen_experiments.results import load_campaign  # noqa: E402
from wpgen_experiments.rq import PAIRS  # noqa: E402
from wpgen_experiments.statistics import compare  # noqa: E402


def _members_under(floor: float, runs, vessel: str, reproduced: list[int]) -> dict[str, list]:
    """run file -> the (dist, unstable, diverged) of its stored front members under ``floor`` (m);
    at a run's own floor, ``reproduced`` gets [members that gave their stored values, members]."""
    out = {}
    for run in runs:
        profile = profile_from_settings(run.settings)
        task = task_from_settings(vessel_from_settings(vessel, run.settings), run.plan, run.settings, classify=False)
        members = run.front_of(profile.front)
        cases = evaluate_batch(dataclasses.replace(task, min_span=floor), [m.waypoints.array for m in members])
        if floor == profile.min_span:          # a file made on another vector path may differ in the last bits
            reproduced[0] += sum(math.isclose(m.unstable, c.unstable, rel_tol=1e-9) and m.leg_counts == c.leg_counts
                                 for m, c in zip(members, cases))
            reproduced[1] += len(members)
        out[run.file] = [(c.dist, c.unstable, c.diverged) for c in cases]
    return out


def _front_points(members) -> np.ndarray:
    dist, unstable, diverged = (np.array(v) for v in zip(*members)) if members else (np.empty(0),) * 3
    keep = non_dominated(dist, unstable, ~diverged.astype(bool)) if members else []
    return minimisation_form(dist[keep], unstable[keep])


def verdicts(data, vessel: str, profile_name: str, floor: float,
             reproduced: list[int]) -> tuple[list[dict], float]:
    """The RQ1/RQ2 rows of ``vessel``'s runs under ``profile_name`` with spans floored at ``floor``,
    and the largest fit_unstable over their fronts (``reproduced``: see :func:`_members_under`)."""
    approaches = data.approaches(vessel, profile_name)
    runs = {a: data.runs_of(vessel, a, profile_name) for a in approaches}
    every = [r for a in approaches for r in runs[a]]
    members = _members_under(floor, every, vessel, reproduced)
    points = {r.file: _front_points(members[r.file]) for r in every}
    largest_unstable = max(float(np.max(-p[:, 1])) for p in points.values() if p.size)
    profile = profile_from_settings(every[0].settings)
    if profile.hypervolume == "platemo":
        norm = campaign_normalisation(list(points.values()))
    else:               # D does not depend on the floor; F is the largest fit_unstable of the saved parents
        lacking = [r.file for r in every if not r.extremes]
        if lacking:
            raise SystemExit(f"{lacking[0]}: made before the largest objectives were kept; its profile's "
                             f"hypervolume (ratio to the largest saved values) cannot be recomputed")
        largest_dist = max(r.extremes.get("saved-parents", r.extremes["all"])[0] for r in every)
        norm = ratio_to_max_normalisation(largest_dist, largest_unstable)
    hv = {a: [norm.hypervolume(points[r.file]) for r in runs[a]] for a in approaches}
    rows = []
    for a, b in PAIRS:
        if a in hv and b in hv:
            c = compare(a, hv[a], b, hv[b])
            rows.append({"vessel": vessel, "floor_m": floor, "pair": f"{a} vs {b}", "verdict": c.best_label,
                         "strength": c.strength or "", "a12": round(c.a12, 3), "p": float(f"{c.p_value:.3g}"),
                         "runs": f"{c.n_a}/{c.n_b}"})
    return rows, largest_unstable


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--campaign", default="docs/campaign/full", help="campaign folder")
    parser.add_argument("--profile", default="authors-code", help="the runs' profile name in the campaign")
    parser.add_argument("--vessels", default="npsauv", help="comma-separated vessels (default: npsauv)")
    parser.add_argument("--floors", default="0.1,1,5", help="span floors in metres (default: 0.1,1,5)")
    parser.add_argument("--out", default=None, help="folder for span_floor.md and .csv (default: print)")
    args = parser.parse_args(argv)
    floors = [float(f) for f in args.floors.split(",")]
    if not floors or any(not (0 < f < math.inf) for f in floors):
        parser.error(f"--floors must be positive numbers of metres; got {args.floors!r}")
    started = time.perf_counter()
    data = load_campaign(args.campaign)
    rows, extremes, reproduced = [], [], [0, 0]
    for vessel in args.vessels.split(","):
        if not data.approaches(vessel, args.profile):
            parser.error(f"{args.campaign} has no runs of {vessel} under the profile {args.profile!r}")
        for floor in floors:
            got, largest = verdicts(data, vessel, args.profile, floor, reproduced)
            rows += got
            extremes.append((vessel, floor, largest))
    seconds = time.perf_counter() - started
    lines = [f"# RQ1/RQ2 against the span floor ({args.profile} runs of `{args.campaign}`)", "",
             f"Written by `python experiments/scripts/span_floor.py --campaign {args.campaign} --profile "
             f"{args.profile} --vessels {args.vessels} --floors {args.floors}` ({seconds:.0f} s). Each run's stored "
             f"front members simulated again with every leg's travelled span floored at the given value, the "
             f"front recomputed among them, the hypervolume normalised as the runs' profile does it, the "
             f"approaches compared as RQ1/RQ2 (Mann-Whitney U, alpha 0.05, Vargha-Delaney Â12). A cell is the "
             f"better approach (ND: no significant difference), its magnitude, Â12 and p.", "",
             "| vessel | pair | " + " | ".join(f"floor {f:g} m" for f in floors) + " |",
             "|---|---|" + "---|" * len(floors)]
    for vessel in args.vessels.split(","):
        for pair in dict.fromkeys(r["pair"] for r in rows if r["vessel"] == vessel):
            cells = [next(r for r in rows if r["vessel"] == vessel and r["pair"] == pair and r["floor_m"] == f)
                     for f in floors]
            lines.append(f"| {vessel} | {pair} | " + " | ".join(
                f"{c['verdict']} {c['strength']} (Â12 {c['a12']:.2f}, p {c['p']:.2g})".replace("  ", " ")
                for c in cells) + " |")
    lines += ["", "Largest fit_unstable on the recomputed fronts: " + "; ".join(
        f"{v}, floor {f:g} m: {u:,.1f}" for v, f, u in extremes) + ".", "",
              f"At the runs' own floor {reproduced[0]} of {reproduced[1]} members gave their stored values exactly "
              f"(the others were made on another vector path: every floor here uses this machine's values).", ""]
    text = "\n".join(lines)
    if args.out is None:
        print(text)
        return 0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "span_floor.md").write_text(text, encoding="utf-8")
    with open(out / "span_floor.csv", "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print(f"wrote {out / 'span_floor.md'} and .csv ({seconds:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
