"""The PNG pictures: which front cases are drawn, how cases that missed a waypoint are shown,
and what the simulation picture explains (switching circles, switches, target depths)."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg", force=True)

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from pytest_wpgen import vessels  # noqa: E402
from pytest_wpgen.testing.describe import case_label, missed_waypoint  # noqa: E402
from pytest_wpgen.evidence.plotting import (draw_objective_space, front_sample, front_selection,  # noqa: E402
                                   simulation_figure)
from pytest_wpgen.engine.result import Case  # noqa: E402
from pytest_wpgen.evidence.colours import LEG_CLASS_COLOURS, hex_colour  # noqa: E402

PLAN = vessels.get("remus100").default_waypoints


def panel(figure, title: str):
    """The one axes of ``figure`` titled ``title`` (or whose title starts with it)."""
    (found,) = [ax for ax in figure.axes if ax.get_title().startswith(title)]
    return found


def case(dist: float, unstable: float, classes: tuple[str, ...]) -> Case:
    return Case(waypoints=PLAN, dist=dist, unstable=unstable, leg_counts=(1,) * 6, leg_classes=classes,
                switch_times=(), switch_positions=(), reached_all="missing" not in classes, diverged=False)


STABLE = ("stable",) * 6
UNSTABLE = ("stable", "stable", "stable", "stable", "unstable", "stable")
MISSED = ("missing",) * 6


def test_every_front_case_with_an_unstable_or_missing_leg_is_drawn():
    # the Remus 100 finding: 8 of 14 picked evenly by index left out both unstable cases
    front = [case(float(d), 56 + 0.1 * d, STABLE) for d in range(14)]
    front[5] = case(5.0, 56.5, UNSTABLE)
    front[7] = case(7.0, 56.7, UNSTABLE)
    front[13] = case(13.0, 139.0, MISSED)
    assert not {5, 7} <= set(front_sample(14, 8))          # what the picture used to draw
    chosen = front_selection(front, 8)
    assert len(chosen) == 8 and {5, 7, 13} <= set(chosen)
    assert chosen == sorted(chosen)
    assert front_selection(front, 2) == [5, 7]               # closest notable cases when room is short
    assert front_selection(front[:3], 8) == [0, 1, 2]


def test_a_case_that_missed_a_waypoint_says_so():
    assert missed_waypoint(("stable", "missing", "missing")) == 3
    assert missed_waypoint(MISSED) == 2
    assert missed_waypoint(UNSTABLE) is None
    assert case_label(MISSED, 139.1, 152.7) == "fit_distWPs 153 m, missed WP 2"
    # the finding: "unstable 14.1" on stable cases (it was fit_unstable): values by their names
    assert case_label(UNSTABLE, 57.63) == "fit_unstable 57.6 (1 unstable leg)"
    assert case_label(STABLE, 14.09, 862.0) == "fit_distWPs 862 m, fit_unstable 14.1"


def test_a_missed_waypoint_does_not_set_the_objective_scale():
    front = [case(0.0, 56.0, STABLE), case(90.0, 57.6, UNSTABLE), case(150.0, 139.0, MISSED)]
    cases = front + [case(200.0, 55.0, STABLE), case(300.0, 140.0, MISSED)]
    fig, ax = plt.subplots()
    draw_objective_space(ax, cases, front)
    low, high = ax.get_ylim()
    assert high < 60.0 < 139.0                                  # the scale of the cases that reached all
    labels = [t.get_text() for t in ax.texts]
    assert labels == ["missed WP 2 (fit_unstable 139)"]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("missed a waypoint (2;") for t in legend)
    staircase = next(line for line in ax.get_lines() if line.get_drawstyle() == "steps-post")
    assert staircase.get_label() == "Pareto front (3)"
    # the finding: a vermillion staircase, the colour of an unstable leg
    classes = {hex_colour(c) for c in LEG_CLASS_COLOURS.values()}
    assert staircase.get_color() not in classes
    plt.close(fig)


@pytest.fixture(scope="module")
def remus_figure():
    auv = vessels.get("remus100")
    traj = auv.simulate(t_final=250.0)
    fig = simulation_figure(traj, r_switch=auv.r_switch)
    yield fig, traj
    plt.close(fig)


def test_the_simulation_picture_draws_switching_circles_and_switches(remus_figure):
    fig, traj = remus_figure
    plan_view = fig.axes[0]
    legend = [t.get_text() for t in plan_view.get_legend().get_texts()]
    assert "switching circle (R_switch = 5 m)" in legend and "waypoint switch" in legend
    assert "waypoints (dashed)" in legend and "path, stable leg" in legend
    circles = [line for line in plan_view.get_lines() if line.get_color() == "#e69f00"]
    assert len(circles) == traj.waypoints.n - 1
    centre = np.array([circles[0].get_ydata().mean(), circles[0].get_xdata().mean()])
    np.testing.assert_allclose(centre, traj.waypoints.array[1, :2], atol=0.2)


def test_the_depth_panel_shows_each_legs_target_depth(remus_figure):
    fig, traj = remus_figure
    depth = fig.axes[1]
    legend = [t.get_text() for t in depth.get_legend().get_texts()]
    assert legend == ["depth (by leg class)", "target depth of the leg", "waypoint switch"]
    target = next(line for line in depth.get_lines() if line.get_drawstyle() == "steps-post")
    expected = traj.waypoints.array[np.clip(traj.leg + 1, 0, traj.waypoints.n - 1), 2]
    np.testing.assert_array_equal(target.get_ydata(), expected)
    assert depth.get_ylim()[0] > depth.get_ylim()[1]            # depth grows downwards


def test_the_search_picture_draws_the_front_wpgen_search_reports(tmp_path):
    # the finding: the summary line counted the profile's front (PlatEMO's final population under
    # "paper") while the picture drew the archive front, so the two disagreed on the front's size
    from pytest_wpgen import profiles
    from pytest_wpgen.cli import main
    from pytest_wpgen.evidence.plotting import search_figure
    from pytest_wpgen.engine import SearchResult

    out = tmp_path / "run"
    printed = io.StringIO()
    assert main(["search", "remus100", "--budget", "30", "--seed", "3", "--out", str(out), "--no-plot", "--quiet"],
                stdout=printed) == 0
    result = SearchResult.load(out / "result.json")
    kind = result.settings["profile"]["front"]
    front = result.front_of()
    assert f"{kind} front of {len(front)}," in printed.getvalue()
    figure = search_figure(result, profiles.get("paper").vessel_for(vessels.get("remus100")))
    title = figure.axes[0].get_title()
    assert f"of the {len(front)} cases of the {kind} front" in title
    labels = [t.get_text() for t in panel(figure, "objective space").get_legend().get_texts()]
    assert f"Pareto front, {kind} ({len(front)})" in labels
    plt.close(figure)


def test_the_search_picture_says_what_it_found_draws_the_plan_once_and_names_what_it_leaves_out(tmp_path):
    # the finding (wpgen search mariner --budget 1000 --seed 1): all ten front members stable, yet legend
    # styles for unstable, missing and after-last legs; case #0, the plan, drawn twice; "8 of the 10"
    # without saying which two; and nothing saying that no unstable leg was found
    from types import SimpleNamespace

    from pytest_wpgen.evidence.plotting import search_figure, search_findings

    ship = vessels.get("mariner")
    plan = ship.default_waypoints
    members = [Case(waypoints=plan if k == 0 else plan.with_points(2, (5000.0 + 40.0 * k, 5000.0)), dist=40.0 * k,
                    unstable=12.7 + 0.01 * k, leg_counts=(1,) * 5, leg_classes=("stable",) * 5, switch_times=(),
                    switch_positions=(), reached_all=True, diverged=False) for k in range(5)]
    result = SimpleNamespace(front_of=lambda: members, front_kind="final-population", cases=members, plan=plan,
                             settings={}, vessel="mariner", strategy="comb", budget=5, seed=1)
    runs = [ship.simulate(members[i].waypoints, t_final=300.0) for i in (1, 4)]
    figure = search_figure(result, ship, max_paths=2, trajectories=runs)
    title = figure.axes[0].get_title()
    assert "2 of the 5 cases" in title
    assert "case #0 is the plan itself, drawn as the plan" in title
    assert "left out to keep 2 paths readable (stable on every leg): #2 and #3" in title
    assert "no unstable or missing leg found: all 5 front cases are stable on every leg" in figure._suptitle.get_text()
    legend = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    assert not [text for text in legend if "case #0" in text], "the plan is drawn once"
    assert "path, stable leg" in legend
    assert not [text for text in legend if "unstable leg" in text or "missing" in text or "after the last" in text]
    plt.close(figure)
    unstable = [*members[:2], Case(waypoints=plan, dist=1.0, unstable=20.0, leg_counts=(1,) * 5,
                                   leg_classes=("stable", "unstable", "stable", "stable", "stable"), switch_times=(),
                                   switch_positions=(), reached_all=True, diverged=False)]
    assert search_findings(unstable) == "1 of the 3 front cases have an unstable leg, none missed a waypoint"


def _mariner_result(members):
    from types import SimpleNamespace

    plan = vessels.get("mariner").default_waypoints
    return SimpleNamespace(front_of=lambda: members, front_kind="final-population", cases=members, plan=plan,
                           settings={}, vessel="mariner", strategy="comb", budget=5, seed=1)


def _member(waypoints, dist, classes=("stable",) * 5):
    return Case(waypoints=waypoints, dist=dist, unstable=12.7, leg_counts=(1,) * 5, leg_classes=classes,
                switch_times=(), switch_positions=(), reached_all="missing" not in classes, diverged=False)


def test_the_search_picture_labels_each_move_and_zooms_on_each_moved_waypoint():
    # the finding: a move of a few metres invisible at 12 km, and no offset written anywhere in the PNG
    from pytest_wpgen.evidence.plotting import search_figure

    ship = vessels.get("mariner")
    plan = ship.default_waypoints
    far, near = plan.with_points(3, (3000.0 - 402.0, 8000.0)), plan.with_points(2, (5000.0, 5000.0 + 4.0))
    members = [_member(far, 402.0), _member(near, 4.0)]
    runs = [ship.simulate(m.waypoints, t_final=300.0) for m in members]
    figure = search_figure(_mariner_result(members), ship, trajectories=runs)
    plan_view = figure.axes[0]
    assert "WP4 +402 m" in [t.get_text() for t in plan_view.texts], "a move visible at this scale is labelled"
    assert "WP3 +4.0 m" not in [t.get_text() for t in plan_view.texts], "one of 4 m is labelled in its zoom"
    zoom3, zoom4 = panel(figure, "zoom on WP3"), panel(figure, "zoom on WP4")
    assert "+4 m" in [t.get_text() for t in zoom3.texts]
    assert "+402 m" in [t.get_text() for t in zoom4.texts]
    low, high = zoom3.get_xlim()
    assert high - low < 2000.0, "a close view: the 4 m move and the 400 m switching circle, not the plan"
    assert not [ax for ax in figure.axes if ax.get_title().startswith("zoom on WP2")], "WP2 never moved"
    plt.close(figure)


def test_the_search_picture_explains_a_missed_waypoint():
    # the finding: "missed WP 3" with nothing on how close it came or the distance it had to come within
    from pytest_wpgen.evidence.plotting import search_figure

    ship = vessels.get("mariner")
    moved = ship.default_waypoints.with_points(2, (5100.0, 4950.0))
    classes = ("stable", "missing", "missing", "missing", "missing")
    member = _member(moved, 111.8, classes)
    run = ship.simulate(moved, t_final=600.0)                 # stopped on leg 2: WP3 never reached
    figure = search_figure(_mariner_result([member]), ship, trajectories=[run])
    legend = " ".join(t.get_text() for t in figure.axes[0].get_legend().get_texts())
    assert "missed WP 3,\n    closest" in legend and "(R_switch 400 m)" in legend
    assert "closest approach to the missed waypoint" in legend
    zoom = panel(figure, "zoom on WP3: missed by case #")
    assert any(t.get_text().startswith("closest ") for t in zoom.texts)
    plt.close(figure)


def test_the_simulation_picture_explains_a_missed_waypoint_and_keeps_legends_off_the_data(remus_figure):
    fig, traj = remus_figure                                   # 250 s: WP3 never reached
    plan_view, depth = fig.axes[0], fig.axes[1]
    legend = [t.get_text() for t in plan_view.get_legend().get_texts()]
    assert any(text.startswith("closest approach to WP3: ") for text in legend), legend
    assert "missed WP 3 (closest " in fig._suptitle.get_text()
    fig.canvas.draw()
    for ax in (plan_view, depth):                              # the finding: the depth legend over the dive
        box, frame = ax.get_legend().get_window_extent(), ax.get_window_extent()
        assert box.y1 <= frame.y0, f"{ax.get_ylabel()}: the legend overlaps the data"
