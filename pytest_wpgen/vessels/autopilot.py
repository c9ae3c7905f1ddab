"""Shared autopilots, reference models and state estimators (compiled).

MSS's ``refModel``, ``integralSMCheading`` and ``EKF_5states`` keep their memory in
``persistent`` variables; here every state is an explicit argument and result.
Angles in rad, rates in rad/s, positions in m (NED), speeds in m/s.
"""

from __future__ import annotations

import math

from numba import njit

from .gnc import sign, ssa


@njit(cache=True)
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


@njit(cache=True)
def pid_course(chi_hat, omega_chi_hat, chi_d, omega_chi_d, e_int, k_nomoto, kp, td, ti):
    """PID course autopilot with course-rate feedforward (SIMmariner, LOS mode).

    ``delta = omega_chi_d / K - Kp (e + Td (omega_chi_hat - omega_chi_d) + e_int / Ti)``
    with ``e = ssa(chi_hat - chi_d)``.  Returns ``(delta_pid, e)``; the caller
    integrates ``e_int += h e`` after the plant step, as MSS does.
    """
    e = ssa(chi_hat - chi_d)
    delta = omega_chi_d / k_nomoto - kp * (e + td * (omega_chi_hat - omega_chi_d) + e_int / ti)
    return delta, e


@njit(cache=True)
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


@njit(cache=True)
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
    ``work`` is a (3, 5, 5) scratch array.  Returns the next ``count``.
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
        ikc = work[1]           # I - K C
        for i in range(5):
            for j in range(5):
                ikc[i, j] = (1.0 if i == j else 0.0)
            ikc[i, 0] -= gain[i, 0]
            ikc[i, 1] -= gain[i, 1]
        tmp = work[2]
        # P_hat = IKC P IKC' + K Rd K'
        for i in range(5):
            for j in range(5):
                acc = 0.0
                for m in range(5):
                    acc += ikc[i, m] * p_prd[m, j]
                tmp[i, j] = acc
        for i in range(5):
            for j in range(5):
                acc = 0.0
                for m in range(5):
                    acc += tmp[i, m] * ikc[j, m]
                krk = (gain[i, 0] * (r_d[0, 0] * gain[j, 0] + r_d[0, 1] * gain[j, 1])
                       + gain[i, 1] * (r_d[1, 0] * gain[j, 0] + r_d[1, 1] * gain[j, 1]))
                p_hat[i, j] = acc + krk
        eps_x = pos_x - x_prd[0]
        eps_y = pos_y - x_prd[1]
        for i in range(5):
            x_hat[i] = x_prd[i] + gain[i, 0] * eps_x + gain[i, 1] * eps_y
        count = z_decim
    else:
        for i in range(5):
            x_hat[i] = x_prd[i]
            for j in range(5):
                p_hat[i, j] = p_prd[i, j]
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
    # Ad = I + h A
    ad = work[0]
    for i in range(5):
        for j in range(5):
            ad[i, j] = (1.0 if i == j else 0.0)
    ad[0, 2] = h * cchi
    ad[0, 3] = -h * u_sog * schi
    ad[1, 2] = h * schi
    ad[1, 3] = h * u_sog * cchi
    ad[2, 2] = 1.0 - h * alpha_1
    ad[3, 4] = h
    ad[4, 4] = 1.0 - h * alpha_2
    tmp = work[1]
    for i in range(5):
        for j in range(5):
            acc = 0.0
            for m in range(5):
                acc += ad[i, m] * p_hat[m, j]
            tmp[i, j] = acc
    for i in range(5):
        for j in range(5):
            acc = 0.0
            for m in range(5):
                acc += tmp[i, m] * ad[j, m]
            p_prd[i, j] = acc
    # + Ed Qd Ed', Ed = h [0 0; 0 0; 1 0; 0 0; 0 1]
    h2 = h * h
    p_prd[2, 2] += h2 * q_d[0, 0]
    p_prd[2, 4] += h2 * q_d[0, 1]
    p_prd[4, 2] += h2 * q_d[1, 0]
    p_prd[4, 4] += h2 * q_d[1, 1]
    return count
