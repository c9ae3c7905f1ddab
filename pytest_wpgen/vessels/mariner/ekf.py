"""The Mariner's 5-state EKF (MSS ``EKF_5states``): speed and course over ground from GNSS positions.

``x = [x, y, U, chi, omega_chi]`` (m, m, m/s, rad, rad/s) with Singer models of the speed and the
course rate; the corrector runs every ``gnss_decimation``-th step, the predictor every step.
Each function works on one lane ``b`` of the carried state (:mod:`.layout`) and is inlined by
LLVM into the lane loops of :mod:`.step` (:func:`..kernel.intrinsics.lane_function`).
"""

from __future__ import annotations

from ..kernel import vecmath as vm
from ..kernel.intrinsics import lane_function
from ..kernel.jit import compiled
from .layout import C_GAIN, C_MEAS_X, C_MEAS_Y, C_P_HAT, C_P_PRD, C_TMP, C_X_HAT, C_X_PRD

__all__ = ["ekf_gain", "ekf_joseph_row", "ekf_predict"]


@compiled
def ekf_gain(carry, b, r):
    """EKF corrector, part 1 (MSS ``EKF_5states``) on lane ``b``:
    the Kalman gain (rows ``C_GAIN``, 5x2) and the corrected estimate ``x_hat`` from the GNSS
    fix saved in ``C_MEAS_X``/``C_MEAS_Y``; ``Rd = r I2``."""
    lane_function()
    s00 = carry[C_P_PRD + 0, b] + r
    s01 = carry[C_P_PRD + 1, b]
    s10 = carry[C_P_PRD + 5, b]
    s11 = carry[C_P_PRD + 6, b] + r
    det = s00 * s11 - s01 * s10
    i00 = s11 / det
    i01 = -s01 / det
    i10 = -s10 / det
    i11 = s00 / det
    eps_x = carry[C_MEAS_X, b] - carry[C_X_PRD, b]
    eps_y = carry[C_MEAS_Y, b] - carry[C_X_PRD + 1, b]
    for i in range(5):
        pi0 = carry[C_P_PRD + 5 * i, b]
        pi1 = carry[C_P_PRD + 5 * i + 1, b]
        g0 = pi0 * i00 + pi1 * i10
        g1 = pi0 * i01 + pi1 * i11
        carry[C_GAIN + 2 * i, b] = g0
        carry[C_GAIN + 2 * i + 1, b] = g1
        carry[C_X_HAT + i, b] = carry[C_X_PRD + i, b] + g0 * eps_x + g1 * eps_y


@compiled
def ekf_joseph_row(carry, b, i, r):
    """EKF corrector, part 2, on lane ``b``: row ``i`` of the Joseph-form covariance
    ``P_hat = (I - K C) P (I - K C)' + K Rd K'`` (rows ``C_P_HAT``), ``C = [I2 0]``."""
    lane_function()
    gi0 = carry[C_GAIN + 2 * i, b]
    gi1 = carry[C_GAIN + 2 * i + 1, b]
    # row i of (I - K C) P: P[i] - K[i, 0] P[0] - K[i, 1] P[1]
    ti0 = carry[C_P_PRD + 5 * i, b] - gi0 * carry[C_P_PRD, b] - gi1 * carry[C_P_PRD + 5, b]
    ti1 = carry[C_P_PRD + 5 * i + 1, b] - gi0 * carry[C_P_PRD + 1, b] - gi1 * carry[C_P_PRD + 6, b]
    for j in range(5):
        tij = carry[C_P_PRD + 5 * i + j, b] - gi0 * carry[C_P_PRD + j, b] - gi1 * carry[C_P_PRD + 5 + j, b]
        gj0 = carry[C_GAIN + 2 * j, b]
        gj1 = carry[C_GAIN + 2 * j + 1, b]
        krk = gi0 * (r * gj0 + 0.0 * gj1) + gi1 * (0.0 * gj0 + r * gj1)
        carry[C_P_HAT + 5 * i + j, b] = (tij - gj0 * ti0 - gj1 * ti1) + krk


@compiled
def ekf_predict(carry, b, src, h, q, alpha_1, alpha_2):
    """EKF predictor on lane ``b``: ``x_prd = x_hat + h f(x_hat)``, ``P_prd = Ad P Ad' + Ed Qd Ed'``
    with ``P`` the rows from ``src`` (``C_P_HAT`` after a correction, else ``C_P_PRD`` itself,
    which equals P_hat then); ``Qd = q I2``; ``C_TMP`` rows are scratch."""
    lane_function()
    u_sog = carry[C_X_HAT + 2, b]
    chi = carry[C_X_HAT + 3, b]
    omega = carry[C_X_HAT + 4, b]
    cchi = vm.cos(chi)
    schi = vm.sin(chi)
    carry[C_X_PRD, b] = carry[C_X_HAT, b] + h * u_sog * cchi
    carry[C_X_PRD + 1, b] = carry[C_X_HAT + 1, b] + h * u_sog * schi
    carry[C_X_PRD + 2, b] = u_sog + h * (-alpha_1 * u_sog)
    carry[C_X_PRD + 3, b] = chi + h * omega
    carry[C_X_PRD + 4, b] = omega + h * (-alpha_2 * omega)
    a02 = h * cchi
    a03 = -h * u_sog * schi
    a12 = h * schi
    a13 = h * u_sog * cchi
    a22 = 1.0 - h * alpha_1
    a34 = h
    a44 = 1.0 - h * alpha_2
    for j in range(5):          # Ad P_hat
        p0 = carry[src + j, b]
        p1 = carry[src + 5 + j, b]
        p2 = carry[src + 10 + j, b]
        p3 = carry[src + 15 + j, b]
        p4 = carry[src + 20 + j, b]
        carry[C_TMP + j, b] = p0 + a02 * p2 + a03 * p3
        carry[C_TMP + 5 + j, b] = p1 + a12 * p2 + a13 * p3
        carry[C_TMP + 10 + j, b] = a22 * p2
        carry[C_TMP + 15 + j, b] = p3 + a34 * p4
        carry[C_TMP + 20 + j, b] = a44 * p4
    for i in range(5):          # (Ad P_hat) Ad'
        t0 = carry[C_TMP + 5 * i, b]
        t1 = carry[C_TMP + 5 * i + 1, b]
        t2 = carry[C_TMP + 5 * i + 2, b]
        t3 = carry[C_TMP + 5 * i + 3, b]
        t4 = carry[C_TMP + 5 * i + 4, b]
        carry[C_P_PRD + 5 * i, b] = t0 + a02 * t2 + a03 * t3
        carry[C_P_PRD + 5 * i + 1, b] = t1 + a12 * t2 + a13 * t3
        carry[C_P_PRD + 5 * i + 2, b] = a22 * t2
        carry[C_P_PRD + 5 * i + 3, b] = t3 + a34 * t4
        carry[C_P_PRD + 5 * i + 4, b] = a44 * t4
    h2 = h * h              # + Ed Qd Ed', Ed = h [0 0; 0 0; 1 0; 0 0; 0 1]
    carry[C_P_PRD + 12, b] += h2 * q
    carry[C_P_PRD + 14, b] += h2 * 0.0
    carry[C_P_PRD + 22, b] += h2 * 0.0
    carry[C_P_PRD + 24, b] += h2 * q
