"""What the NPS AUV's closed loop carries from step to step and what it logs.

Carried state, one column per lane (``carry`` (N_CARRY, B)): the 17 model states (:mod:`.model`),
then the guidance, observer, PID and current states, then the cached geometry of the active leg
(refreshed only when the lane switches waypoint); the noise is three draws per step and lane.
"""

from __future__ import annotations

from ..kernel.logs import ROW_SIGNALS, LaneLayout
from .model import N_STATE

__all__ = ["N_CARRY", "SIGNALS", "N_ROWS", "LEAN", "N_NOISE", "LAYOUT"]


# Carried state, one column per lane (``carry`` (N_CARRY, B)): the 17 model states,
# then the guidance, observer, PID and current states, then the cached geometry of the
# active leg (refreshed only when the lane switches waypoint).
C_K = N_STATE                  # active waypoint index k (as a float)
C_ALPHA_HAT = C_K + 1         # ALOS crab-angle estimates (rad)
C_BETA_HAT = C_K + 2
C_THETA_D = C_K + 3           # LOS observers: theta_d (rad), q_d (rad/s), psi_d (rad), r_d (rad/s)
C_Q_D = C_K + 4
C_PSI_D = C_K + 5
C_R_D = C_K + 6
C_THETA_INT = C_K + 7         # PID integrators (rad s)
C_PSI_INT = C_K + 8
C_V_C = C_K + 9               # current: speed (m/s), direction (rad), heave (m/s)
C_BETA_C = C_K + 10
C_W_C = C_K + 11
C_LEG = C_K + 12              # the active leg, from :func:`.guidance.alos_3d_leg`:
C_X_K, C_Y_K, C_Z_K, C_X_NEXT, C_Y_NEXT, C_Z_NEXT = range(C_LEG, C_LEG + 6)       # m, NED
C_PI_H, C_PI_V, C_COS_H, C_SIN_H, C_COS_V, C_SIN_V = range(C_LEG + 6, C_LEG + 12)   # rad
C_CAN_SWITCH = C_LEG + 12     # 1.0 while a next waypoint exists (k < N - 1), else 0.0
C_LEG_K = C_LEG + 13          # the k the cached leg belongs to
N_CARRY = C_LEG + 14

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

#: the layout as the lockstep skeleton and the vessel class read it
LAYOUT = LaneLayout(n_state=N_STATE, n_carry=N_CARRY, row_k=C_K, signals=SIGNALS, lean=LEAN)
