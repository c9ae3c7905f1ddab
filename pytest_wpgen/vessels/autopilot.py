"""Shared autopilots, reference models and state estimators (compiled).

MSS's ``refModel``, ``integralSMCheading`` and ``EKF_5states`` keep their memory in
``persistent`` variables; here every state is an explicit argument and result.
Angles in rad, rates in rad/s, positions in m (NED), speeds in m/s.
"""

from __future__ import annotations

import math

from .jit import compiled

from .gnc import sign, ssa


@compiled
def ref_model(x_d, v_d, a_d, x_ref, v_max, zeta_d, w_d, h, is_angle):
    """Third-order reference model (MSS ``refModel``), one forward-Euler step.

    Returns ``(x_d, v_d, a_d)``; ``|v_d|`` is saturated at ``v_max``; with
    ``is_angle`` the error is wrapped with ``ssa``.
    """
    if is_angle:
        e_x = ssa(x_d - x_ref)
    else:
        e_x = x_d - x_ref
    a_d_dot = -w_d ** 3 * e_x - (2.0 * zeta_d + 1.0) * w_d ** 2 * v_d \
        - (2.0 * zeta_d + 1.0) * w_d * a_d
    x_d_next = x_d + h * v_d
    v_d_next = v_d + h * a_d
    a_d_next = a_d + h * a_d_dot
    if abs(v_d_next) > v_max:
        v_d_next = sign(v_d_next) * v_max
    return x_d_next, v_d_next, a_d_next


@compiled
def pid_course(chi_hat, omega_chi_hat, chi_d, omega_chi_d, e_int, k_nomoto, kp, td, ti):
    """PID course autopilot with course-rate feedforward (SIMmariner, LOS mode).

    ``delta = omega_chi_d / K - Kp (e + Td (omega_chi_hat - omega_chi_d) + e_int / Ti)``
    with ``e = ssa(chi_hat - chi_d)``.  Returns ``(delta_pid, e)``; the caller
    integrates ``e_int += h e`` after the plant step, as MSS does.
    """
    e = ssa(chi_hat - chi_d)
    delta = omega_chi_d / k_nomoto - kp * (e + td * (omega_chi_hat - omega_chi_d) + e_int / ti)
    return delta, e


@compiled
def integral_smc_heading(psi, r, psi_d, r_d, a_d, psi_int,
                         k_d, k_sigma, lam, phi_b, k_nomoto, t_nomoto, h):
    """Integral sliding-mode heading autopilot (MSS ``integralSMCheading``).

    Returns ``(delta, psi_int_next)``: the rudder command (rad) and the updated
    heading-error integral (rad s).  The switching term is ``sign(sigma)``
    outside the boundary layer ``|sigma| > phi_b`` and ``sigma / phi_b`` inside.
    """
    e_psi = ssa(psi - psi_d)
    e_r = r - r_d
    r_r_dot = a_d - 2.0 * lam * e_r - lam ** 2 * e_psi
    r_r = r_d - 2.0 * lam * e_psi - lam ** 2 * psi_int
    sigma = r - r_r
    if abs(sigma / phi_b) > 1.0:
        switching = sign(sigma)
    else:
        switching = sigma / phi_b
    delta = (t_nomoto * r_r_dot + r_r - k_d * sigma - k_sigma * switching) / k_nomoto
    return delta, psi_int + h * e_psi


