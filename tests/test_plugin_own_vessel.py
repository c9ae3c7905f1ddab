"""A team's own vessel through the pytest plugin: searched, checked, recorded, replayed and gated
exactly like the MSS vessels (pytester; the vessel is the worked example's boat, registered in the
test project's ``conftest.py`` as ``example_tests/own_vessel`` does)."""

from __future__ import annotations

import json
import math

import pytest
from rerun.chunk import RrdReader

CONFTEST = """
    import pytest
    from nomoto import NomotoNavigation, NomotoShip

    from pytest_wpgen import vessels

    vessels.register("nomoto", NomotoShip)
"""

FAILING = """
    import pytest_wpgen as wpgen

    @wpgen.search(vessel="nomoto", budget=20, seed=1)
    def test_boat_stays_close_to_the_plan(case):
        assert case.dist < 5.0, case.describe()
"""

UNSTABLE_LEGS_FAIL = """
    import pytest_wpgen as wpgen
    from pytest_wpgen.oracles import no_sustained_oscillation

    @wpgen.search(vessel="nomoto", budget=60, seed=3, cases="all")
    def test_heading_settles(case):
        no_sustained_oscillation(case).check()
"""


def _run(pytester, *args):
    return pytester.runpytest("-p", "no:cacheprovider", *args)


def test_a_user_vessel_is_searched_checked_recorded_and_replayed(pytester):
    pytester.makeconftest(CONFTEST)
    pytester.makepyfile(FAILING)
    result = _run(pytester)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*vessel nomoto, strategy comb, budget 20, seed 1*",
                                 "*nomoto: minimal failing change of search case #*", "*waypoints = Waypoints(*"])

    recordings = sorted((pytester.path / ".wpgen" / "recordings").glob("*__wp*.rrd"))
    assert recordings
    schema = str(RrdReader(str(recordings[0])).store().schema())
    for entity in ("/world/plan", "/world/waypoints", "/world/path/leg_1", "/attitude/yaw", "/tracking/cross_track"):
        assert entity in schema

    stored = list((pytester.path / ".wpgen" / "examples").glob("*/*.json"))
    assert stored and len({path.parent for path in stored}) == 1
    data = json.loads(stored[0].read_text())
    assert data["configuration"]["vessel"] == "nomoto"
    assert "NomotoNavigation(" in data["configuration"]["navigation"]

    again = _run(pytester, "--wpgen-show-statistics")
    again.assert_outcomes(failed=1)
    again.stdout.fnmatch_lines(["*20 evaluations (nomoto, comb, seed 1)*", "*replayed*"])
    assert "0 replayed" not in again.stdout.str()


@pytest.mark.parametrize("navigation", ['{"nomoto": {"lookahead": 80.0}}', "NomotoNavigation(lookahead=80.0)"])
def test_navigation_overrides_reach_a_user_vessel(pytester, navigation):
    pytester.makeconftest(CONFTEST + f"""
    @pytest.fixture
    def wpgen_navigation():
        return {navigation}
    """)
    pytester.makepyfile("""
        import pytest_wpgen as wpgen

        @wpgen.search(vessel="nomoto", budget=10, seed=0, max_cases=1)
        def test_navigation_under_test(case):
            assert case.vessel.navigation.lookahead == 80.0
            assert case.trajectory.vessel == "nomoto"
    """)
    _run(pytester).assert_outcomes(passed=1)


def test_statistics_are_the_same_with_worker_processes(pytester):
    pytester.makeconftest(CONFTEST)
    pytester.makepyfile(UNSTABLE_LEGS_FAIL)
    serial = _run(pytester, "--wpgen-db=none", "--wpgen-record=none", "--wpgen-save=serial")
    processes = _run(pytester, "--wpgen-db=none", "--wpgen-record=none", "--wpgen-workers=2", "--wpgen-save=procs")
    assert serial.ret == processes.ret
    stats = pytester.path / ".wpgen" / "stats"
    one, two = (json.loads((stats / f"{name}.json").read_text()) for name in ("serial", "procs"))
    def without_wall_time(tests):
        return {test: {k: v for k, v in row.items() if k != "wall_time"} for test, row in tests.items()}

    assert without_wall_time(one["tests"]) == without_wall_time(two["tests"])


