"""Rerun recordings read back as a viewer would: entities, colours, legend, the blueprint's
time range and timeline selection, the vessel's pose over time and a short summary."""

from __future__ import annotations

import numpy as np
import pytest
from rerun.chunk import RrdReader

from pytest_wpgen import vessels
from pytest_wpgen.testing.case import CaseUnderTest
from pytest_wpgen.evidence.colours import LEG_CLASS_COLOURS, PLAN_COLOUR, SIGNAL_COLOURS, VESSEL_COLOUR
from pytest_wpgen.evidence.focus import recording_focus
from pytest_wpgen.evidence.recording import (LEGEND, RecordingError, case_summary, focus_leg, safe_file_stem,
                                    write_recording)
from pytest_wpgen.oracles import Violation

NS = 1_000_000_000


def rgba(rgb) -> int:
    """Rerun's packed 0xRRGGBBAA colour of an opaque RGB tuple."""
    r, g, b = rgb
    return (r << 24) | (g << 16) | (b << 8) | 0xFF


def chunks(path, blueprint: bool = False) -> dict[str, list[dict]]:
    """Entity path -> the chunks' columns (time columns as integers, nanoseconds)."""
    reader = RrdReader(str(path))
    (store,) = reader.blueprints() if blueprint else reader.recordings()
    out: dict[str, list[dict]] = {}
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        columns = {}
        for name in batch.schema.names:
            column = batch.column(name)
            if "timestamp" in str(column.type) or "duration" in str(column.type):
                column = column.cast("int64")
            columns[name] = column.to_pylist()
        columns["static"] = chunk.is_static
        out.setdefault(str(chunk.entity_path), []).append(columns)
    return out


def component(entities, path: str, name: str) -> list:
    """The rows of component ``name`` of entity ``path`` (its first chunk holding it)."""
    for columns in entities[path]:
        if name in columns:
            return columns[name]
    raise KeyError(f"{path} has no {name}")


def static(entities, path: str, name: str):
    """The value of a static component (its one row)."""
    (row,) = component(entities, path, name)
    return row


MARINER_CLASSES = ("stable", "unstable", "missing", "missing", "missing")


@pytest.fixture(scope="module")
def mariner_run():
    ship = vessels.get("mariner")
    moved = ship.default_waypoints.with_points(2, (5100.0, 4950.0))
    return ship, moved, ship.simulate(moved, t_final=900.0)


@pytest.fixture(scope="module")
def mariner_recording(tmp_path_factory, mariner_run):
    ship, _, traj = mariner_run
    path = tmp_path_factory.mktemp("rec") / "sub" / "case.rrd"
    return write_recording(path, traj, plan=ship.default_waypoints, leg_classes=MARINER_CLASSES, summary="# case",
                           r_switch=ship.r_switch), traj


def test_a_recording_reads_back_with_every_entity(mariner_recording):
    path, _ = mariner_recording
    (entry,) = RrdReader(str(path)).recordings()
    assert entry.application_id == "pytest_wpgen"
    entities = chunks(path)
    for entity in ("/world/plan", "/world/moves", "/world/waypoints", "/world/waypoints/switching",
                   "/world/path/leg_1", "/world/path/leg_2", "/world/vessel", "/legs", "/events", "/legend",
                   "/attitude/yaw", "/tracking/cross_track", "/summary"):
        assert entity in entities, entity
    # the finding: the Mariner's roll and pitch plotted as constant zeros
    assert "/attitude/roll" not in entities and "/attitude/pitch" not in entities, "a ship has no roll or pitch"
    assert "/depth/target" not in entities, "a ship has no depth plot"
    assert "/world/path/leg_3" not in entities, "the run never started leg 3"


def test_the_path_the_plan_and_the_legend_use_the_one_colour_map(mariner_recording):
    entities = chunks(mariner_recording[0])
    assert static(entities, "/world/path/leg_1", "LineStrips3D:colors") == [rgba(LEG_CLASS_COLOURS["stable"])]
    assert static(entities, "/world/path/leg_2", "LineStrips3D:colors") == [rgba(LEG_CLASS_COLOURS["unstable"])]
    assert static(entities, "/world/plan", "LineStrips3D:colors") == [rgba(PLAN_COLOUR)]
    # the finding: swatches for classes and marks that appear nowhere; here legs 3-5 were never sailed
    labels = static(entities, "/legend", "Boxes2D:labels")
    assert labels == ["stable", "unstable", "plan", "waypoints, moves", "switching circle", "vessel"]
    assert static(entities, "/legend", "Boxes2D:colors") == [rgba(dict(LEGEND)[label]) for label in labels]
    for cls, colour in LEG_CLASS_COLOURS.items():
        assert (cls, colour) in LEGEND
    # classes that cannot be confused with each other or with the plan's grey
    palette = [np.array(c, dtype=float) for c in (*LEG_CLASS_COLOURS.values(), PLAN_COLOUR)]
    assert min(np.linalg.norm(a - b) for i, a in enumerate(palette) for b in palette[i + 1:]) > 80


