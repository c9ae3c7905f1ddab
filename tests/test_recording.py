"""Rerun recordings: readable files with the plan, the path, time series and a summary."""

from __future__ import annotations

import pytest
from rerun.chunk import RrdReader

from pytest_wpgen import vessels
from pytest_wpgen.recording import RecordingError, safe_file_stem, write_recording


def test_a_recording_reads_back_with_every_entity(tmp_path):
    ship = vessels.get("mariner")
    traj = ship.simulate(t_final=600.0)
    path = write_recording(tmp_path / "sub" / "case.rrd", traj, plan=ship.default_waypoints,
                           leg_classes=("stable", "unstable", "missing", "missing", "missing"), summary="# case")
    reader = RrdReader(str(path))
    (entry,) = reader.recordings()
    assert entry.application_id == "pytest_wpgen"
    schema = str(reader.store().schema())
    for entity in ("/world/plan", "/world/waypoints", "/world/path/leg_0", "/world/path/leg_1",
                   "/attitude/roll", "/attitude/yaw", "/tracking/cross_track", "/summary"):
        assert entity in schema
    assert reader.blueprints(), "a default blueprint is stored"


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
