"""The equations of motion of the NPS AUV (MSS ``npsauv.m``; Healey & Lienard 1993).

The 5.3 m, 5443 kg vehicle with a rudder, a stern plane, two bow planes and one
propeller.  The model state ``x`` (17,) is::

    x[0:6]    nu    = [u, v, w, p, q, r]      BODY velocities (m/s, rad/s)
    x[6:9]          = [x_n, y_n, z_n]         NED position (m, z down)
    x[9:12]         = [phi, theta, psi]       zyx Euler angles (rad, not wrapped)
    x[12:16]        = [delta_r, delta_s, delta_bp, delta_bs]   actual fin angles (rad)
    x[16]           = n                        actual propeller speed (RPM)

and the input ``u_com`` (5,) holds the commanded fin angles (rad) and propeller
speed (RPM) in the same order.  The ocean current is ``V_c`` (m/s) from the
direction ``beta_c`` (rad, NED) plus a heave current ``w_c`` (m/s) in BODY.

Equations (``npsauv.m``, prime system of Fossen 2021 app. D.2 with
``r_k = rho/2 L^k``)::

    nu_dot  = nu_c_dot + M^-1 (tau_control + tau_hydrodynamic + tau_crossflow - g(eta))
    eta_dot = J(eta) nu
    u_dot   = (u_com - sat(u_actual)) / T_actuator

with the mass matrix ``M = M_RB + M_A`` constant, so ``M^-1`` is computed once
(MSS solves ``M \\ tau`` at every call).  The force expressions keep MSS's
grouping and order; where a division by a constant or a repeated trigonometric
call could be saved cheaply it is (``1/T_actuator``, ``1/cos(theta)``,
``cos(beta_c - psi)`` by the angle-difference identity, one division per
cross-flow strip).  Those change results only at the rounding level: the
derivative agrees with MSS ``npsauv.m`` to ~1e-15 relative, and the closed loop
is not chaotic at that level (see ``tests/test_npsauv.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base import record_type, to_record
from ..gnc.saturation import sat, sign
from ..kernel.integrate import make_rk4_tuple_step
from ..kernel.jit import compiled
from ..kernel.vecmath import cos, sin, sqrt
from .parameters import DerivativesRecord, NPSAUVParameters

__all__ = ["state_rates", "rk4_step", "N_STATE", "model_records"]

#: Length of the model state vector.
N_STATE = 17


@dataclass(frozen=True)
class _ModelScalars:
    """The scalars the compiled model reads (derived scales included)."""

    length: float
    x_g: float
    y_g: float
    z_g: float
    x_b: float
    y_b: float
    z_b: float
    weight: float
    buoyancy: float
    rho: float
    mass: float
    m_prime: float
    r2: float
    r3: float
    r4: float
    r5: float
    I_x: float
    I_y: float
    I_z: float
    I_xy: float
    I_yz: float
    I_xz: float
    C_dy: float
    C_dz: float
    H_x: float
    B_x: float
    dx_strip: float
    eps_drag: float
    C_d0: float
    eps_prop: float
    actuator_rate: float            # 1 / T_actuator (1/s)
    inv_eps_denominator: float      # 1 / (sqrt(Ct1 + 1) - 1 + eps_prop), Ct1 = 0.008 L^2 / 2
    delta_max: float
    n_max: float


_ModelRecord = record_type(_ModelScalars, "_ModelRecord")


def model_records(p: NPSAUVParameters):
    """``(scalars, derivatives, M^-1, stations)``: the model as the compiled code reads it.

    ``M^-1`` is a 36-tuple (row-major) and ``stations`` an ``n_sections + 1``-tuple:
    values, not arrays, so that a compiled lane loop keeps them in registers and
    unrolls the strip sum (its length is part of the compiled type).
    """
    r_3 = p.prime(3)
    scalars = _ModelScalars(
        length=p.length, x_g=p.r_bg[0], y_g=p.r_bg[1], z_g=p.r_bg[2],
        x_b=p.r_bb[0], y_b=p.r_bb[1], z_b=p.r_bb[2],
        weight=p.weight, buoyancy=p.buoyancy, rho=p.rho, mass=p.mass, m_prime=p.mass / r_3,
        r2=p.prime(2), r3=r_3, r4=p.prime(4), r5=p.prime(5),
        I_x=p.I_x, I_y=p.I_y, I_z=p.I_z, I_xy=p.I_xy, I_yz=p.I_yz, I_xz=p.I_xz,
        C_dy=p.C_dy, C_dz=p.C_dz, H_x=p.H_x, B_x=p.B_x, dx_strip=p.length / p.n_sections,
        eps_drag=p.eps_drag, C_d0=p.C_d0, eps_prop=p.eps_prop,
        actuator_rate=1.0 / p.t_actuator,
        inv_eps_denominator=1.0 / (math.sqrt(0.008 * p.length ** 2 / 2 + 1.0) - 1.0 + p.eps_prop),
        delta_max=p.delta_max, n_max=p.n_max,
    )
    m_inv = tuple(float(v) for v in np.asarray(p.mass_matrix_inverse).ravel())
    stations = tuple(float(v) for v in p.stations)
    return (to_record(_ModelRecord, scalars), to_record(DerivativesRecord, p.derivatives), m_inv, stations)


# ---------------------------------------------------------------------------
# compiled model: pure functions of scalars and tuples (no arrays), so that one
# step of a lane is straight-line code a vectorised lane loop keeps in registers
# ---------------------------------------------------------------------------

@compiled(inline="always")
def _actuators(x, u_com, s):
    """First-order actuators ``(u_com - sat(u_actual)) / T`` for the 5 actuator states.

    Returns the saturated actual ``(delta_r, delta_s, delta_bp, delta_bs)`` (rad),
    the propeller speed ``n_p`` (rad/s) and the 5 rates (rad/s, RPM/s).
    """
    delta_r = sat(x[12], s.delta_max)
    delta_s = sat(x[13], s.delta_max)
    delta_bp = sat(x[14], s.delta_max)
    delta_bs = sat(x[15], s.delta_max)
    n = sat(x[16], s.n_max)
    rate = s.actuator_rate
    return (delta_r, delta_s, delta_bp, delta_bs, n * (2.0 * math.pi / 60.0),
            (u_com[0] - delta_r) * rate, (u_com[1] - delta_s) * rate, (u_com[2] - delta_bp) * rate,
            (u_com[3] - delta_bs) * rate, (u_com[4] - n) * rate)


@compiled(inline="always")
def _propulsion(n_p, u, s):
    """MSS's propulsion factor ``epsilon`` and thrust coefficient ``X_prop`` (prime system).

    ``n_p`` is the propeller speed (rad/s), ``u`` the surge speed (m/s; as in
    MSS, not the speed through the water); the advance ratio is
    ``prop = 0.012 n_p / (u + eps_prop)``.
    """
    prop = 0.012 * n_p / (u + s.eps_prop)
    x_prop = s.C_d0 * (abs(prop) * prop - 1.0)
    c_t = 0.008 * s.length ** 2 * abs(prop) * prop / 2
    direction = sign(n_p) / sign(u + s.eps_prop)    # inf or nan at u = -eps_prop, as MSS; no branch
    epsilon = -1.0 + direction * (sqrt(c_t + 1.0) - 1.0) * s.inv_eps_denominator
    return epsilon, x_prop


@compiled(inline="always")
def _control_forces(u_r, v_r, w_r, p, q, r, delta_r, delta_s, delta_bp, delta_bs,
                    epsilon, x_prop, s, d):
    """tau_control (N, N m) of the fins and the propeller (``npsauv.m``).

    MSS's expressions with the products of the relative surge speed formed once.
    """
    r2 = s.r2
    r3 = s.r3
    r4 = s.r4
    uu = u_r * u_r
    uv = u_r * v_r
    uw = u_r * w_r
    up = u_r * p
    uq = u_r * q
    ur = u_r * r
    tau1 = r3 * (d.Xrdr * ur * delta_r + (d.Xqds * delta_s + d.Xqdb2 * delta_bp
                                          + d.Xqdb2 * delta_bs) * uq) \
        + r2 * (d.Xvdr * uv * delta_r + (d.Xwds * delta_s + d.Xwdb2 * delta_bs
                                         + d.Xwdb2 * delta_bp) * uw
                + (d.Xdsds * (delta_s * delta_s) + d.Xdrdr * (delta_r * delta_r)) * uu) \
        + r3 * d.Xqdsn * uq * delta_s * epsilon \
        + r2 * (d.Xwdsn * uw * delta_s + d.Xdsdsn * uu * (delta_s * delta_s)) * epsilon \
        + r2 * uu * x_prop
    tau2 = r2 * d.Ydr * uu * delta_r
    tau3 = r2 * uu * (d.Zds * delta_s + d.Zdb2 * delta_bs + d.Zdb2 * delta_bp) \
        + r3 * d.Zqn * uq * epsilon \
        + r2 * (d.Zwn * uw + d.Zdsn * uu * delta_s) * epsilon
    tau4 = r4 * d.Kpn * up * epsilon + r3 * (uu * u_r) * d.Kprop \
        + r3 * uu * (d.Kdb2 * delta_bp + d.Kdb2 * delta_bs)
    tau5 = r4 * d.Mqn * uq * epsilon \
        + r3 * (d.Mwn * uw + d.Mdsn * uu * delta_s) * epsilon \
        + r3 * uu * (d.Mds * delta_s + d.Mdb2 * delta_bp + d.Mdb2 * delta_bs)
    tau6 = r3 * uu * d.Nprop + r3 * uu * d.Ndr * delta_r
    return tau1, tau2, tau3, tau4, tau5, tau6


@compiled(inline="always")
def _strip(v_r, w_r, q, r, x_l, s, sums):
    """``sums`` (Cy, Cz, Cm, Cn) plus the cross-flow drag of the strip at station ``x_l`` (m)."""
    c_y, c_z, c_m, c_n = sums
    v_l = v_r + x_l * r
    w_l = w_r - x_l * q
    u_cf = sqrt(v_l * v_l + w_l * w_l) + s.eps_drag
    drag = (s.C_dy * s.H_x) * (v_l * v_l) + (s.C_dz * s.B_x) * (w_l * w_l)
    k = s.dx_strip * drag / u_cf
    return c_y + k * v_l, c_z + k * w_l, c_m + k * (w_r + x_l * q) * x_l, c_n + k * v_l * x_l


@compiled(inline="always")
def _crossflow(v_r, w_r, q, r, s, stations):
    """Block-body cross-flow drag integrals ``(Cy, Cz, Cm, Cn)`` over the strip stations.

    MSS's strip sums; the forces are ``rho/2 [0, -Cy, -Cz, 0, -Cm, -Cn]``.  The
    pitch integrand uses ``w_r + x_L q`` as in ``npsauv.m``.  The stations are
    :func:`strip_positions`, ``stations[0] + i dx`` and the clipped last one:
    computed from ``i`` rather than read from the tuple by a run-time index (a
    switch LLVM does not unroll), the loop has a trip count known at compile
    time, is unrolled, and leaves the lane loop around it vectorisable.
    """
    sums = (0.0, 0.0, 0.0, 0.0)
    first = stations[0]
    for i in range(len(stations) - 1):
        sums = _strip(v_r, w_r, q, r, first + i * s.dx_strip, s, sums)
    return _strip(v_r, w_r, q, r, stations[len(stations) - 1], s, sums)


@compiled(inline="always")
def _restoring(sth, cth, sphi, cphi, s):
    """Restoring forces g(eta) (N, N m) of MSS ``gvect`` from the sines/cosines of pitch and roll."""
    wb = s.weight - s.buoyancy
    g_x = s.x_g * s.weight - s.x_b * s.buoyancy
    g_y = s.y_g * s.weight - s.y_b * s.buoyancy
    g_z = s.z_g * s.weight - s.z_b * s.buoyancy
    return (wb * sth,
            -wb * cth * sphi,
            -wb * cth * cphi,
            -g_y * cth * cphi + g_z * cth * sphi,
            g_z * sth + g_x * cth * cphi,
            -g_x * cth * sphi - g_y * sth)


@compiled(inline="always")
def _hydrodynamic_forces(u_r, v_r, w_r, p, q, r, s, d):
    """tau_hydrodynamic (N, N m): damping, lift and Coriolis terms of ``npsauv.m``.

    MSS's expressions with each product of two velocities formed once.
    """
    r2 = s.r2
    r3 = s.r3
    r4 = s.r4
    r5 = s.r5
    m = s.m_prime
    mass = s.mass
    L = s.length
    x_g = s.x_g
    y_g = s.y_g
    z_g = s.z_g
    I_x = s.I_x
    I_y = s.I_y
    I_z = s.I_z
    I_xy = s.I_xy
    I_yz = s.I_yz
    I_xz = s.I_xz
    uv = u_r * v_r
    uw = u_r * w_r
    up = u_r * p
    uq = u_r * q
    ur = u_r * r
    vw = v_r * w_r
    vp = v_r * p
    vq = v_r * q
    vr = v_r * r
    wp = w_r * p
    wq = w_r * q
    wr = w_r * r
    pq = p * q
    pr = p * r
    qr = q * r
    pp = p * p
    qq = q * q
    rr = r * r
    vv = v_r * v_r
    X_h = r2 * (d.Xvv * vv + d.Xww * (w_r * w_r)) \
        + r3 * ((m + d.Xvr) * vr + (d.Xwq - m) * wq + d.Xvp * vp) \
        + r4 * ((m * x_g / L + d.Xqq) * qq + (m * x_g / L + d.Xrr) * rr
                - m * y_g / L * pq + (d.Xpr - m * z_g / L) * pr + d.Xpp * pp)
    Y_h = r2 * (d.Yv * uv + d.Yvw * vw) \
        + r3 * (d.Yp * up + d.Yr * ur + d.Yvq * vq + d.Ywp * wp + d.Ywr * wr) \
        + r4 * (d.Ypq * pq + d.Yqr * qr) \
        - mass * (ur - wp + x_g * pq - y_g * (pp + rr) + z_g * qr)
    Z_h = r2 * (d.Zw * uw + d.Zvv * vv) \
        + r3 * (d.Zq * uq + d.Zvp * vp + d.Zvr * vr) \
        + r4 * (d.Zpp * pp + d.Zpr * pr + d.Zrr * rr) \
        + mass * (vp - uq + x_g * pr + y_g * qr - z_g * (pp + qq))
    K_h = r3 * (d.Kv * uv + d.Kvw * vw) \
        + r4 * (d.Kp * up + d.Kr * ur + d.Kvq * vq + d.Kwp * wp + d.Kwr * wr) \
        + r5 * (d.Kpq * pq + d.Kqr * qr) \
        + (I_y - I_z) * qr - I_xy * pr - (rr - qq) * I_yz + I_xz * pq \
        - mass * (y_g * (vp - uq) - z_g * (ur - wp))
    M_h = r3 * (d.Muw * uw + d.Mvv * vv) \
        + r4 * (d.Muq * uq + d.Mvp * vp + d.Mvr * vr) \
        + r5 * (d.Mpp * pp + d.Mpr * pr + d.Mrr * rr) \
        - (I_z - I_x) * pr + I_xy * qr - I_yz * pq - (pp - rr) * I_xz \
        + mass * (x_g * (vp - uq) - z_g * (wq - vr))
    N_h = r3 * (d.Nv * uv + d.Nvw * vw) \
        + r4 * (d.Np * up + d.Nr * ur + d.Nvq * vq + d.Nwp * wp + d.Nwr * wr) \
        + r5 * (d.Npq * pq + d.Nqr * qr) \
        + (I_x - I_y) * pq + (pp - qq) * I_xy + I_yz * pr - I_xz * qr \
        - mass * (x_g * (ur - wp) - y_g * (wq - vr))
    return X_h, Y_h, Z_h, K_h, M_h, N_h


@compiled(inline="always")
def _euler_kinematics(u, v, w, p, q, r, sphi, cphi, sth, cth, spsi, cpsi):
    """eta_dot = J(eta) nu: Rzyx for the position rates, Tzyx for the Euler-angle rates.

    MSS ``eulerang`` from the sines and cosines of roll, pitch and yaw (singular
    at theta = +-90 deg).  Returns ``(x_dot, y_dot, z_dot, phi_dot, theta_dot, psi_dot)``.
    """
    inv_cth = 1.0 / cth
    return (cpsi * cth * u + (-spsi * cphi + cpsi * sth * sphi) * v + (spsi * sphi + cpsi * cphi * sth) * w,
            spsi * cth * u + (cpsi * cphi + sphi * sth * spsi) * v + (-cpsi * sphi + sth * spsi * cphi) * w,
            -sth * u + cth * sphi * v + cth * cphi * w,
            p + sphi * sth * inv_cth * q + cphi * sth * inv_cth * r,
            cphi * q - sphi * r,
            sphi * inv_cth * q + cphi * inv_cth * r)


@compiled(inline="always")
def state_rates(x, u, params):
    """State derivative of the NPS AUV (MSS ``npsauv.m``) as a 17-tuple.

    ``x`` is the state (17-tuple, layout in the module docstring), ``u = (u_com,
    current)`` the command (5-tuple: rad, rad, rad, rad, RPM) and ``current = (V_c, cos beta_c,
    sin beta_c, w_c)`` the ocean current: speed (m/s) and the direction's cosine
    and sine in NED, heave speed (m/s) in BODY (the direction is constant over a
    step, so its trigonometry is done once a step, not once a stage).
    ``params = (s, d, m_inv, stations)`` from :func:`model_records`.
    The sines and cosines are :mod:`~pytest_wpgen.vessels.vecmath`'s, which a
    vectorised lane loop turns into vector-library calls.
    """
    u_com, current = u
    v_c_abs, cos_b, sin_b, w_c = current
    s, d, m_inv, stations = params
    p = x[3]
    q = x[4]
    r = x[5]
    sphi = sin(x[9])
    cphi = cos(x[9])
    sth = sin(x[10])
    cth = cos(x[10])
    spsi = sin(x[11])
    cpsi = cos(x[11])

    # current in BODY, nu_c = [u_c, v_c, w_c, 0, 0, 0], and relative velocities
    u_c = v_c_abs * (cos_b * cpsi + sin_b * spsi)       # V_c cos(beta_c - psi)
    v_c = v_c_abs * (sin_b * cpsi - cos_b * spsi)       # V_c sin(beta_c - psi)
    u_r = x[0] - u_c
    v_r = x[1] - v_c
    w_r = x[2] - w_c

    delta_r, delta_s, delta_bp, delta_bs, n_p, dr_dot, ds_dot, dbp_dot, dbs_dot, n_dot = _actuators(x, u_com, s)
    epsilon, x_prop = _propulsion(n_p, x[0], s)
    tau1, tau2, tau3, tau4, tau5, tau6 = _control_forces(
        u_r, v_r, w_r, p, q, r, delta_r, delta_s, delta_bp, delta_bs, epsilon, x_prop, s, d)
    X_h, Y_h, Z_h, K_h, M_h, N_h = _hydrodynamic_forces(u_r, v_r, w_r, p, q, r, s, d)
    c_y, c_z, c_m, c_n = _crossflow(v_r, w_r, q, r, s, stations)
    g1, g2, g3, g4, g5, g6 = _restoring(sth, cth, sphi, cphi, s)

    # nu_dot = nu_c_dot + M^-1 (tau_control + tau_hydrodynamic + tau_crossflow - g)
    half_rho = s.rho / 2
    t1 = tau1 + X_h - g1
    t2 = tau2 + Y_h + half_rho * -c_y - g2
    t3 = tau3 + Z_h + half_rho * -c_z - g3
    t4 = tau4 + K_h - g4
    t5 = tau5 + M_h + half_rho * -c_m - g5
    t6 = tau6 + N_h + half_rho * -c_n - g6
    u_dot = v_c * r + _row6(m_inv, 0, t1, t2, t3, t4, t5, t6)
    v_dot = -u_c * r + _row6(m_inv, 6, t1, t2, t3, t4, t5, t6)
    w_dot = _row6(m_inv, 12, t1, t2, t3, t4, t5, t6)
    p_dot = _row6(m_inv, 18, t1, t2, t3, t4, t5, t6)
    q_dot = _row6(m_inv, 24, t1, t2, t3, t4, t5, t6)
    r_dot = _row6(m_inv, 30, t1, t2, t3, t4, t5, t6)
    x_dot, y_dot, z_dot, phi_dot, theta_dot, psi_dot = _euler_kinematics(
        x[0], x[1], x[2], p, q, r, sphi, cphi, sth, cth, spsi, cpsi)
    return (u_dot, v_dot, w_dot, p_dot, q_dot, r_dot, x_dot, y_dot, z_dot, phi_dot, theta_dot, psi_dot,
            dr_dot, ds_dot, dbp_dot, dbs_dot, n_dot)


@compiled(inline="always")
def _row6(m, first, t1, t2, t3, t4, t5, t6):
    """Row ``first // 6`` of the row-major 6x6 tuple ``m`` times ``t`` (left to right, as a matvec)."""
    return (m[first] * t1 + m[first + 1] * t2 + m[first + 2] * t3
            + m[first + 3] * t4 + m[first + 4] * t5 + m[first + 5] * t6)


#: One MSS ``rk4`` step of the 17-tuple state: ``rk4_step(x, (u_com, current), params, h) -> x_next``.
rk4_step = make_rk4_tuple_step(state_rates)


