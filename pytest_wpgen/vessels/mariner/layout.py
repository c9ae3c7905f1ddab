"""What the Mariner's closed loop carries from step to step and what it logs (one row per variable).

The carried state, one column per lane of a (N_CARRY, L) float64 array (:mod:`..kernel.lockstep`):
the model state ``x`` (7, :mod:`.model`), the EKF prediction ``x_prd`` (5) and covariance ``P_prd``
(5x5, row-major), the EKF estimate ``x_hat`` (5: x, y in m, U in m/s, chi in rad, omega_chi in
rad/s), then ``k`` (active waypoint), ``count`` (EKF decimation counter, the same in every lane),
``chi_d``, ``omega_chi_d`` (LOS observer, rad, rad/s), ``e_int`` (course-error integral, rad s),
``delta_c`` (low-passed rudder command, rad), the active leg's cached geometry (``C_LEG_*``,
refreshed at each switch), the step's GNSS fix (m), and EKF scratch rows.
"""

from __future__ import annotations

from ..kernel.logs import ROW_SIGNALS, LaneLayout

__all__ = ["SIGNALS", "N_ROWS", "N_STATE", "N_CARRY", "LEAN", "LAYOUT"]


# Log rows after the shared Trajectory rows (``base.ROW_*``): the vessel's own signals.
SIGNALS = ("u_perturbation", "rudder", "rudder_command", "chi_ref", "chi_d", "omega_chi_d",
            "U_hat", "chi_hat", "omega_chi_hat")
N_ROWS = ROW_SIGNALS + len(SIGNALS)
N_STATE = 7

# Carried state, one column per lane (see the module docstring and :mod:`.lockstep`).
C_X = 0
C_X_PRD = C_X + N_STATE
C_P_PRD = C_X_PRD + 5
C_X_HAT = C_P_PRD + 25
C_K = C_X_HAT + 5
C_COUNT = C_K + 1
C_CHI_D = C_K + 2
C_OMEGA_CHI_D = C_K + 3
C_E_INT = C_K + 4
C_DELTA_C = C_K + 5
C_LEG_K = C_K + 6             # the active leg's geometry, cached at each switch
C_LEG_X = C_LEG_K + 1
C_LEG_Y = C_LEG_K + 2
C_LEG_COS = C_LEG_K + 3
C_LEG_SIN = C_LEG_K + 4
C_LEG_LENGTH = C_LEG_K + 5
C_LEG_ANGLE = C_LEG_K + 6
C_MEAS_X = C_LEG_K + 7        # the GNSS fix of the step, for the EKF
C_MEAS_Y = C_MEAS_X + 1
C_GAIN = C_MEAS_X + 2         # EKF scratch: gain (5x2), Ad P_hat (5x5), P_hat (5x5)
C_TMP = C_GAIN + 10
C_P_HAT = C_TMP + 25
N_CARRY = C_P_HAT + 25

#: rows of the lean log (:data:`.logs.LEAN_NAMES`)
LEAN = ("x", "y", "yaw", "surge", "sway")

#: the layout as the lockstep skeleton and the vessel class read it
LAYOUT = LaneLayout(n_state=N_STATE, n_carry=N_CARRY, row_k=C_K, signals=SIGNALS, lean=LEAN)