def test_the_legs_lane_marks_every_switch_and_class(mariner_recording):
    path, traj = mariner_recording
    entities = chunks(path)
    states = component(entities, "/legs", "StateChange:state")
    times = component(entities, "/legs", "t")
    stride = -(-traj.t.size // 6000)
    t, leg = traj.t[::stride], traj.leg[::stride]
    assert states == [[f"leg 1 stable, 0.0–{t[leg == 0][-1]:.1f} s"],
                      [f"leg 2 unstable, {t[leg == 1][0]:.1f}–{t[-1]:.1f} s"]]      # time in seconds
    assert times[1] == pytest.approx(traj.switch_times[0] * NS, abs=traj.h * NS * 10)
    config = static(entities, "/legs", "StateConfiguration:colors")
    assert config == [rgba(LEG_CLASS_COLOURS["stable"]), rgba(LEG_CLASS_COLOURS["unstable"])]
    # the finding: a short leg's bar cut to "leg 1 un"; the bar says which leg, its colour the class
    assert static(entities, "/legs", "StateConfiguration:labels") == ["leg 1", "leg 2"]
    (event,) = component(entities, "/events", "TextLog:text")
    assert event == [f"t = {traj.switch_times[0]:.1f} s: reached WP2; leg 2 (WP2→WP3, unstable) begins"]


def test_the_blueprint_shows_the_whole_run_and_selects_the_first_unstable_leg(mariner_recording):
    path, traj = mariner_recording
    blueprint = chunks(path, blueprint=True)
    end = int(round(traj.t[-1] * NS))
    ranges = [c["VisibleTimeRanges:ranges"] for cols in blueprint.values() for c in cols
              if "VisibleTimeRanges:ranges" in c]
    axes = [c["TimeAxis:view_range"] for cols in blueprint.values() for c in cols if "TimeAxis:view_range" in c]
    assert len(ranges) == len(axes) == 3      # the legs lane, attitude and tracking plots
    for (value,) in ranges:
        assert value == [{"timeline": "t", "range": {"start": 0, "end": end}}]
    for (value,) in axes:
        assert value == [{"start": 0, "end": end}]
    selection = static(blueprint, "/time_panel", "TimePanelBlueprint:time_selection")
    on_leg_2 = traj.t[traj.leg == 1]
    assert selection == [{"min": int(round(on_leg_2[0] * NS)), "max": int(round(on_leg_2[-1] * NS))}]
    eye = static(blueprint, next(p for p in blueprint if p.endswith("/EyeControls3D")), "EyeControls3D:eye_up")
    assert eye == [[0.0, 0.0, -1.0]]          # NED: up is -z, so a top view has north up


def test_scrubbing_moves_the_vessel_along_its_path(mariner_recording):
    path, traj = mariner_recording
    entities = chunks(path)
    (columns,) = [c for c in entities["/world/vessel"] if not c["static"]]
    origins = np.array([row[0] for row in columns["Arrows3D:origins"]])
    vectors = np.array([row[0] for row in columns["Arrows3D:vectors"]])
    stride = -(-traj.t.size // 6000)                       # the recording's decimation
    assert len(origins) == traj.t[::stride].size > 1000
    centres = origins + vectors / 2
    np.testing.assert_allclose(centres[:, :2], traj.position[::stride, :2], atol=1e-2)
    assert np.all(centres[:, 2] == centres[0, 2]) and centres[0, 2] < 0, "a ship's marker is drawn above its path"
    heading = np.arctan2(vectors[:, 1], vectors[:, 0])
    np.testing.assert_allclose(np.unwrap(heading), np.unwrap(traj.attitude[::stride, 2]), atol=1e-5)
    times = np.array(columns["t"]) / NS
    np.testing.assert_allclose(times, traj.t[::stride], atol=1e-6)
    assert static(entities, "/world/vessel", "Arrows3D:colors") == [rgba(VESSEL_COLOUR)]


def test_moved_waypoints_get_an_arrow_from_the_plan(mariner_recording, mariner_run):
    ship, moved, _ = mariner_run
    entities = chunks(mariner_recording[0])
    (origin,) = static(entities, "/world/moves", "Arrows3D:origins")
    (vector,) = static(entities, "/world/moves", "Arrows3D:vectors")
    np.testing.assert_allclose(origin[:2], [5000.0, 5000.0])
    assert origin[2] < 0, "drawn above the ship's paths (z = 0), toward the viewer"
    np.testing.assert_allclose(vector, [100.0, -50.0, 0.0])
    # the finding: moves hidden inside the switching circles at the Mariner's scale, labelled at the
    # moved waypoint; then the finding: "WP3 +112 m" drawn over a plain "WP3" (one label per waypoint)
    labels = static(entities, "/world/waypoints", "Points3D:labels")
    assert labels == ["WP1", "WP2", "WP3 +112 m", "WP4", "WP5", "WP6"]
    assert "Arrows3D:labels" not in str(entities["/world/moves"])
    blueprint = chunks(mariner_recording[0], blueprint=True)
    names = [c["ViewBlueprint:display_name"] for cols in blueprint.values() for c in cols
             if "ViewBlueprint:display_name" in c]
    assert [["zoom WP3 +112 m"]] in names, names
    radii = static(entities, "/world/waypoints", "Points3D:radii")
    assert radii[0] < 0, "waypoints are screen-sized points (visible at every scale)"


def test_an_auv_recording_has_a_depth_plot_with_each_legs_target_depth(tmp_path):
    auv = vessels.get("remus100")
    traj = auv.simulate(t_final=200.0)
    path = write_recording(tmp_path / "auv.rrd", traj, plan=auv.default_waypoints,
                           leg_classes=("stable",) * 6, r_switch=auv.r_switch)
    entities = chunks(path)
    depth = np.array(component(entities, "/depth/depth", "Scalars:scalars")).ravel()
    target = np.array(component(entities, "/depth/target", "Scalars:scalars")).ravel()
    # the finding: deeper values drawn higher up; Rerun's plots cannot point an axis down, so -z
    np.testing.assert_allclose(depth, -traj.position[:, 2], atol=1e-9)
    wp_depths = auv.default_waypoints.array[:, 2]
    np.testing.assert_array_equal(target, -wp_depths[traj.leg + 1])
    blueprint = chunks(path, blueprint=True)
    origins = [c["ViewBlueprint:space_origin"] for cols in blueprint.values() for c in cols
               if "ViewBlueprint:space_origin" in c]
    assert [["depth"]] in origins
    assert focus_leg(("stable",) * 6) is None
    assert "TimePanelBlueprint:time_selection" not in str(blueprint["/time_panel"])


def test_the_summary_is_short_verdict_message_legs_and_offsets():
    ship = vessels.get("mariner")
    moved = ship.default_waypoints.with_points(2, (5100.0, 4950.0))
    from pytest_wpgen.engine.result import Case

    case = Case(waypoints=moved, dist=111.8, unstable=13.1, leg_counts=(1, 2, 3, 4, 5), leg_classes=MARINER_CLASSES,
                switch_times=(), switch_positions=(), reached_all=False, diverged=False)
    under_test = CaseUnderTest(case, vessel=ship, plan=ship.default_waypoints, seed=0, index=7)
    object.__setattr__(under_test, "_trajectory", ship.simulate(moved, t_final=300.0))   # a short run
    error = AssertionError("\n".join(f"line {i}" for i in range(40)))
    text = case_summary("test_x[case 7]", under_test, error=error)
    assert "**Verdict: failed**" in text and "AssertionError" in text
    assert "line 5" in text and "line 6" not in text and "34 more lines" in text
    assert "fit_distWPs = 111.8 m, fit_unstable = 13.1 (missed WP 4" in text
    assert "| 2 (WP2→WP3) | unstable |" in text
    assert "WP3 moved 111.8 m: Δnorth +100.0 m, Δeast -50.0 m" in text
    assert "Trajectory(" not in text and "array(" not in text
    assert len(text.splitlines()) < 30
    assert "**Verdict: passed**" in case_summary("t", under_test)
    # the finding: a missed waypoint not explained (closest approach, depth against target and rating)
    from pytest_wpgen.testing.describe import missed_approach

    approach = missed_approach(under_test)
    assert approach.waypoint == 4 and approach.r_switch == ship.r_switch
    explained = case_summary("t", under_test, error=error, approach=approach)
    assert f"**Missed WP4:** closest approach to WP4: {approach.distance:.1f} m at t = {approach.time:.1f} s " \
           f"(R_switch 400 m)" in explained
    # the finding: the missed-waypoint line below the fold; it comes before the numbers and the leg table
    assert explained.index("**Missed WP4:**") < explained.index("fit_distWPs") < explained.index("| leg |")


def test_leg_classes_must_match_the_plan(tmp_path):
    traj = vessels.get("mariner").simulate(t_final=10.0)
    with pytest.raises(ValueError, match="leg_classes has 2 entries for a plan of 5 legs"):
        write_recording(tmp_path / "x.rrd", traj, leg_classes=("stable", "stable"))


def test_an_unwritable_folder_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    traj = vessels.get("mariner").simulate(t_final=10.0)
    with pytest.raises(RecordingError, match="cannot write recording"):
        write_recording(blocker / "x.rrd", traj)


@pytest.mark.parametrize("node_id", ["tests/test_a.py::test_x[case-1/2]", "a" * 500, "::", "t\\u:*?\"<>|"])
def test_file_stems_are_safe_on_every_os(node_id):
    stem = safe_file_stem(node_id)
    assert stem and len(stem) <= 120
    assert all(ch.isalnum() or ch in "._-" for ch in stem)
    assert safe_file_stem(node_id + "x") != stem or len(node_id) > 1000



def test_recording_names_are_the_same_for_the_same_case_in_every_run_and_only_the_tests_files_are_replaced(
        tmp_path):
    # the finding: case146-shrunk.rrd became replay2.rrd in the next run, and the first report's paths were gone
    from types import SimpleNamespace

    from pytest_wpgen import Waypoints
    from pytest_wpgen.evidence.recording import recording_file_name, remove_recordings
    from pytest_wpgen.testing.database import StoredExample

    moved = Waypoints([[0.0, 0.0], [2000.0, 0.0], [5100.0, 4950.0]])
    search_case = SimpleNamespace(waypoints=moved, shrunk_from=None, replayed=False, index=146, replay_number=None)
    shrunk = SimpleNamespace(waypoints=moved, shrunk_from=search_case, replayed=False, index=None, replay_number=None)
    replayed = SimpleNamespace(waypoints=moved, shrunk_from=None, replayed=True, index=None, replay_number=2)
    names = {recording_file_name("t_x", c) for c in (search_case, shrunk, replayed)}
    digest = StoredExample.new(moved.tolist()).name        # the name of its file in the example database
    assert names == {f"t_x__wp{digest[:12]}.rrd"}
    other = SimpleNamespace(waypoints=moved.with_points(2, (5100.0, 4950.001)))
    assert recording_file_name("t_x", other) not in names
    ours = [names.pop(), "t_x__case17.rrd", "t_x__case3-shrunk.rrd", "t_x__shrunk003-failed.rrd"]  # old names too
    theirs = ["t_x_y__case1.rrd", "t_x__notes.rrd", "t_x__wpnothex.rrd", "other.rrd"]
    for name in ours + theirs:
        (tmp_path / name).write_bytes(b"")
    removed = remove_recordings(tmp_path, "t_x")
    assert sorted(p.name for p in removed) == sorted(ours)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(theirs)


def test_ids_that_sanitise_alike_get_recordings_of_their_own():
    # the finding: parametrize ids "a b", "a_b", "a/b" (and a/b/test_x.py against a_b/test_x.py)
    # named one .rrd: one test's recording was deleted by the other's run; ".." got the plain stem
    from pytest_wpgen.evidence.recording import test_file_stem

    ids = ["test_x.py::test_nav[a b]", "test_x.py::test_nav[a_b]", "test_x.py::test_nav[a/b]",
           "a/b/test_x.py::test_nav", "a_b/test_x.py::test_nav", "test_x.py::test_nav[..]", "test_x.py::test_nav"]
    stems = [test_file_stem(i) for i in ids]
    assert len(set(stems)) == len(ids)
    assert stems == [test_file_stem(i) for i in ids]              # the same in every run: report paths stay valid
    assert all(set(s) <= set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") for s in stems)


# ---- the recording opens where the oracle failed (issue 23 item 1) ------------------------------
def _selection(path):
    blueprint = chunks(path, blueprint=True)
    ((value,),) = component(blueprint, "/time_panel", "TimePanelBlueprint:time_selection")
    return value["min"] / NS, value["max"] / NS


def test_a_recording_opens_on_the_leg_and_time_where_the_oracle_failed(tmp_path, mariner_run):
    ship, _, traj = mariner_run
    k = int(np.flatnonzero(traj.leg == 0)[-200])              # on leg 1, though leg 2 is the unstable one
    where = Violation(time=traj.t[k], leg=1, signal="cross_track", value=traj.cross_track[k], limit=150.0)
    path = write_recording(tmp_path / "w.rrd", traj, plan=ship.default_waypoints, leg_classes=MARINER_CLASSES,
                           summary="### case\n\nbody", r_switch=ship.r_switch, where=where)
    on_leg_1 = traj.t[traj.leg == 0]
    assert _selection(path) == pytest.approx((on_leg_1[0], on_leg_1[-1]), abs=1e-6)
    entities = chunks(path)
    for plot in ("/tracking", "/attitude"):                   # the time marked on every time plot
        assert np.array(component(entities, f"{plot}/oracle_failed", "t")).ravel() / NS \
            == pytest.approx([traj.t[k]] * 2, abs=1e-6)
    assert np.ravel(component(entities, "/tracking/limit_upper", "Scalars:scalars")).tolist() == [150.0, 150.0]
    assert np.ravel(component(entities, "/tracking/limit_lower", "Scalars:scalars")).tolist() == [-150.0, -150.0]
    (marked,) = static(entities, "/world/oracle_failed", "Points3D:positions")
    np.testing.assert_allclose(marked[:2], traj.position[k, :2], atol=1e-3)
    (summary,) = static(entities, "/summary", "TextDocument:text")
    assert summary.startswith(f"### case\n\n**Opens on leg 1 at t = {traj.t[k]:.1f} s, where the oracle failed.**")
    texts = [row[0] for row in component(entities, "/events", "TextLog:text")]
    assert any(text.startswith(f"t = {traj.t[k]:.1f} s: the oracle failed here") for text in texts)
    assert "oracle failed" in static(entities, "/legend", "Boxes2D:labels")


def test_without_where_the_recording_keeps_the_first_unstable_leg_and_marks_no_time(mariner_recording):
    path, traj = mariner_recording
    on_leg_2 = traj.t[traj.leg == 1]
    assert _selection(path) == pytest.approx((on_leg_2[0], on_leg_2[-1]), abs=1e-6)
    entities = chunks(path)
    assert not [e for e in entities if e.endswith("/oracle_failed") or "/limit_" in e]
    assert "oracle failed" not in static(entities, "/legend", "Boxes2D:labels")


@pytest.mark.parametrize("where, note", [
    (Violation(leg=9), "the oracle named leg 9, but this plan has 5 legs"),
    (Violation(leg=4), "the oracle named leg 4, but the vessel never sailed it"),
    (Violation(time=1e6, leg=1), "the oracle's time t = 1000000.0 s lies outside this run"),
])
def test_an_oracles_where_outside_the_run_is_named_and_set_aside(tmp_path, mariner_run, where, note):
    ship, _, traj = mariner_run
    path = write_recording(tmp_path / "x.rrd", traj, plan=ship.default_waypoints, leg_classes=MARINER_CLASSES,
                           summary="### case", where=where)
    entities = chunks(path)
    assert note in static(entities, "/summary", "TextDocument:text")[0]
    assert not [e for e in entities if e.endswith("/oracle_failed")], "no time marked that is not in the run"
    low, high = _selection(path)
    assert traj.t[0] <= low <= high <= traj.t[-1]


def test_a_focus_from_a_time_alone_takes_the_leg_of_that_time():
    t = np.arange(0.0, 100.0, 1.0)
    leg = np.repeat([0, 1, 2, -1], 25)
    focus = recording_focus(t, leg, ("stable", "stable", "unstable"), Violation(time=30.0))
    assert (focus.leg, focus.time, focus.span) == (2, 30.0, (25.0, 49.0))
    after = recording_focus(t, leg, ("stable", "stable", "unstable"), Violation(time=90.0))
    assert after.leg is None and after.span[0] <= 90.0 <= after.span[1]
    plain = recording_focus(t, leg, ("stable", "stable", "unstable"))
    assert (plain.leg, plain.time, plain.span, plain.from_oracle) == (3, None, (50.0, 74.0), False)


def view_extents(blueprint) -> dict[str, tuple[float, float]]:
    """Display name -> (width, height) of each view of a blueprint, as fractions of the viewport."""
    import uuid

    def row(path, name):
        """The component batch ``name`` of ``path``'s first row holding it, or None."""
        rows = [c[name] for c in blueprint.get(path, []) if name in c]
        return rows[0][0] if rows else None

    out: dict[str, tuple[float, float]] = {}

    def walk(path: str, width: float, height: float) -> None:
        if path.startswith("/view/"):
            out[row(path, "ViewBlueprint:display_name")[0]] = (width, height)
            return
        kind = row(path, "ContainerBlueprint:container_kind")[0]        # 1: tabs, 2: horizontal, 3: vertical
        contents = row(path, "ContainerBlueprint:contents")
        shares = row(path, "ContainerBlueprint:col_shares" if kind == 2 else "ContainerBlueprint:row_shares")
        shares = shares or [1.0] * len(contents)
        for child, share in zip(contents, shares):
            part = 1.0 if kind == 1 else share / sum(shares)
            walk("/" + child, width * (part if kind == 2 else 1.0), height * (part if kind == 3 else 1.0))

    root = row("/viewport", "ViewportBlueprint:root_container")[0]
    walk(f"/container/{uuid.UUID(bytes=bytes(root))}", 1.0, 1.0)
    return out


def test_the_case_summary_has_a_wide_panel_of_its_own(tmp_path):
    """The finding: at 1600x1000 the summary sat under four time plots, its missed-waypoint line below
    the fold.  It now has more than the plots' column in width and two fifths of the height."""
    auv = vessels.get("remus100")
    path = write_recording(tmp_path / "auv.rrd", auv.simulate(t_final=200.0), plan=auv.default_waypoints,
                           leg_classes=("stable",) * 6, r_switch=auv.r_switch, summary="### case")
    blueprint = chunks(path, blueprint=True)
    extents = view_extents(blueprint)
    width, height = extents["case"]
    # the time panel collapsed to its bar (which still shows the selected leg): its stream tree took the fold
    assert static(blueprint, "/time_panel", "TimePanelBlueprint:state") == [2], "2: collapsed"
    assert width > 0.4 and height >= 0.4, extents
    plots = [name for name in extents if name.startswith(("attitude", "tracking", "depth"))]
    assert len(plots) == 3 and all(extents[name][1] < height for name in plots), extents


def test_the_time_plots_show_no_legend_box_and_name_their_signals_colours(tmp_path):
    """The finding: the plots' legend boxes covered their data.  Each title names its signals' colours,
    the colours they are drawn in."""
    auv = vessels.get("remus100")
    traj = auv.simulate(t_final=200.0)
    where = Violation(leg=1, time=100.0, signal="cross_track", value=3.0, limit=2.0)
    path = write_recording(tmp_path / "auv.rrd", traj, plan=auv.default_waypoints, leg_classes=("stable",) * 6,
                           r_switch=auv.r_switch, where=where)
    blueprint = chunks(path, blueprint=True)
    legends = [c["PlotLegend:visible"] for cols in blueprint.values() for c in cols if "PlotLegend:visible" in c]
    assert legends == [[[False]]] * 3
    names = set(view_extents(blueprint))
    assert "attitude (rad): roll orange, pitch pink, yaw blue, oracle failed red" in names
    assert "tracking errors (m): y_e blue, z_e orange, limit grey, oracle failed red" in names
    assert "depth (m, as −z: down is down): depth blue, target orange, oracle failed red" in names
    entities = chunks(path)
    for entity, signal in (("/attitude/roll", "roll"), ("/attitude/pitch", "pitch"), ("/attitude/yaw", "yaw"),
                           ("/tracking/cross_track", "y_e"), ("/tracking/vertical_track", "z_e"),
                           ("/depth/depth", "depth"), ("/depth/target", "target"),
                           ("/tracking/limit_upper", "limit"), ("/tracking/oracle_failed", "oracle failed")):
        assert static(entities, entity, "SeriesLines:colors") == [rgba(SIGNAL_COLOURS[signal][1])], entity
