"""Bring your own vessel: ``SimulatedVessel``, ``Trajectory.from_samples``, the registry, and a bad vessel's errors.

The vessel is the worked example's survey boat (``example_tests/own_vessel/nomoto.py``,
registered as ``"nomoto"`` in ``tests/conftest.py``); ``tests/user_vessels.py`` holds
variants of it that break the contract in one way each.
"""

from __future__ import annotations

import math
import os
import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from nomoto import NomotoNavigation, NomotoShip

from pytest_wpgen import Waypoints, run_search, vessels
from pytest_wpgen.engine import approaches
from pytest_wpgen.engine.evaluate import EvaluationTask, evaluate_case
from pytest_wpgen.engine import SearchSpace
from pytest_wpgen.vessels import SimulatedVessel, Trajectory, VesselContractError, VesselRegistryError
from pytest_wpgen.vessels.registry import VesselRegistry

from . import user_vessels
from .conftest import OWN_VESSEL_DIR

PLAN = Waypoints([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]])


def samples(k=5, h=0.5):
    """A straight run north along the first leg of PLAN, k samples h s apart."""
    t = np.arange(k) * h
    position = np.column_stack([2.0 * t, np.full(k, 3.0), np.zeros(k)])
    return t, position, np.zeros((k, 3)), np.zeros(k, dtype=int)


# ---- Trajectory.from_samples -----------------------------------------------------------------
def test_from_samples_fills_what_was_not_given():
    t, position, attitude, leg = samples()
    traj = Trajectory.from_samples("boat", PLAN, 0.5, t, position, attitude, leg)
    assert traj.vessel == "boat" and traj.waypoints == PLAN and traj.h == 0.5
    np.testing.assert_array_equal(traj.cross_track, np.full(5, 3.0))      # 3 m east of a northbound leg
    np.testing.assert_array_equal(traj.velocity, np.zeros((5, 6)))
    np.testing.assert_array_equal(traj.vertical_track, np.zeros(5))
    assert traj.switch_times == () and not traj.reached_all and not traj.diverged
    for array in (traj.t, traj.position, traj.leg, traj.cross_track):
        assert not array.flags.writeable


def test_from_samples_switches_and_reached_all_follow_from_the_legs():
    t = np.arange(6) * 1.0
    position = np.array([[0, 0, 0], [40, 0, 0], [95, 0, 0], [100, 20, 0], [97, 95, 0], [100, 100, 0]], float)
    leg = [0, 0, 1, 1, -1, -1]
    traj = Trajectory.from_samples("boat", PLAN, 1.0, t, position, np.zeros((6, 3)), leg)
    assert traj.switch_times == (2.0, 4.0) and traj.reached_all
    np.testing.assert_array_equal(traj.leg_counts(), [2, 2])
    # the second leg heads east: y_e is the distance south of it; after the end, along the last leg's line
    np.testing.assert_allclose(traj.cross_track[2:], [5.0, 0.0, 3.0, 0.0], atol=1e-12)


def test_from_samples_counts_two_waypoints_passed_in_one_sample_as_two_switches():
    t, position, attitude, _ = samples(k=3)
    traj = Trajectory.from_samples("boat", PLAN, 0.5, t, position, attitude, [0, 0, -1])
    assert traj.switch_times == (1.0, 1.0) and traj.reached_all


def test_from_samples_vertical_track_of_a_3d_plan_matches_the_mss_auv_guidance():
    plan = Waypoints([[0.0, 0.0, 0.0], [100.0, 0.0, 100.0]])       # a 45 degree dive
    position = np.array([[50.0, 0.0, 50.0], [50.0, 0.0, 60.0]])
    traj = Trajectory.from_samples("auv", plan, 1.0, [0.0, 1.0], position, np.zeros((2, 3)), [0, 0])
    np.testing.assert_allclose(traj.vertical_track, [0.0, 10.0 * math.cos(math.pi / 4)], atol=1e-12)


