"""What the NPS AUV's closed loop carries from step to step and what it logs.

Carried state, one column per lane (``carry`` (N_CARRY, B)): the 17 model states (:mod:`.model`),
then, from ``C_TRACK``, the ALOS-3D track state of :mod:`..gnc.track` (the active waypoint, the
crab-angle estimates, the LOS observers and the cached geometry of the active leg, refreshed only
when the lane switches waypoint), then the PID and current states; the noise is three draws per
step and lane.
"""

from __future__ import annotations

from ..gnc.track import N_TRACK, TRACK_K
from ..kernel.logs import ROW_SIGNALS
from .model import N_STATE

__all__ = ["N_CARRY", "SIGNALS", "N_ROWS", "LEAN", "N_NOISE"]


# Carried state, one column per lane (``carry`` (N_CARRY, B)): the 17 model states, the track
# state, then the PID and current states.
C_TRACK = N_STATE              # N_TRACK rows: the ALOS-3D track state (..gnc.track, offsets TRACK_*)
C_K = C_TRACK + TRACK_K        # active waypoint index k (as a float; the lockstep loop's row_k)
C_THETA_INT = C_TRACK + N_TRACK   # PID integrators (rad s)
C_PSI_INT = C_THETA_INT + 1
C_V_C = C_THETA_INT + 2        # current: speed (m/s), direction (rad), heave (m/s)
C_BETA_C = C_THETA_INT + 3
C_W_C = C_THETA_INT + 4
N_CARRY = C_THETA_INT + 5

# Log rows after the shared Trajectory rows (``logs.ROW_*``): the vessel's own signals.
SIGNALS = (
    "delta_r", "delta_s", "delta_bp", "delta_bs", "n",                      # actual (rad, RPM)
    "delta_r_cmd", "delta_s_cmd", "delta_bp_cmd", "delta_bs_cmd", "n_cmd",  # commanded
    "theta_d", "q_d", "psi_d", "r_d", "psi_ref", "theta_ref",
    "alpha_c_hat", "beta_c_hat", "tau_pitch", "tau_yaw", "V_c", "beta_c", "w_c",
)
ROW_ACTUAL = ROW_SIGNALS
ROW_COMMAND = ROW_SIGNALS + 5
ROW_REFERENCES = ROW_SIGNALS + 10
ROW_CURRENT = ROW_SIGNALS + 20
N_ROWS = ROW_SIGNALS + len(SIGNALS)
#: the lean log (the search): position, attitude, surge and sway (LEAN_NAMES order)
LEAN = ("x", "y", "z", "roll", "pitch", "yaw", "surge", "sway")

N_NOISE = 3                    # draws per step: beta_c, V_c, w_c (MSS's order)
