"""The compact result form: small, complete for the report, resumable, both profiles' RQ3 from one campaign."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from pytest_wpgen import profiles, run_search, vessels
from wpgen_experiments.campaign import CampaignSpec, execute_task, finished_result, load_manifest, run_campaign
from wpgen_experiments.compact import COMPACT_FORMAT, CompactResult, compact_result, member_classes
from wpgen_experiments.report import write_report
from pytest_wpgen.engine.classify import classify_trajectory

SPEC = dict(vessels=("remus100",), approaches=("comb", "random"), budget=30)


@pytest.fixture(scope="module")
def searched():
    res = run_search("remus100", strategy="comb", budget=40, seed=5, classify_cases=False)
    return res, compact_result(res)


def test_a_compact_result_keeps_both_fronts_and_round_trips(searched):
    res, compact = searched
    assert [c.waypoints for c in compact.front_of("archive")] == [c.waypoints for c in res.archive_front]
    assert [c.waypoints for c in compact.front_of("final-population")] == [c.waypoints for c in res.final_front]
    assert [res.cases[i].objectives for i in compact.member_index] == [c.objectives for c in compact.members]
    again = CompactResult.from_dict(json.loads(json.dumps(compact.to_dict())))
    for a, b in zip(again.members, compact.members):      # switch times and positions are left out
        assert (a.dist, a.unstable, a.leg_counts, a.leg_classes, a.diverged) == \
            (b.dist, b.unstable, b.leg_counts, b.leg_classes, b.diverged)
        np.testing.assert_allclose(a.waypoints.array, b.waypoints.array, rtol=1e-9)
    assert again.classes == compact.classes and again.history == compact.history
    assert len(json.dumps(compact.to_dict())) < len(json.dumps(res.to_dict())) / 2


def test_a_compact_result_keeps_the_saved_parents_front_and_the_extremes(searched):
    res, compact = searched
    saved = [c.waypoints for c in compact.front_of("saved-parents")]
    assert saved == [res.cases[i].waypoints for i in res.front_indices_of("saved-parents")] and saved
    alive = [c for c in res.cases if not c.diverged]
    assert compact.extremes["all"] == (max(c.dist for c in alive), max(c.unstable for c in alive))
    parents = [res.cases[i] for i in res.saved_parents if not res.cases[i].diverged]
    assert compact.extremes["saved-parents"] == (max(c.dist for c in parents), max(c.unstable for c in parents))
    again = CompactResult.from_dict(json.loads(json.dumps(compact.to_dict())))
    assert again.saved_parents_front == compact.saved_parents_front and again.extremes == compact.extremes
    older = {k: v for k, v in compact.to_dict().items() if k not in ("saved_parents_front", "extremes")}
    with pytest.raises(ValueError, match="made before the saved parent populations' front was kept"):
        CompactResult.from_dict(older).front_of("saved-parents")


def test_a_compact_file_keeps_every_bit_of_the_waypoints(searched, tmp_path):
    # a plan grazing a switching circle near T_final flips on the 11th digit (NPS AUV, campaign run 24)
    res, compact = searched
    compact.save(tmp_path / "r.json")
    again = CompactResult.load(tmp_path / "r.json")
    for i, member in zip(again.member_index, again.members):
        assert np.array_equal(member.waypoints.array, res.cases[i].waypoints.array)


def test_the_members_are_classified_under_every_profile_by_re_simulation(searched):
    res, compact = searched
    remus = profiles.get("paper").vessel_for(vessels.get("remus100"))
    assert set(compact.classes) == {"paper", "authors-code", "authors-objectives", "run"}
    for k, case in enumerate(compact.members):
        traj = remus.simulate(case.waypoints, stop_at_last_waypoint=False)
        for name in profiles.names():
            settings = profiles.get(name).classifier_for("remus100")
            assert compact.classes[name][k] == classify_trajectory(traj, settings, remus.r_switch)
        assert case.leg_classes == compact.classes["run"][k] == compact.classes["paper"][k]


def test_members_classified_with_the_mss_noise_on_are_those_simulate_gives_with_that_seed(searched):
    _, compact = searched
    remus = profiles.get("paper").vessel_for(vessels.get("remus100"))
    members = compact.members[:4]
    noisy = member_classes(remus, members, compact.settings, ["paper"], noise_seed=11)
    quiet = member_classes(remus, members, compact.settings, ["paper"])
    settings = profiles.get("paper").classifier_for("remus100")
    for k, case in enumerate(members):
        traj = remus.simulate(case.waypoints, stop_at_last_waypoint=False, noise_seed=11)
        assert noisy["paper"][k] == classify_trajectory(traj, settings, remus.r_switch)
        assert quiet["paper"][k] == compact.classes["paper"][k]
    assert noisy["paper"] != quiet["paper"]                  # the noise is felt: a class changes


def test_members_classified_over_another_simulated_time_are_those_simulate_gives_over_it(searched):
    _, compact = searched
    remus = profiles.get("paper").vessel_for(vessels.get("remus100"))
    members = compact.members[:3]
    short = member_classes(remus, members, compact.settings, ["paper"], t_final=400.0)
    settings = profiles.get("paper").classifier_for("remus100")
    for k, case in enumerate(members):
        traj = remus.simulate(case.waypoints, stop_at_last_waypoint=False, t_final=400.0)
        assert short["paper"][k] == classify_trajectory(traj, settings, remus.r_switch)
        assert short["paper"][k][-1] == "missing" != compact.classes["paper"][k][-1]


def test_the_history_has_one_row_per_generation_and_a_hypervolume_that_never_drops(searched):
    res, compact = searched
    h = compact.history
    assert h["evaluations"] == list(range(10, 41, 10))
    assert all(b >= a for a, b in zip(h["hv"], h["hv"][1:]))
    assert h["front_size"][-1] == len(res.archive_front)
    assert compact.history_frame["reference"] == [1.0, 0.0]


# ---- campaigns -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def compact_campaign(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("compact") / "c"
    outcome = run_campaign(CampaignSpec(runs=2, **SPEC), folder)
    assert outcome.complete and len(outcome.ran) == 4
    return folder


def test_a_campaign_writes_compact_files_with_the_profile_in_each_and_in_the_manifest(compact_campaign):
    manifest = load_manifest(compact_campaign)
    assert manifest["spec"]["profiles"] == ["paper"] and manifest["spec"]["result_form"] == "compact"
    assert manifest["profiles"]["paper"] == profiles.get("paper").to_dict()
    for task in CampaignSpec(runs=2, **SPEC).tasks():
        data = json.loads((compact_campaign / task.relpath).read_text())
        assert data["format"] == COMPACT_FORMAT and data["settings"]["profile"]["name"] == "paper"
        assert data["n_evaluations"] == 30 and data["settings"]["classified"].startswith("front members only")


def test_a_compact_campaign_resumes_from_a_copy_of_its_files(compact_campaign, tmp_path):
    clone = tmp_path / "clone"                            # as a checkout of the committed folder
    shutil.copytree(compact_campaign, clone)
    ran = []
    outcome = run_campaign(CampaignSpec(runs=3, **SPEC), clone, execute=lambda t: ran.append(t.key) or execute_task(t))
    assert ran == ["paper/remus100/comb/run-002", "paper/remus100/random/run-002"]
    assert len(outcome.skipped) == 4


def test_a_file_of_another_profile_is_not_taken_for_the_task(compact_campaign, tmp_path):
    task = CampaignSpec(runs=1, **SPEC).tasks()[0]
    data = json.loads((compact_campaign / task.relpath).read_text())
    data["settings"]["profile"]["name"] = "authors-code"
    path = tmp_path / "x.json"
    path.write_text(json.dumps(data))
    ok, why = finished_result(task, path)
    assert not ok and "profile 'authors-code' (expected 'paper')" in why


def test_the_report_builds_from_compact_files_with_both_profiles_rq3_and_both_fronts(compact_campaign, tmp_path):
    summary = write_report(compact_campaign, tmp_path / "r", plots=False)
    names = {p.relative_to(summary.out).as_posix() for p in summary.written}
    for table in ("paper_rq1_rq2", "paper_rq3_subpaths", "paper_rq3_unique_paths", "rq1_rq2", "hypervolume",
                  "rq1_rq2_archive", "hypervolume_archive", "rq3_subpaths__authors-code"):
        assert f"tables/{table}.md" in names and f"tables/{table}.csv" in names
    side = (summary.out / "tables" / "paper_rq3_subpaths.md").read_text()
    assert "| ours: paper | ours: paper, archive | ours: authors-code classifier |" in side
    assert "| Remus100 | WPgen_comb | Stable | 68.98% |" not in side          # comb is not the first row
    page = (summary.out / "report.md").read_text()
    assert "runs under **paper**" in page and "final-population" in page
    csv = (summary.out / "tables" / "paper_rq1_rq2.csv").read_text().splitlines()
    assert csv[0].startswith("vessel,a,b,paper_best,paper_strength")


def test_two_profiles_in_one_campaign_share_seeds_and_both_appear_side_by_side(tmp_path):
    spec = CampaignSpec(vessels=("remus100",), approaches=("comb",), runs=2, budget=20,
                        profiles=("paper", "authors-code"))
    assert run_campaign(spec, tmp_path / "c").complete
    seeds = {t.profile: [] for t in spec.tasks()}
    for t in spec.tasks():
        seeds[t.profile].append(t.seed)
    assert seeds["paper"] == seeds["authors-code"]
    summary = write_report(tmp_path / "c", tmp_path / "r", plots=False)
    side = (summary.out / "tables" / "paper_rq1_rq2.md").read_text()
    assert "| ours: paper | ours: authors-code |" in side
    with pytest.raises(ValueError, match="no usable runs under the profile"):
        write_report(tmp_path / "c", tmp_path / "r2", plots=False, profile="nope")
    other = write_report(tmp_path / "c", tmp_path / "r3", plots=False, profile="authors-code")
    assert "Primary reading: the runs under **authors-code**" in (other.out / "report.md").read_text()


def test_the_runs_of_a_second_profile_get_their_own_hv_rq1_rq2_and_rq3_tables(tmp_path):
    spec = CampaignSpec(vessels=("remus100",), approaches=("comb", "random"), runs=2, budget=20,
                        profiles=("paper", "authors-code"))
    assert run_campaign(spec, tmp_path / "c").complete
    summary = write_report(tmp_path / "c", tmp_path / "r")
    page = (summary.out / "report.md").read_text()
    assert "## The runs under the authors-code profile (saved-parents front)" in page
    # their hypervolume: divided by the largest saved values, not PlatEMO's min-max x 1.1
    assert "the authors' calculateHV.m: each point divided by the largest fit_distWPs D" in page
    for table in ("hypervolume", "rq1_rq2", "rq3_subpaths", "rq3_unique_paths", "runs"):
        assert (summary.out / "tables" / f"authors-code_runs__{table}.csv").is_file()
    own = (summary.out / "tables" / "authors-code_runs__rq1_rq2.md").read_text()
    assert "runs under the authors-code profile" in own and "| Remus100 | RS | WPgen_comb |" in own
    assert (summary.out / "plots" / "hv_boxplots_authors-code.png").stat().st_size > 0
    assert "![hv_boxplots_authors-code](plots/hv_boxplots_authors-code.png)" in page
    # RQ3 side by side: the authors' classifier on the paper runs and the authors-code runs, apart
    side = (summary.out / "tables" / "paper_rq3_subpaths.md").read_text()
    assert "| ours: paper, archive | ours: authors-code classifier | ours: authors-code |" in side


def test_the_usable_runs_are_counted_per_profile_when_a_campaign_has_two(tmp_path):
    # a campaign resumed with a second profile: 2 runs under paper, 1 so far under authors-code
    base = dict(vessels=("remus100",), approaches=("comb", "random"), budget=20)
    assert run_campaign(CampaignSpec(runs=2, **base), tmp_path / "c").complete
    assert run_campaign(CampaignSpec(runs=1, profiles=("paper", "authors-code"), **base), tmp_path / "c").complete
    page = (write_report(tmp_path / "c", tmp_path / "r", plots=False).out / "report.md").read_text()
    assert "| AV | Profile | WPgen_comb | RS |" in page
    assert "| Remus100 | paper | 2 | 2 |" in page
    assert "| Remus100 | authors-code | 1 | 1 |" in page
    # and the searching is counted per profile too
    assert "- compute of the paper runs: " in page and " searching over 4 runs (" in page
    assert "- compute of the authors-code runs: " in page and " searching over 2 runs (" in page


def test_a_report_elsewhere_does_not_read_the_folders_own_report(compact_campaign, tmp_path):
    folder = tmp_path / "c"
    shutil.copytree(compact_campaign, folder)
    write_report(folder, plots=False)                             # into folder/report
    again = write_report(folder, tmp_path / "elsewhere", plots=False)
    assert again.skipped == ()


SMOKE = Path(__file__).resolve().parents[2] / "docs" / "campaign" / "smoke"   # the committed campaign


@pytest.fixture(scope="module")
def smoke_tables(tmp_path_factory):
    """The tables folder of a report on the committed smoke campaign."""
    return write_report(SMOKE, tmp_path_factory.mktemp("smoke") / "r", plots=False).out / "tables"


def test_a_missing_share_above_the_papers_says_how_many_members_ran_until_t_final(smoke_tables):
    # the committed smoke campaign: the NPS AUV's fronts miss waypoints (MSS's T_final = 1500 s)
    rows = [line for line in (smoke_tables / "paper_rq3_subpaths.csv").read_text().splitlines()
            if line.startswith("npsauv,seed,missing")]
    assert len(rows) == 1
    # counted here from the files: members of the final-population fronts with a missing leg,
    # and of those the ones whose samples span T_final
    missing = until_t_final = 0
    for file in sorted((SMOKE / "runs" / "paper" / "npsauv" / "seed").glob("run-*.json")):
        data = json.loads(file.read_text())
        h, t_final = data["settings"]["vessel_h"], data["settings"]["vessel_t_final"]
        for k in data["final_front"]:
            if "M" in data["classes"]["paper"][k]:
                missing += 1
                until_t_final += sum(data["members"][k]["leg_counts"]) * h >= t_final
    assert missing > 0
    assert (f"ours: paper: {until_t_final} of the {missing} front members that miss a waypoint ran until "
            f"T_final = 1500 s without reaching it") in rows[0]


def test_a_verdict_that_disagrees_says_how_many_runs_are_in_the_upper_cluster_of_fit_unstable(smoke_tables):
    # the committed smoke campaign: some Remus 100 fronts reach the all-legs-on-leg-1 plan, some not
    row = next(line for line in (smoke_tables / "paper_rq1_rq2.csv").read_text().splitlines()
               if line.startswith("remus100,random,seed"))
    # counted here from the files: each run's largest fit_unstable on its final-population front;
    # sorted, they split at the widest gap, which is more than a quarter of the largest
    largest = {}
    for file in sorted((SMOKE / "runs" / "paper" / "remus100").glob("*/run-*.json")):
        data = json.loads(file.read_text())
        largest.setdefault(data["strategy"], []).append(max(data["members"][k]["unstable"]
                                                            for k in data["final_front"]))
    values = sorted(u for v in largest.values() for u in v)
    widest = max(range(len(values) - 1), key=lambda i: values[i + 1] - values[i])
    assert values[widest + 1] - values[widest] > 0.25 * values[-1]
    edge = values[widest + 1]
    in_it = {a: sum(u >= edge for u in v) for a, v in largest.items()}
    assert in_it["random"] != in_it["seed"]
    assert edge == values[-1]                          # one plan: every sample on leg 1
    assert (f"fronts in the upper cluster of fit_unstable ({edge:.2f}): "
            f"RS {in_it['random']} of 2, WPgen_seed {in_it['seed']} of 2") in row


def test_a_unique_share_below_the_papers_says_when_the_fronts_cannot_hold_it(smoke_tables):
    # the committed smoke campaign: PlatEMO's fronts hold at most 10 members, 10 of the NPS AUV's 74 types
    row = next(line for line in (smoke_tables / "paper_rq3_unique_paths.csv").read_text().splitlines()
               if line.startswith("npsauv,comb"))
    sizes = [len(json.loads(f.read_text())["final_front"])
             for f in sorted((SMOKE / "runs" / "paper" / "npsauv" / "comb").glob("run-*.json"))]
    most = 100.0 * np.mean(sizes) / (2 ** 6 + 2 * 5)                 # the paper's 74 types for N = 7
    assert most < 70.62                                                 # the paper's share for comb
    assert (f"ours: paper: its fronts hold {np.mean(sizes):.1f} members on average, so at most {most:.1f}%"
            in row)