def test_from_samples_accepts_a_2d_position_for_a_surface_plan():
    t, position, attitude, leg = samples()
    traj = Trajectory.from_samples("boat", PLAN, 0.5, t, position[:, :2], attitude, leg)
    np.testing.assert_array_equal(traj.position, position)


@pytest.mark.parametrize("change, message", [
    (dict(position=np.zeros((4, 3))), r"position .* must have shape \(K, 3\) = \(5, 3\) .*got \(4, 3\)"),
    (dict(attitude=np.zeros((5, 2))), r"attitude .* must have shape \(K, 3\) = \(5, 3\).*got \(5, 2\)"),
    (dict(leg=np.zeros(6, dtype=int)), r"leg must have shape \(K,\) = \(5,\)"),
    (dict(velocity=np.zeros((5, 3))), r"velocity .* must have shape \(K, 6\)"),
    (dict(cross_track=np.zeros(4)), r"cross_track \(m\) must have shape \(K,\) = \(5,\)"),
    (dict(signals={"rudder": np.zeros(3)}), r"signal 'rudder' must have shape"),
    (dict(t=np.array([0.0, 0.5, 1.0, 1.6, 2.0])), r"samples must be h = 0.5 s apart.*t\[3\] - t\[2\]"),
    (dict(h=0.0), r"h must be the sample time, a positive number of seconds; got 0.0"),
    (dict(leg=np.array([0, 0, 2, 2, 2])), r"leg\[2\] = 2 is not a leg of a plan with 3 waypoints"),
    (dict(leg=np.array([0, 1, 0, 1, -1])), r"the active leg goes back from 1 to 0 at t = 1.0 s"),
    (dict(leg=np.array([0, -1, 1, 1, 1])), r"goes back from -1 to 1"),
    (dict(leg=np.array([0, 0.5, 1, 1, 1])), r"leg must hold integer leg indices"),
    (dict(attitude=np.column_stack([np.zeros(5), np.full(5, 20.0), np.zeros(5)])),
     r"attitude is in radians; pitch reaches 20.0 at t = 0.0 s \(degrees\?\)"),
    (dict(vessel=None), r"vessel must be a vessel or its name"),
])
def test_from_samples_names_what_is_wrong(change, message):
    t, position, attitude, leg = samples()
    arguments = dict(vessel="boat", waypoints=PLAN, h=0.5, t=t, position=position, attitude=attitude, leg=leg)
    arguments.update(change)
    with pytest.raises(VesselContractError, match=message):
        Trajectory.from_samples(**arguments)


def test_from_samples_cuts_a_run_at_its_first_non_finite_sample_and_marks_it_diverged():
    t, position, attitude, leg = samples(k=6)
    position[3, 0] = np.nan
    position[5, 1] = np.inf
    traj = Trajectory.from_samples("boat", PLAN, 0.5, t, position, attitude, leg)
    assert traj.diverged and traj.t.size == 3
    assert np.all(np.isfinite(traj.position))


# ---- SimulatedVessel --------------------------------------------------------------------------
def test_the_example_boat_keeps_the_contract():
    boat = vessels.get("nomoto")
    assert isinstance(boat, SimulatedVessel) and vessels.is_vessel(boat)
    assert boat.min_wp_distance == boat.r_switch + 1.0 == 11.0
    run = boat.simulate()
    assert run.vessel == "nomoto" and run.reached_all and run.waypoints == boat.default_waypoints
    assert len(run.switch_times) == boat.default_waypoints.n - 1
    assert run.t[-1] == run.switch_times[-1]            # early stop: the first sample on the last waypoint


