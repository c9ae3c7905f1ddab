"""What the Remus 100's closed loop carries from step to step and what it logs (one row per variable).

Carried state (``C_*``, rows of a (N_CARRY, L) float64 array, one column per lane): the 13
states ``nu`` (m/s, rad/s), ``p`` (m, NED), ``quat`` (BODY to NED); then, from ``C_TRACK``, the
ALOS-3D track state of :mod:`..gnc.track` (the active waypoint ``k``, the crab-angle estimates,
the LOS observers ``theta_d, q_d, psi_d, r_d`` and the active leg, cached when the lane
switches); then the integrators ``psi_int`` (SMC) and ``theta_int`` (pitch PID), the propeller
command ``n_p`` (RPM), the current ``V_c`` (m/s) and ``beta_Vc`` (rad).
"""

from __future__ import annotations

from ..gnc.track import N_TRACK, TRACK_K
from ..kernel.logs import ROW_SIGNALS

__all__ = ["SIGNALS", "N_ROWS", "LEAN", "N_STATE", "N_CARRY"]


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
C_TRACK = N_STATE         # N_TRACK rows: the ALOS-3D track state (..gnc.track, offsets TRACK_*)
C_K = C_TRACK + TRACK_K   # the active waypoint index k (the lockstep loop's row_k)
C_PSI_INT = C_TRACK + N_TRACK   # SMC yaw integrator (rad s)
C_THETA_INT = C_PSI_INT + 1     # pitch PID integrator (rad s)
C_N_P = C_PSI_INT + 2           # propeller command (RPM)
C_V_C = C_PSI_INT + 3           # current speed (m/s) and direction (rad)
C_BETA_C = C_PSI_INT + 4
N_CARRY = C_PSI_INT + 5
