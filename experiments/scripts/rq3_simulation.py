"""RQ3 under other simulations of the same plans: MSS's noise, a doubled horizon, the NPS AUV's 2024-25 autopilot.

    python experiments/scripts/rq3_simulation.py --out docs/campaign       # runs 0..29 of docs/campaign/full, 2 noise seeds
    python experiments/scripts/rq3_simulation.py --runs 3 --noise-seeds 1 --vessels mariner --out /tmp/s

Three ways in which the authors' simulations may differ from the campaign's:

* **Noise.**  MSS's scripts, as published, switch their random disturbances on: the
  Mariner's measurement noise on r, x, y and psi, the Remus 100's noisy ocean current
  (its 3-D ALOS mode), the NPS AUV's random-walk current.  Our vessels, like the MSS
  reference runs they are checked against, run without them unless ``simulate`` is
  given a ``noise_seed``, and the campaign ran without them.  The authors' Mariner
  wrapper (``marinerPath.m`` in their repository) keeps the noise on, unseeded; their
  AUV wrappers are not in the repository.
* **Horizon.**  The same wrapper simulates up to twice the script's T_final
  (``N = round(t_f/h)*2``), so a plan that needs more than T_final is not cut short.
* **MSS's version.**  Our vessels port the MSS snapshot of 2026-07-24; the paper (GECCO
  2025) ran an earlier one, which neither it nor the authors' code names.  From its
  creation (2024-06-05) until 2025-10-06, ``SIMnpsauv.m`` placed the poles of its pitch
  and yaw autopilots at ζ = 1.0, ωn = 1.2 rad/s (pitch) and ζ = 1.0, ωn = 0.8 rad/s
  (yaw); since then at 0.8, 0.6 and 0.8, 1.0.  Those are navigation parameters of our
  NPS AUV, so that change can be tried; the other changes since (models, the Remus
  100's pitch autopilot, the LOS observer) cannot without porting the old code.

This script takes PlatEMO's fronts (the report's primary reading: the non-dominated
members of the final population) of runs 0..R-1 of every WPgen approach of the
committed campaign and classifies their members under the paper's and the authors'
classifier: as the campaign did (no noise, the script's T_final, today's MSS), with
the noise on (seeds 0..S-1; every member of a run gets the same draws for one seed),
over 2 × T_final, both, and (NPS AUV only) with the 2024-25 autopilot gains.  A cell
is the mean share of stable, unstable or missing sub-paths over the runs (a run's
share pools its noise seeds).  The first reading must give the campaign's stored
classes; a column checks it.

The plans stay the campaign's searches'.  A search under other simulations would
find other fronts, so this measures what each change does to the classification of
the same plans, not the campaign the authors ran.  Written to
``<out>/rq3_simulation.md`` and ``.csv``.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pytest_wpgen import profiles, vessels  # noqa: E402
from wpgen_experiments import paper  # noqa: E402
from wpgen_experiments.campaign import CampaignSpec  # noqa: E402
from wpgen_experiments.compact import CompactResult, member_classes  # noqa: E402
from wpgen_experiments.pathtypes import mean_shares, subpath_shares  # noqa: E402
from pytest_wpgen.engine.classify import LEG_CLASSES  # noqa: E402

APPROACHES = ("seed", "comb", "rnd")          # the paper's RQ3 has the WPgen approaches only
CLASSIFIERS = ("paper", "authors-code")
#: vessel -> its navigation as an earlier MSS set it (SIMnpsauv.m, 2024-06-05 .. 2025-10-06)
MSS_2024_NAVIGATION = {"npsauv": {"wn_theta": 1.2, "zeta_theta": 1.0, "wn_psi": 0.8, "zeta_psi": 1.0}}


@dataclass(frozen=True)
class Reading:
    """One way of simulating the front members: noise on or off, horizon (× T_final), MSS 2024-25 navigation."""

    key: str
    title: str
    noise: bool = False
    horizon: int = 1
    mss_2024: bool = False

    def applies_to(self, vessel_name: str) -> bool:
        return not self.mss_2024 or vessel_name in MSS_2024_NAVIGATION


READINGS = (
    Reading("campaign", "as the campaign"),
    Reading("noise", "noise on", noise=True),
    Reading("2T", "2 × T_final", horizon=2),
    Reading("noise_2T", "noise on, 2 × T_final", noise=True, horizon=2),
    Reading("mss_2024", "MSS 2024-25 autopilot", mss_2024=True),
)
COUNTS = ("members", "missing_a_waypoint", "reach_it_within_2T")
COLUMNS = ("vessel", "approach", "class", "paper_pct", *(f"{c}_{r.key}_pct" for c in CLASSIFIERS for r in READINGS),
           "runs", *COUNTS, "noise_seeds", "campaign_equals_stored")


def _first_missing(classes) -> int:
    """The index of the first missing leg (the number of legs when none is)."""
    return list(classes).index("missing") if "missing" in classes else len(classes)


def _run_shares(vessel, compact: CompactResult, noise_seeds: range) -> tuple[dict, dict, bool]:
    """``({(classifier, reading key): shares}, member counts, the campaign reading == the stored classes)``.

    The counts: front ``members``, those ``missing_a_waypoint`` as the campaign reads them
    (the paper's classifier), and of those, how many ``reach_it_within_2T`` (without noise).
    """
    members = compact.front_of("final-population")
    shares, same, paper_classes = {}, True, {}
    for reading in READINGS:
        if not reading.applies_to(compact.vessel):
            continue
        ship = vessel.with_navigation(**MSS_2024_NAVIGATION[compact.vessel]) if reading.mss_2024 else vessel
        pooled = {c: [] for c in CLASSIFIERS}
        for seed in (noise_seeds if reading.noise else [None]):
            got = member_classes(ship, members, compact.settings, CLASSIFIERS, noise_seed=seed,
                                 t_final=reading.horizon * vessel.t_final)
            for c in CLASSIFIERS:
                pooled[c] += got[c]
        for c in CLASSIFIERS:
            shares[(c, reading.key)] = subpath_shares(pooled[c])
            if reading.key == "campaign":
                same = same and tuple(map(tuple, pooled[c])) == compact.classes_of("final-population", c)
        paper_classes[reading.key] = pooled["paper"]
    short = [k for k, c in enumerate(paper_classes["campaign"]) if "missing" in c]
    reach = [k for k in short
             if _first_missing(paper_classes["2T"][k]) > _first_missing(paper_classes["campaign"][k])]
    return shares, {"members": len(members), "missing_a_waypoint": len(short), "reach_it_within_2T": len(reach)}, same


def _pct(value) -> str:
    return "–" if value is None else f"{value:.1f}%"


def _table(rows: list[dict], classifier: str) -> list[str]:
    head = ["AV", "approach", "class", "paper", *(r.title for r in READINGS)]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(" --- " for _ in head) + "|"]
    for r in rows:
        cells = " | ".join(_pct(r[f"{classifier}_{k.key}_pct"]) for k in READINGS)
        lines.append(f"| {r['vessel']} | {r['approach']} | {r['class']} | {r['paper_pct']:.2f}% | {cells} |")
    return lines


def _write(rows: list[dict], args, out: Path, seconds: float) -> None:
    with open(out / "rq3_simulation.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    fronts = {(r["vessel"], r["approach"]): r for r in rows}
    lines = [
        "# RQ3 under other simulations of the same plans",
        "",
        f"Written by `python experiments/scripts/rq3_simulation.py --campaign {args.campaign} --runs {args.runs} "
        f"--noise-seeds {args.noise_seeds} --vessels {args.vessels} --out {args.out}` ({seconds:.0f} s). PlatEMO's "
        f"fronts of runs 0..{args.runs - 1} of each WPgen approach of `{args.campaign}` (searched without noise, "
        "over the script's T_final, on today's MSS), their members simulated again and classified: as the "
        f"campaign did; with the MSS scripts' random disturbances on (noise seeds 0..{args.noise_seeds - 1}); over "
        "twice the script's T_final (as the authors' Mariner wrapper runs); both; and, for the NPS AUV, with the "
        "pitch and yaw autopilot poles that MSS's SIMnpsauv.m set from 2024-06-05 to 2025-10-06 (ζ = 1.0, "
        "ωn = 1.2 rad/s pitch, 0.8 rad/s yaw; today 0.8 and 0.6, 1.0). A cell is the mean share of the sub-paths "
        "over the runs (%). T_final: Mariner 3000 s, Remus 100 1400 s, NPS AUV 1500 s.",
        "",
        "## Under the paper's classifier",
        "",
        *_table(rows, "paper"),
        "",
        "## Under the authors' classifier (authors-code profile)",
        "",
        *_table(rows, "authors-code"),
        "",
        "## The fronts",
        "",
        "| AV | approach | runs | members | of them missing a waypoint | of those, reaching it within 2 × T_final "
        "| \"as the campaign\" = the stored classes |",
        "| --- | --- | --- | --- | --- | --- | --- |",
        *(f"| {v} | {a} | {r['runs']} | {r['members']} | {r['missing_a_waypoint']} | {r['reach_it_within_2T']} | "
          f"{r['campaign_equals_stored']} |" for (v, a), r in fronts.items()),
        "",
        "Missing a waypoint: a member with a missing sub-path under the paper's classifier, as the campaign reads it. "
        "Reaching it within 2 × T_final: the same member without noise over twice the time gets further (its first "
        "missing sub-path comes later); the others do not reach it within 2 × T_final either, so more time does "
        "not help them.",
        "",
        "The noise is the vessel's `simulate(noise_seed=...)`: the MSS scripts' draws, scaled as the scripts "
        "scale them (see each vessel's module). A member that diverges in a reading counts as missing on every leg.",
    ]
    (out / "rq3_simulation.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--campaign", default="docs/campaign/full", help="the committed campaign to read")
    parser.add_argument("--runs", type=int, default=30, help="runs 0 .. runs-1 of each vessel and approach")
    parser.add_argument("--noise-seeds", type=int, default=2, help="noise seeds 0 .. S-1 per run")
    parser.add_argument("--vessels", default="mariner,remus100,npsauv")
    parser.add_argument("--out", default="docs/campaign")
    args = parser.parse_args(argv)
    if args.runs < 1 or args.noise_seeds < 1:
        parser.error("--runs and --noise-seeds must be at least 1")
    campaign, names = Path(args.campaign), args.vessels.split(",")
    spec = CampaignSpec(vessels=tuple(names), approaches=APPROACHES, runs=args.runs, budget=10_000)
    missing = [t.relpath for t in spec.tasks() if not (campaign / t.relpath).exists()]
    if missing:
        parser.error(f"{campaign} has no result file for {len(missing)} tasks, e.g. {missing[0]}")
    rows, started = [], time.perf_counter()
    for name in names:
        vessel = profiles.get("paper").vessel_for(vessels.get(name))
        for approach in APPROACHES:
            per_run, counts, same = [], dict.fromkeys(COUNTS, 0), True
            for task in (t for t in spec.tasks() if t.vessel == name and t.approach == approach):
                shares, n, ok = _run_shares(vessel, CompactResult.load(campaign / task.relpath),
                                            range(args.noise_seeds))
                per_run.append(shares)
                counts, same = {k: counts[k] + n[k] for k in COUNTS}, same and ok
            means = {key: mean_shares([s[key] for s in per_run]).as_tuple() for key in per_run[0]}
            for k, cls in enumerate(LEG_CLASSES):
                cells = {f"{c}_{r.key}_pct": means[(c, r.key)][k] if (c, r.key) in means else None
                         for c in CLASSIFIERS for r in READINGS}
                rows.append({"vessel": name, "approach": approach, "class": cls,
                             "paper_pct": paper.RQ3_SUBPATHS[(name, approach, cls)], **cells,
                             "runs": len(per_run), **counts, "noise_seeds": args.noise_seeds,
                             "campaign_equals_stored": "yes" if same else "no"})
            print(f"{name} {approach}: {counts['members']} members [{time.perf_counter() - started:.0f} s]", flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    _write(rows, args, out, time.perf_counter() - started)
    return 0


if __name__ == "__main__":
    sys.exit(main())