def test_simulate_receives_a_validated_plan():
    boat = NomotoShip()
    with pytest.raises(ValueError, match=r"nomoto needs 2-D \(x, y\) for a surface vessel waypoints; got shape \(2, 3\)"):
        boat.simulate([[0, 0, 0], [100, 0, 5]])
    with pytest.raises(ValueError, match=r"waypoints 0 and 1 are 5.000 m apart, not more than R_switch = 10.0"):
        boat.simulate([[0, 0], [5, 0]])
    with pytest.raises(ValueError, match="t_final must be a positive number of seconds"):
        boat.simulate(t_final=-1.0)
    assert boat.simulate(t_final=20.0).duration == pytest.approx(20.0)


def test_navigation_changes_and_pickling():
    boat = vessels.get("nomoto", lookahead=80.0)
    assert boat.navigation == NomotoNavigation(lookahead=80.0)
    assert boat.with_navigation(zeta=1.0).navigation.zeta == 1.0
    clone = pickle.loads(pickle.dumps(boat))
    np.testing.assert_array_equal(clone.simulate().position, boat.simulate().position)
    assert boat.simulate().position.shape != vessels.get("nomoto").simulate().position.shape


def test_simulate_batch_is_simulate_over_each_set():
    boat = NomotoShip()
    moved = boat.default_waypoints.array.copy()
    moved[2] += 20.0
    batch = boat.simulate_batch([boat.default_waypoints, moved], t_final=300.0)
    for traj, waypoints in zip(batch, [boat.default_waypoints, moved]):
        np.testing.assert_array_equal(traj.position, boat.simulate(waypoints, t_final=300.0).position)


@pytest.fixture
def registry(monkeypatch):
    """A fresh process-wide registry (the MSS vessels only) for the duration of a test."""
    fresh = VesselRegistry([(name, f"pytest_wpgen.vessels.{module}") for name, module in
                            (("mariner", "mariner:Mariner"), ("remus100", "remus100:Remus100"),
                             ("npsauv", "npsauv:NPSAUV"))], group=None)
    monkeypatch.setattr(vessels, "_REGISTRY", fresh)
    return fresh


def test_a_vessel_without_its_own_t_final_gets_none(registry, capsys):
    from pytest_wpgen import cli

    vessels.register("no-time-limit", user_vessels.NoTimeLimit)
    assert user_vessels.NoTimeLimit().simulate().reached_all
    assert cli.main(["simulate", "no-time-limit"]) == 0
    assert "no-time-limit: simulated 570.5 s of its own stop time (5706 samples at h = 0.1 s) over its default " \
           "plan" in capsys.readouterr().out


def test_a_vessel_without_navigation_says_so():
    class Bare(SimulatedVessel):
        name, dim, h, delta = "bare", 2, 1.0, 10.0
        default_waypoints = PLAN
        r_switch = 5.0

        def simulate(self, waypoints=None, t_final=None, stop_at_last_waypoint=True):
            raise NotImplementedError

    with pytest.raises(TypeError, match="vessel 'bare' has no navigation parameters"):
        Bare().with_navigation(lookahead=1.0)
    with pytest.raises(TypeError, match="abstract"):
        type("Incomplete", (SimulatedVessel,), {"name": "x"})()


# ---- a bad vessel is told what is wrong ------------------------------------------------------
def task_for(vessel):
    space = SearchSpace.for_vessel(vessel)
    return EvaluationTask(vessel=vessel, plan=space.plan, worst_dist=space.max_distance)


def moved_east(vessel):
    w = vessel.default_waypoints.array.copy()
    w[1, 1] += 5.0
    return w


def test_simulate_returning_no_trajectory_stops_the_search_with_a_clear_error():
    vessel = user_vessels.ReturnsArrays()
    with pytest.raises(VesselContractError, match=r"ReturnsArrays.simulate \(vessel 'returns-arrays'\) returned "
                                                  r"dict, not a Trajectory; build one .*Trajectory.from_samples"):
        run_search(vessel, budget=10, seed=0)


