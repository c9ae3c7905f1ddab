"""The layouts of what the compiled closed loops log, written once for every vessel, and the
:class:`LaneLayout` by which each vessel declares its own rows.

Full log (``simulate()``, recordings, oracles): a float64 array ``(K, n_rows, L)`` — sample
``i``, row ``r``, lane ``b`` (``L`` the kernel's lane capacity, :mod:`.lockstep`) — whose first 14 rows are the :class:`~.base.Trajectory`
fields (``ROW_*`` below); a vessel's own signals follow from :data:`ROW_SIGNALS` in the
order of its ``LaneLayout.signals``.  Sample ``i`` is the state *before* step ``i`` with the
commands of that step (the MSS logging convention).

Lean log (the search): a float64 array ``(K, n_lean, L)`` holding only what the
objectives and the path classification read, rows named by the vessel's ``LaneLayout.lean``, a
sub-sequence of :data:`LEAN_NAMES` (a ship has no depth, roll or pitch; those read as
zeros).

Both come with ``legs`` ``(K, L)`` int16: the active waypoint index used for the
sample's command (``k``; the leg is ``k`` while ``k < N - 1``).

A step writes a sample's Trajectory rows (or its whole lean row, when the vessel's lean log
holds every :data:`LEAN_NAMES` row, as the AUVs' do) with :func:`log_trajectory`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .intrinsics import lane_function
from .jit import compiled

__all__ = ["ROW_POSITION", "ROW_ATTITUDE", "ROW_VELOCITY", "ROW_Y_E", "ROW_Z_E", "ROW_SIGNALS", "N_TRAJECTORY_ROWS",
           "LEAN_NAMES", "LEG_DTYPE", "LaneLayout", "lean_rows", "log_trajectory"]

ROW_POSITION = 0       # x, y, z (m, NED)
ROW_ATTITUDE = 3       # roll, pitch, yaw (rad)
ROW_VELOCITY = 6       # u, v, w (m/s), p, q, r (rad/s)
ROW_Y_E = 12           # cross-track error (m)
ROW_Z_E = 13           # vertical-track error (m)
ROW_SIGNALS = 14       # first vessel-specific row
N_TRAJECTORY_ROWS = ROW_SIGNALS

#: What a lean log may hold, in this order: NED position (m), roll, pitch, yaw (rad),
#: full surge and sway speeds (m/s).
LEAN_NAMES = ("x", "y", "z", "roll", "pitch", "yaw", "surge", "sway")

#: dtype of the per-sample active waypoint index
LEG_DTYPE = np.int16


def lean_rows(names: tuple[str, ...]) -> dict[str, int]:
    """``{name: row}`` of a vessel's lean layout; ``ValueError`` for a name not in :data:`LEAN_NAMES`
    or out of order."""
    unknown = [n for n in names if n not in LEAN_NAMES]
    if unknown:
        raise ValueError(f"unknown lean-log rows {unknown}; known: {LEAN_NAMES}")
    if list(names) != sorted(names, key=LEAN_NAMES.index):
        raise ValueError(f"lean-log rows must follow the order of LEAN_NAMES; got {names}")
    return {name: j for j, name in enumerate(names)}


@dataclass(frozen=True)
class LaneLayout:
    """Where a lockstep vessel keeps what, as the skeleton (:mod:`.lockstep`) and
    :class:`~pytest_wpgen.vessels.Vessel` read it; each vessel's ``layout`` module defines its own.

    Carried state (``carry`` (n_carry, L)): rows ``0 .. n_state - 1`` are the vessel state (checked
    for finiteness after every step), row ``row_k`` the active waypoint index ``k`` (as a float).
    Logs: ``signals`` names the full log's vessel-specific rows from :data:`ROW_SIGNALS` on, ``lean``
    the lean log's rows (a sub-sequence of :data:`LEAN_NAMES`).
    """

    n_state: int
    n_carry: int
    row_k: int
    signals: tuple[str, ...]
    lean: tuple[str, ...]

    @property
    def n_rows(self) -> int:
        """Rows of the full log: the shared :data:`N_TRAJECTORY_ROWS`, then ``signals``."""
        return ROW_SIGNALS + len(self.signals)


@compiled
def log_trajectory(log, i, b, lean, position, attitude, velocity, y_e, z_e):
    """Sample ``i`` of lane ``b``: the Trajectory rows ``ROW_*`` of the full log, or (``lean``) the
    lean row of a vessel whose lean log holds every :data:`LEAN_NAMES` row, in that order.

    ``position`` (x, y, z) m, NED; ``attitude`` (roll, pitch, yaw) rad; ``velocity`` (u, v, w)
    m/s and (p, q, r) rad/s, BODY; ``y_e``, ``z_e`` the cross- and vertical-track errors (m).
    Inlined by LLVM into the lane loop (:func:`.intrinsics.lane_function`).
    """
    lane_function()
    if lean:
        log[i, 0, b] = position[0]
        log[i, 1, b] = position[1]
        log[i, 2, b] = position[2]
        log[i, 3, b] = attitude[0]
        log[i, 4, b] = attitude[1]
        log[i, 5, b] = attitude[2]
        log[i, 6, b] = velocity[0]
        log[i, 7, b] = velocity[1]
    else:
        log[i, ROW_POSITION, b] = position[0]
        log[i, ROW_POSITION + 1, b] = position[1]
        log[i, ROW_POSITION + 2, b] = position[2]
        log[i, ROW_ATTITUDE, b] = attitude[0]
        log[i, ROW_ATTITUDE + 1, b] = attitude[1]
        log[i, ROW_ATTITUDE + 2, b] = attitude[2]
        log[i, ROW_VELOCITY, b] = velocity[0]
        log[i, ROW_VELOCITY + 1, b] = velocity[1]
        log[i, ROW_VELOCITY + 2, b] = velocity[2]
        log[i, ROW_VELOCITY + 3, b] = velocity[3]
        log[i, ROW_VELOCITY + 4, b] = velocity[4]
        log[i, ROW_VELOCITY + 5, b] = velocity[5]
        log[i, ROW_Y_E, b] = y_e
        log[i, ROW_Z_E, b] = z_e