@compiled
def ekf5_ned(x_prd, p_prd, count, pos_x, pos_y, h, z_decim, q_d, r_d, alpha_1, alpha_2,
             x_hat, p_hat, work):
    """One step of the 5-state SOG/COG EKF in the NED frame (MSS ``EKF_5states``).

    State ``[x, y, U, chi, omega_chi]`` (m, m, m/s, rad, rad/s).  ``x_prd`` (5,) and
    ``p_prd`` (5, 5) are the predicted state and covariance, updated in place to
    the next prediction; ``x_hat``/``p_hat`` receive the corrected estimate of this
    step.  The corrector runs when ``count == 1`` (then ``count`` becomes
    ``z_decim``), otherwise ``count`` counts down: with ``z_decim = 2`` a GNSS fix
    is used every second step.  ``q_d`` (2, 2) and ``r_d`` (2, 2) are the process
    and measurement covariances, ``alpha_1``, ``alpha_2`` the Singer constants.
    ``work`` is a (2, 5, 5) scratch array.  Returns the next ``count``.
    """
    if count == 1:
        # C = [I2 0]: S = P[:2,:2] + Rd, K = P[:, :2] S^-1
        s00 = p_prd[0, 0] + r_d[0, 0]
        s01 = p_prd[0, 1] + r_d[0, 1]
        s10 = p_prd[1, 0] + r_d[1, 0]
        s11 = p_prd[1, 1] + r_d[1, 1]
        det = s00 * s11 - s01 * s10
        i00 = s11 / det
        i01 = -s01 / det
        i10 = -s10 / det
        i11 = s00 / det
        gain = work[0]          # K in columns 0..1
        for i in range(5):
            gain[i, 0] = p_prd[i, 0] * i00 + p_prd[i, 1] * i10
            gain[i, 1] = p_prd[i, 0] * i01 + p_prd[i, 1] * i11
        # Joseph form P_hat = (I - K C) P (I - K C)' + K Rd K'; with C = [I2 0],
        # (I - K C) M subtracts K[:, 0] M[0] + K[:, 1] M[1] from M.
        tmp = work[1]
        for i in range(5):
            for j in range(5):
                tmp[i, j] = p_prd[i, j] - gain[i, 0] * p_prd[0, j] - gain[i, 1] * p_prd[1, j]
        for i in range(5):
            for j in range(5):
                krk = (gain[i, 0] * (r_d[0, 0] * gain[j, 0] + r_d[0, 1] * gain[j, 1])
                       + gain[i, 1] * (r_d[1, 0] * gain[j, 0] + r_d[1, 1] * gain[j, 1]))
                p_hat[i, j] = (tmp[i, j] - gain[j, 0] * tmp[i, 0] - gain[j, 1] * tmp[i, 1]) + krk
        eps_x = pos_x - x_prd[0]
        eps_y = pos_y - x_prd[1]
        for i in range(5):
            x_hat[i] = x_prd[i] + gain[i, 0] * eps_x + gain[i, 1] * eps_y
        count = z_decim
        p_src = p_hat
    else:
        for i in range(5):
            x_hat[i] = x_prd[i]
            for j in range(5):
                p_hat[i, j] = p_prd[i, j]
        p_src = p_prd        # same values; reading p_prd spares a copy in the predictor
        count -= 1

    u_sog = x_hat[2]
    chi = x_hat[3]
    cchi = math.cos(chi)
    schi = math.sin(chi)
    # Predictor: x_prd = x_hat + h f(x_hat)
    x_prd[0] = x_hat[0] + h * u_sog * cchi
    x_prd[1] = x_hat[1] + h * u_sog * schi
    x_prd[2] = x_hat[2] + h * (-alpha_1 * u_sog)
    x_prd[3] = x_hat[3] + h * x_hat[4]
    x_prd[4] = x_hat[4] + h * (-alpha_2 * x_hat[4])
    # P_prd = Ad P_hat Ad' with the sparse Ad = I + h A:
    #   rows 0, 1 mix in rows 2 (speed) and 3 (course); row 3 mixes in row 4.
    a02 = h * cchi
    a03 = -h * u_sog * schi
    a12 = h * schi
    a13 = h * u_sog * cchi
    a22 = 1.0 - h * alpha_1
    a34 = h
    a44 = 1.0 - h * alpha_2
    tmp = work[0]           # Ad P_hat
    for j in range(5):
        tmp[0, j] = p_src[0, j] + a02 * p_src[2, j] + a03 * p_src[3, j]
        tmp[1, j] = p_src[1, j] + a12 * p_src[2, j] + a13 * p_src[3, j]
        tmp[2, j] = a22 * p_src[2, j]
        tmp[3, j] = p_src[3, j] + a34 * p_src[4, j]
        tmp[4, j] = a44 * p_src[4, j]
    for i in range(5):      # (Ad P_hat) Ad'
        p_prd[i, 0] = tmp[i, 0] + a02 * tmp[i, 2] + a03 * tmp[i, 3]
        p_prd[i, 1] = tmp[i, 1] + a12 * tmp[i, 2] + a13 * tmp[i, 3]
        p_prd[i, 2] = a22 * tmp[i, 2]
        p_prd[i, 3] = tmp[i, 3] + a34 * tmp[i, 4]
        p_prd[i, 4] = a44 * tmp[i, 4]
    # + Ed Qd Ed', Ed = h [0 0; 0 0; 1 0; 0 0; 0 1]
    h2 = h * h
    p_prd[2, 2] += h2 * q_d[0, 0]
    p_prd[2, 4] += h2 * q_d[0, 1]
    p_prd[4, 2] += h2 * q_d[1, 0]
    p_prd[4, 4] += h2 * q_d[1, 1]
    return count
