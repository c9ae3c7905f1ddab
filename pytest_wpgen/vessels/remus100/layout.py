"""What the Remus 100's closed loop carries from step to step and what it logs (one row per variable).

Carried state (``C_*``, rows of a (N_CARRY, L) float64 array, one column per lane): the 13
states ``nu`` (m/s, rad/s), ``p`` (m, NED), ``quat`` (BODY to NED), then ``k`` (active
waypoint), the crab-angle estimates ``alpha_hat``, ``beta_hat`` (rad), the LOS observers
``theta_d, q_d, psi_d, r_d``, the integrators ``psi_int`` (SMC) and ``theta_int`` (pitch PID),
the propeller command ``n_p`` (RPM), the current ``V_c`` (m/s), ``beta_Vc`` (rad), and the active
leg as ALOS3D reads it (waypoint ``k``, the point it heads for, azimuth and elevation with
their cosines and sines), cached when the lane switches.
"""

from __future__ import annotations

from ..kernel.logs import ROW_SIGNALS, LaneLayout

__all__ = ["SIGNALS", "N_ROWS", "LEAN", "N_STATE", "N_CARRY", "LAYOUT"]


# Log rows after the shared Trajectory rows (``base.ROW_*`` (attitude from the quaternion)): the vessel's own signals.
SIGNALS = (
    "delta_r",      # rudder command ui(1) (rad)
    "delta_s",      # stern-plane command ui(2) = -(pitch PID output) (rad)
    "n",            # propeller command (RPM)
    "theta_d",      # pitch reference after this step's observer update (rad)
    "q_d",          # its rate (rad/s)
    "psi_d",        # yaw reference after this step's observer update (rad)
    "r_d",          # its rate, saturated (rad/s)
    "psi_ref",      # ALOS yaw command (rad)
    "theta_ref",    # ALOS pitch command (rad)
    "alpha_c_hat",  # vertical crab-angle estimate used this step (rad)
    "beta_c_hat",   # horizontal crab-angle estimate used this step (rad)
    "Vc",           # current speed (m/s)
    "betaVc",       # current direction (rad)
    "U",            # speed sqrt(u^2 + v^2 + w^2) (m/s)
    "q_eta", "q_eps1", "q_eps2", "q_eps3",   # attitude quaternion
)
N_ROWS = ROW_SIGNALS + len(SIGNALS)
#: the lean log (the search): position, attitude, surge and sway speeds
LEAN = ("x", "y", "z", "roll", "pitch", "yaw", "surge", "sway")
N_STATE = 13
# Carried state, one row per variable, one column per lane (see the module docstring).
C_NU = 0                  # u v w p q r
C_POS = 6                 # x y z
C_QUAT = 9                # eta eps1 eps2 eps3
C_K = 13
C_ALPHA_HAT = 14
C_BETA_HAT = 15
C_THETA_D = 16
C_Q_D = 17
C_PSI_D = 18
C_R_D = 19
C_PSI_INT = 20
C_THETA_INT = 21
C_N_P = 22
C_V_C = 23
C_BETA_C = 24
# the active leg as ALOS3D reads it, cached when the lane switches (for waypoint C_LEG_K)
C_LEG_K = 25
C_LEG_X = 26              # waypoint k (m, NED)
C_LEG_Y = 27
C_LEG_Z = 28
C_NEXT_X = 29             # the point the leg heads for: waypoint k + 1, or far along the last leg
C_NEXT_Y = 30
C_NEXT_Z = 31
C_PI_H = 32               # leg azimuth and elevation (rad)
C_PI_V = 33
C_COS_H = 34
C_SIN_H = 35
C_COS_V = 36
C_SIN_V = 37
C_HAS_NEXT = 38           # 1.0 while k < N - 1 (a switch is possible), else 0.0
N_CARRY = 39

#: the layout as the lockstep skeleton and the vessel class read it
LAYOUT = LaneLayout(n_state=N_STATE, n_carry=N_CARRY, row_k=C_K, signals=SIGNALS, lean=LEAN)
