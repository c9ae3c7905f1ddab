"""experiments/scripts/span_floor.py: RQ1/RQ2 recomputed from the stored fronts under other span floors."""

from __future__ import annotations

import csv
import importlib.util
from pathlib import Path

import pytest

from wpgen_experiments.campaign import CampaignSpec, run_campaign

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "span_floor.py"


def _script():
    spec = importlib.util.spec_from_file_location("span_floor", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_verdicts_are_recomputed_for_each_floor_and_the_own_floor_reproduces(tmp_path):
    spec = CampaignSpec(vessels=("remus100",), approaches=("comb", "random"), runs=2, budget=20,
                        profiles=("authors-code",))
    assert run_campaign(spec, tmp_path / "c").complete
    assert _script().main(["--campaign", str(tmp_path / "c"), "--profile", "authors-code", "--vessels", "remus100",
                           "--floors", "0.1,1", "--out", str(tmp_path / "out")]) == 0
    page = (tmp_path / "out" / "span_floor.md").read_text()
    assert "| remus100 | random vs comb |" in page and "floor 0.1 m" in page and "floor 1 m" in page
    own = page.split("At the runs' own floor ")[1].split(" members")[0]
    done, of = (int(n) for n in own.split(" of "))
    assert done == of > 0                                     # the same machine: every member reproduced
    # the largest fit_unstable at the own floor is the stored fronts' largest
    from wpgen_experiments.results import load_campaign

    data = load_campaign(tmp_path / "c")
    stored = max(c.unstable for r in data.runs for c in r.front_of("saved-parents") if not c.diverged)
    assert f"remus100, floor 1 m: {stored:,.1f}" in page
    rows = list(csv.DictReader(open(tmp_path / "out" / "span_floor.csv")))
    assert {r["floor_m"] for r in rows} == {"0.1", "1.0"} and all(r["verdict"] for r in rows)


def test_a_floor_that_is_not_a_positive_length_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit):
        _script().main(["--campaign", str(tmp_path), "--floors", "0,1"])
    assert "--floors must be positive numbers of metres" in capsys.readouterr().err