def test_the_ci_gate_compares_a_user_vessel_between_navigations(pytester):
    pytester.makeconftest(CONFTEST)
    pytester.makepyfile(UNSTABLE_LEGS_FAIL)
    _run(pytester, "--wpgen-db=none", "--wpgen-record=none", "--wpgen-save=main")
    # a navigation change that makes the boat oscillate more: a lightly damped heading loop
    pytester.makeconftest(CONFTEST + """
    @pytest.fixture
    def wpgen_navigation():
        return {"nomoto": {"zeta": 0.3}}
    """)
    result = _run(pytester, "--wpgen-db=none", "--wpgen-record=none", "--wpgen-compare=main",
                  "--wpgen-compare-fail=failures:0")
    result.stdout.fnmatch_lines(["*wpgen comparison with 'main'*", "*GATE FAILED*failures*",
                                 "*navigation got worse than 'main'*"])
    assert result.ret == pytest.ExitCode.TESTS_FAILED


def test_the_marker_takes_a_vessel_instance_registered_or_not(pytester):
    pytester.makepyfile(boats="""
        from dataclasses import dataclass
        from nomoto import NomotoShip

        @dataclass(frozen=True)
        class UnregisteredBoat(NomotoShip):
            name = "unregistered-boat"
    """)
    pytester.makepyfile("""
        import pytest_wpgen as wpgen
        from boats import UnregisteredBoat
        from nomoto import NomotoNavigation

        BOAT = UnregisteredBoat(navigation=NomotoNavigation(lookahead=60.0))

        @wpgen.search(vessel=BOAT, budget=20, seed=0)
        def test_searched_as_given(case):
            assert case.vessel == BOAT and case.trajectory.vessel == "unregistered-boat"
    """)
    result = _run(pytester, "--wpgen-show-statistics", "--wpgen-workers=2", "--wpgen-save=boat")
    result.assert_outcomes(passed=1)
    result.stdout.fnmatch_lines(["*20 evaluations (unregistered-boat, comb, seed 0)*"])
    stats = json.loads((pytester.path / ".wpgen" / "stats" / "boat.json").read_text())
    (row,) = stats["tests"].values()
    assert row["vessel"] == "unregistered-boat" and math.isfinite(row["hypervolume"]) and row["hypervolume"] > 0


@pytest.mark.parametrize("argument, message", [
    ("42", "@wpgen.search: vessel must be a registered vessel name or a vessel instance; got 42"),
    ("'titanic'", "@wpgen.search: unknown vessel 'titanic'; known vessels: mariner, remus100, npsauv"),
    ("Cramped()", "@wpgen.search: vessel 'cramped' (Cramped): its plan is closer than its own min_wp_distance"),
])
def test_a_bad_vessel_in_the_marker_is_a_collection_error(pytester, argument, message):
    pytester.makepyfile(f"""
        from dataclasses import dataclass
        import pytest_wpgen as wpgen
        from pytest_wpgen import Waypoints
        from nomoto import NomotoShip

        @dataclass(frozen=True)
        class Cramped(NomotoShip):
            name = "cramped"
            default_waypoints = Waypoints([[0.0, 0.0], [100.0, 0.0], [105.0, 0.0], [200.0, 0.0]])

        @wpgen.search(vessel={argument})
        def test_x(case):
            pass
    """)
    result = _run(pytester)
    assert result.ret == pytest.ExitCode.INTERRUPTED
    result.stdout.fnmatch_lines([f"*{message}*"])


def test_a_vessel_registered_in_a_sub_folder_conftest_gets_a_fixture(pytester, monkeypatch):
    from pytest_wpgen import vessels
    from pytest_wpgen.vessels.registry import VesselRegistry

    monkeypatch.setattr(vessels, "_REGISTRY", VesselRegistry(
        [("mariner", "pytest_wpgen.vessels.mariner:Mariner")], group=None))      # this test's own registry
    pytester.mkpydir("harbour")
    (pytester.path / "harbour" / "conftest.py").write_text(
        "from nomoto import NomotoShip\n"
        "from pytest_wpgen import vessels\n"
        "class HarbourBoat(NomotoShip):\n"
        "    name = 'harbour_boat'\n"
        "vessels.register('harbour_boat', HarbourBoat)\n")
    (pytester.path / "harbour" / "test_fixture.py").write_text(
        "def test_the_fixture_is_the_registered_vessel(harbour_boat, mariner):\n"
        "    assert harbour_boat.name == 'harbour_boat' and harbour_boat.simulate().reached_all\n"
        "    assert mariner.name == 'mariner'\n")
    _run(pytester).assert_outcomes(passed=1)