def test_arrays_of_the_wrong_length_stop_the_search_naming_the_array():
    with pytest.raises(VesselContractError, match=r"attitude \(roll, pitch, yaw; rad\) must have shape") as info:
        evaluate_case(task_for(user_vessels.DropsASample()), user_vessels.DropsASample().default_waypoints)
    assert any("while simulating drops-a-sample over Waypoints(" in note for note in info.value.__notes__)


def test_a_trajectory_built_by_hand_with_a_short_array_is_refused():
    vessel = user_vessels.BuildsItsOwnTrajectory()
    with pytest.raises(VesselContractError, match=r"returned cross_track of shape \(\d+,\); expected \(\d+,\)"):
        vessel.simulate()


def test_nan_positions_are_a_diverged_case():
    vessel = user_vessels.BlowsUp()
    task = task_for(vessel)
    assert not evaluate_case(task, vessel.default_waypoints).diverged
    case = evaluate_case(task, moved_east(vessel))
    assert case.diverged and case.dist == task.worst_dist and case.leg_classes == ("missing",) * 5
    assert case.leg_counts[0] > 0                    # what the run did before it blew up is kept


def test_an_exception_inside_simulate_is_a_diverged_case_with_the_message():
    vessel = user_vessels.SolverFails()
    case = evaluate_case(task_for(vessel), moved_east(vessel))
    assert case.diverged and case.error == "RuntimeError: rudder solver did not converge at t = 12.3 s"
    result = run_search(vessel, strategy="random", budget=20, seed=3)
    assert any(c.diverged for c in result.cases) and not all(c.diverged for c in result.cases)


def test_a_plan_closer_than_min_wp_distance_is_refused_naming_the_waypoints():
    message = (r"vessel 'cramped-plan' \(CrampedPlan\): its plan is closer than its own min_wp_distance: "
               r"waypoints 1 and 2 of default_waypoints are 10.500 m apart, less than min_wp_distance = 11.0 m")
    with pytest.raises(VesselContractError, match=message):
        run_search(user_vessels.CrampedPlan(), budget=10)
    registry = VesselRegistry(())
    registry.register("cramped-plan", user_vessels.CrampedPlan)
    with pytest.raises(VesselRegistryError, match=message):
        registry.get("cramped-plan")


@pytest.mark.parametrize("attribute, value, message", [
    ("dim", 4, r"dim must be 2 \(surface vessel: x, y\) or 3"),
    ("h", 0, r"h must be a positive number \(sample time, s\); got 0"),
    ("delta", float("nan"), r"delta must be a positive number \(search half-width, m\)"),
    ("name", "", r"name must be a non-empty string"),
])
def test_bad_vessel_facts_are_named(attribute, value, message):
    bad = type("Bad", (NomotoShip,), {attribute: value})()
    with pytest.raises(VesselContractError, match=message):
        run_search(bad, budget=10)


# ---- the registry -----------------------------------------------------------------------------
def test_register_get_and_names():
    registry = VesselRegistry((("mariner", "pytest_wpgen.vessels.mariner:Mariner"),), group=None)
    registry.register("nomoto", NomotoShip)
    assert registry.names() == ("mariner", "nomoto")
    assert isinstance(registry.get("nomoto"), NomotoShip)
    assert registry.get("nomoto", wn=0.3).navigation.wn == 0.3
    registry.register("nomoto", NomotoShip)                # the same factory again (a re-imported conftest)
    with pytest.raises(ValueError, match="unknown vessel 'titanic'; known vessels: mariner, nomoto"):
        registry.get("titanic")


def test_a_name_registered_twice_names_both_registrations():
    registry = VesselRegistry((("mariner", "pytest_wpgen.vessels.mariner:Mariner"),), group=None)
    registry.register("boat", NomotoShip)
    with pytest.raises(VesselRegistryError, match=r"vessel name 'boat' registered twice: registered with "
                                                  r"nomoto.NomotoShip, and now registered with "
                                                  r"tests.user_vessels.misnamed"):
        registry.register("boat", user_vessels.misnamed)
    with pytest.raises(VesselRegistryError, match="vessel name 'mariner' registered twice: built in"):
        registry.register("mariner", NomotoShip)
    with pytest.raises(VesselRegistryError, match="vessel name 'nomoto' registered twice"):
        vessels.register("nomoto", user_vessels.SolverFails)       # the global registry (tests/conftest.py)


