"""Access to the MSS reference runs (trajectories of the real MSS under GNU Octave).

The folder is, in order: ``$WPGEN_MSS_REFERENCE``; the team's shared folder
``<repo>/../shared/reference/mss`` when it exists (it may hold more runs); else the
copy vendored in ``tests/data/mss`` (CSV gzipped, JSON and FACTS.md as given), so
that a fresh clone checks fidelity too.
"""

from __future__ import annotations

import csv
import gzip
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

_SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "mss"
_VENDORED = Path(__file__).resolve().parent / "data" / "mss"
REFERENCE_DIR = Path(os.environ.get("WPGEN_MSS_REFERENCE") or (_SHARED if _SHARED.is_dir() else _VENDORED))


@dataclass(frozen=True)
class ReferenceRun:
    """One MSS run: its settings (JSON) and its 1 Hz log (CSV columns by name)."""

    name: str
    meta: dict
    columns: dict[str, np.ndarray]

    @property
    def waypoints(self) -> np.ndarray:
        wp = self.meta["waypoints"]
        keys = ("x", "y", "z") if "z" in wp else ("x", "y")
        return np.column_stack([wp[k] for k in keys]).astype(float)

    @property
    def switch_times(self) -> np.ndarray:
        return np.array([event["t"] for event in self.meta["waypoint_switch_events"]])

    @property
    def t_final(self) -> float:
        return float(self.meta["T_final"])


def reference_names(vessel: str) -> list[str]:
    """Names of the reference runs of ``vessel`` (empty when the folder is absent)."""
    if not REFERENCE_DIR.is_dir():
        return []
    return sorted(p.stem for p in REFERENCE_DIR.glob(f"{vessel}_*.json"))


def load_reference(name: str) -> ReferenceRun:
    if not REFERENCE_DIR.is_dir():   # a golden test never skips: fidelity is the point
        raise FileNotFoundError(f"MSS reference folder not found at {REFERENCE_DIR} (WPGEN_MSS_REFERENCE?)")
    meta = json.loads((REFERENCE_DIR / f"{name}.json").read_text())
    csv_path = REFERENCE_DIR / f"{name}.csv"
    opener = open if csv_path.exists() else gzip.open
    if not csv_path.exists():
        csv_path = csv_path.with_suffix(".csv.gz")
    with opener(csv_path, "rt", newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        data = np.array([[float(v) for v in row] for row in reader])
    return ReferenceRun(name, meta, {h: data[:, j] for j, h in enumerate(header)})


def sample_at(values: np.ndarray, t_model: np.ndarray, t_ref: np.ndarray) -> np.ndarray:
    """The model samples at the reference times (both on the same h grid)."""
    h = t_model[1] - t_model[0]
    index = np.rint(t_ref / h).astype(int)
    return values[index]


#: The fidelity tolerances of every vessel (stated once; never widened).
HORIZONTAL_TOLERANCE_M = 1.0
DEPTH_TOLERANCE_M = 0.5
SWITCH_TOLERANCE_S = 1.0


def assert_reproduces(traj, ref: ReferenceRun) -> None:
    """``traj`` (a full-length run over ``ref``'s plan) meets the tolerances against MSS.

    Horizontal position within 1 m and (AUVs) depth within 0.5 m at every 1 Hz
    reference row; the same number of waypoint switches, each within 1 s of MSS's;
    the same final verdict on the last waypoint; no divergence.
    """
    t_ref = ref.columns["t"]
    assert traj.t[-1] == pytest.approx(t_ref[-1])
    north, east, down = (sample_at(traj.position[:, j], traj.t, t_ref) for j in range(3))
    horizontal = np.hypot(north - ref.columns["x_north"], east - ref.columns["y_east"])
    assert horizontal.max() <= HORIZONTAL_TOLERANCE_M, \
        f"max horizontal error {horizontal.max():.3g} m at t = {t_ref[horizontal.argmax()]} s"
    if "z_down" in ref.columns:
        depth = np.abs(down - ref.columns["z_down"])
        assert depth.max() <= DEPTH_TOLERANCE_M, \
            f"max depth error {depth.max():.3g} m at t = {t_ref[depth.argmax()]} s"
    assert len(traj.switch_times) == len(ref.switch_times)
    np.testing.assert_allclose(traj.switch_times, ref.switch_times, atol=SWITCH_TOLERANCE_S)
    assert traj.reached_all == ref.meta["summary"]["reached_last_waypoint_switch"]
    assert not traj.diverged


def assert_signals_match(traj, ref: ReferenceRun, pairs, tolerance: float = 1e-6) -> None:
    """Each ``{reference column: our full-rate signal}`` equals MSS's at the 1 Hz rows (to rounding)."""
    t_ref = ref.columns["t"]
    for column, ours in pairs.items():
        np.testing.assert_allclose(sample_at(ours, traj.t, t_ref), ref.columns[column],
                                   rtol=tolerance, atol=tolerance, err_msg=column)


def assert_legs_match(traj, ref: ReferenceRun) -> None:
    """The active leg of every 1 Hz row is MSS's (``wp_k_used``: 1-based, n = beyond the last leg)."""
    k_used = ref.columns["wp_k_used"].astype(int)
    expected = np.where(k_used < len(ref.waypoints), k_used - 1, -1)
    np.testing.assert_array_equal(sample_at(traj.leg, traj.t, ref.columns["t"]), expected)