@pytest.mark.parametrize("factory, message", [
    (user_vessels.not_a_vessel, r"the factory of vessel 'x' \(registered with tests.user_vessels.not_a_vessel\) "
                                r"returned str, not a vessel"),
    (user_vessels.misnamed, r"the factory of vessel 'x' .* returned a vessel named 'nomoto'"),
])
def test_a_factory_that_does_not_return_the_vessel_is_refused(factory, message):
    registry = VesselRegistry(())
    registry.register("x", factory)
    with pytest.raises(VesselRegistryError, match=message):
        registry.get("x")


@pytest.mark.parametrize("name, factory, message", [
    ("my boat", NomotoShip, "a vessel name must be a non-empty string"),
    ("", NomotoShip, "a vessel name must be a non-empty string"),
    ("boat", NomotoShip(), "the factory for vessel 'boat' must be a callable returning the vessel"),
])
def test_bad_registrations_are_refused(name, factory, message):
    with pytest.raises(VesselRegistryError, match=message):
        VesselRegistry(()).register(name, factory)


# ---- installed packages: the entry-point group pytest_wpgen.vessels -------------------------------
def install_distribution(site, dist, version, entry_points, module=None, source=""):
    """Install a distribution into the folder ``site`` as pip does: a package plus its ``.dist-info``."""
    info = site / f"{dist}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: {version}\n")
    lines = "".join(f"{name} = {target}\n" for name, target in entry_points.items())
    (info / "entry_points.txt").write_text(f"[pytest_wpgen.vessels]\n{lines}")
    if module:
        (site / f"{module}.py").write_text(textwrap.dedent(source))


SURVEY_PACKAGE = """
    import sys
    from dataclasses import dataclass
    from nomoto import NomotoShip

    @dataclass(frozen=True)
    class SurveyBoat(NomotoShip):
        name = "surveyboat"

    def make():
        return SurveyBoat()
"""


def run_python(site, code, cwd=None):
    """Run ``code`` in a fresh interpreter that sees the distributions installed in ``site``."""
    path = os.pathsep.join([str(site), str(OWN_VESSEL_DIR)])
    env = {**os.environ, "PYTHONPATH": path}
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          env=env, cwd=cwd, timeout=300)


def test_an_installed_package_adds_a_vessel_found_on_first_lookup(tmp_path):
    site = tmp_path / "site"
    install_distribution(site, "survey_boats", "1.2", {"surveyboat": "survey_boats:make"}, "survey_boats",
                         SURVEY_PACKAGE)
    done = run_python(site, """
        import sys
        from pytest_wpgen import vessels
        assert "survey_boats" not in sys.modules
        print(vessels.names())
        assert "survey_boats" not in sys.modules        # names() does not import the package
        boat = vessels.get("surveyboat")
        print(type(boat).__name__, boat.simulate().reached_all)
    """)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["('mariner', 'remus100', 'npsauv', 'surveyboat')", "SurveyBoat True"]


def test_an_installed_vessel_works_in_the_clis_and_in_pytest_without_a_conftest(tmp_path):
    site = tmp_path / "site"
    install_distribution(site, "survey_boats", "1.2", {"surveyboat": "survey_boats:make"}, "survey_boats",
                         SURVEY_PACKAGE)
    project = tmp_path / "project"
    project.mkdir()
    (project / "test_boat.py").write_text(textwrap.dedent("""
        import pytest_wpgen as wpgen
        from pytest_wpgen.oracles import reached_all_waypoints

        @wpgen.search(vessel="surveyboat", budget=20, seed=2)
        def test_every_waypoint_is_reached(case):
            reached_all_waypoints(case).check()
    """))
    done = run_python(site, f"""
        import sys
        from pytest_wpgen.cli import main
        assert main(["simulate", "surveyboat"]) == 0
        assert main(["search", "surveyboat", "--budget", "20", "--no-plot", "--quiet",
                     "--out", {str(tmp_path / "run")!r}]) == 0
        assert main(["experiment", "--vessels", "surveyboat", "--approaches", "comb,random", "--runs", "2",
                     "--budget", "20", "--workers", "2", "--quiet", "--out", {str(tmp_path / "campaign")!r}]) == 0
        assert main(["report", "--no-plots", {str(tmp_path / "campaign")!r}]) == 0
        import pytest
        sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", "--wpgen-show-statistics", {str(project)!r}]))
    """, cwd=project)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "surveyboat: simulated" in done.stdout and "reached all waypoints: yes" in done.stdout
    assert "surveyboat comb: 20 evaluations" in done.stdout
    assert "1 passed" in done.stdout and "20 evaluations (surveyboat, comb, seed 2)" in done.stdout


def test_two_installed_packages_with_one_name_are_an_error_naming_both(tmp_path):
    site = tmp_path / "site"
    install_distribution(site, "survey_boats", "1.2", {"surveyboat": "survey_boats:make"})
    install_distribution(site, "other_boats", "0.1", {"surveyboat": "other_boats:make"})
    done = run_python(site, "from pytest_wpgen import vessels; vessels.names()")
    assert done.returncode != 0
    assert "vessel name 'surveyboat' registered twice: entry point 'surveyboat = " in done.stderr
    assert "of other_boats 0.1" in done.stderr and "of survey_boats 1.2" in done.stderr


def test_an_entry_point_that_cannot_be_loaded_is_named(tmp_path):
    site = tmp_path / "site"
    install_distribution(site, "broken_boats", "2.0", {"wreck": "broken_boats.missing:make"})
    done = run_python(site, "from pytest_wpgen import vessels; print(vessels.names()); vessels.get('wreck')")
    assert "'wreck')" in done.stdout
    assert ("cannot load vessel 'wreck' from entry point 'wreck = broken_boats.missing:make' of broken_boats 2.0: "
            "ModuleNotFoundError") in done.stderr


# ---- searching a user vessel: serial, processes, Dask ------------------------------------------------
@pytest.mark.parametrize("strategy", approaches.names())
def test_every_strategy_searches_a_user_vessel(strategy):
    result = run_search("nomoto", strategy=strategy, budget=20, seed=7)
    assert result.n_evaluations == 20 and result.front and not any(c.diverged for c in result.cases)
    assert all(len(c.leg_classes) == 5 for c in result.cases)


def test_a_user_vessel_searches_identically_serially_and_in_processes():
    serial = run_search("nomoto", budget=30, seed=4)
    boat = NomotoShip()
    processes = run_search(boat, budget=30, seed=4, workers=2)
    assert serial.vessel == processes.vessel == "nomoto"
    assert [c.waypoints for c in serial.cases] == [c.waypoints for c in processes.cases]
    assert [c.unstable for c in serial.cases] == [c.unstable for c in processes.cases]
    assert processes.timing["backend"] == "processes"


def test_a_user_vessel_searches_identically_on_dask():
    distributed = pytest.importorskip("distributed")
    serial = run_search("nomoto", budget=20, seed=5)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) \
            as cluster, distributed.Client(cluster) as client:
        on_dask = run_search("nomoto", budget=20, seed=5, workers=client)
    assert [c.waypoints for c in serial.cases] == [c.waypoints for c in on_dask.cases]
    assert [c.leg_classes for c in serial.cases] == [c.leg_classes for c in on_dask.cases]
    assert on_dask.timing["backend"] == "dask"
