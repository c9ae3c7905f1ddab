"""The Remus 100's equations of motion (MSS ``remus100.m``) for one lane, on scalars.

BODY velocities ``nu = (u, v, w, p, q, r)`` (m/s, rad/s) about the centre of origin CO; fin angles
(rad) and propeller speed (RPM) as applied (saturated here); the ocean current's speed (m/s),
direction (rad, NED) and heave (m/s, BODY).  MSS's matrix form with the products written out
(the tests' reference model is the matrix form).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from ..kernel import vecmath as vm
from ..kernel.jit import compiled
from .hull import CYLINDER_CD, RE_CRITICAL, cylinder_kappa
from .parameters import N_STRIPS, Remus100Parameters

__all__ = ["Body", "cylinder_cd", "nu_dot_lane"]


class Body(NamedTuple):
    """What the lane equations of motion read besides :class:`ModelConstants` (float tuples)."""

    m_inv: tuple            # M^-1, 36 floats row-major
    ma_sym: tuple           # (MA + MA') / 2, 36 floats row-major (m2c symmetrises MA)
    damping: tuple          # diagonal of D (6), D11 before the surge fade-out
    inertia: tuple          # principal inertia about the CG (3)
    r_bg: tuple             # CG in BODY (3)
    kappa_sub: float        # cylinder finite-length factor below / above the critical Reynolds number
    kappa_super: float
    cl_alpha: float         # hull lift slope (1/rad) and aspect ratio (coeffLiftDrag)
    aspect: float
    g_moment: tuple         # r_bG W - r_bB B (3), N m: the restoring-moment arms
    w_minus_b: float        # W - B (N)
    stations: tuple         # the 21 strip stations x_L (m) of crossFlowDrag

    @classmethod
    def of(cls, parameters: Remus100Parameters) -> "Body":
        m_inv, ma, damping, inertia, r_bg, r_bb = parameters.compiled_body()
        c = parameters.compiled_constants()
        aspect = c.span * c.span / c.planform
        g_moment = r_bg * c.weight - r_bb * c.buoyancy
        dx = c.length / N_STRIPS
        return cls(m_inv=_floats(m_inv.ravel()), ma_sym=_floats((0.5 * (ma + ma.T)).ravel()),
                   damping=_floats(damping), inertia=_floats(inertia), r_bg=_floats(r_bg),
                   kappa_sub=float(cylinder_kappa(c.length, c.diameter, True)),
                   kappa_super=float(cylinder_kappa(c.length, c.diameter, False)),
                   cl_alpha=math.pi * aspect / (1.0 + math.sqrt(1.0 + (aspect / 2.0) ** 2)), aspect=aspect,
                   g_moment=_floats(g_moment), w_minus_b=float(c.weight - c.buoyancy),
                   stations=tuple(-0.5 * c.length + i * dx for i in range(N_STRIPS + 1)))


def _floats(values) -> tuple:
    return tuple(float(v) for v in values)


@compiled(inline="always")
def cylinder_cd(re):
    """DNV-RP-C205 2-D drag Cd(Re) (MSS ``cylinderDrag``), clamped outside the table,
    branch-free (the interval found by counting, not by bisection)."""
    lo = 0
    for j in range(1, CYLINDER_CD.shape[0] - 1):
        lo += CYLINDER_CD[j, 0] <= re
    x0 = CYLINDER_CD[lo, 0]
    y0 = CYLINDER_CD[lo, 1]
    cd = y0 + (CYLINDER_CD[lo + 1, 1] - y0) * (re - x0) / (CYLINDER_CD[lo + 1, 0] - x0)
    last = CYLINDER_CD.shape[0] - 1
    cd = CYLINDER_CD[0, 1] if re <= CYLINDER_CD[0, 0] else cd
    return CYLINDER_CD[last, 1] if re >= CYLINDER_CD[last, 0] else cd


@compiled(inline="always")
def _strip(x_l, v_r, w_r, q, r, sums):
    """One station of crossFlowDrag added to ``sums``: of |v|v in sway and heave, and of x |v|v."""
    s_h, s_v, s_hx, s_vx = sums
    v_h = v_r + x_l * r
    v_v = w_r + x_l * q
    f_h = abs(v_h) * v_h
    f_v = abs(v_v) * v_v
    return s_h + f_h, s_v + f_v, s_hx + x_l * f_h, s_vx + x_l * f_v


@compiled(inline="always")
def _cross_flow_sums(x, v_r, w_r, q, r):
    """crossFlowDrag's strip sums over the 21 stations ``x`` (written out: a loop here would
    stop LLVM from vectorising the lane loop around it)."""
    s = (0.0, 0.0, 0.0, 0.0)
    s = _strip(x[0], v_r, w_r, q, r, s)
    s = _strip(x[1], v_r, w_r, q, r, s)
    s = _strip(x[2], v_r, w_r, q, r, s)
    s = _strip(x[3], v_r, w_r, q, r, s)
    s = _strip(x[4], v_r, w_r, q, r, s)
    s = _strip(x[5], v_r, w_r, q, r, s)
    s = _strip(x[6], v_r, w_r, q, r, s)
    s = _strip(x[7], v_r, w_r, q, r, s)
    s = _strip(x[8], v_r, w_r, q, r, s)
    s = _strip(x[9], v_r, w_r, q, r, s)
    s = _strip(x[10], v_r, w_r, q, r, s)
    s = _strip(x[11], v_r, w_r, q, r, s)
    s = _strip(x[12], v_r, w_r, q, r, s)
    s = _strip(x[13], v_r, w_r, q, r, s)
    s = _strip(x[14], v_r, w_r, q, r, s)
    s = _strip(x[15], v_r, w_r, q, r, s)
    s = _strip(x[16], v_r, w_r, q, r, s)
    s = _strip(x[17], v_r, w_r, q, r, s)
    s = _strip(x[18], v_r, w_r, q, r, s)
    s = _strip(x[19], v_r, w_r, q, r, s)
    return _strip(x[20], v_r, w_r, q, r, s)


@compiled(inline="always")
def nu_dot_lane(nu, r31, r32, r33, psi, delta_r, delta_s, n_rpm, v_c, beta_c, w_c, p, body):
    """The BODY acceleration of one lane (MSS ``remus100.m``, first six rows), on scalars: a 6-tuple.

    ``nu`` is the 6-tuple of BODY velocities, ``(r31, r32, r33)`` the third row of R(q),
    ``psi`` the yaw the current is resolved with; fin angles ``delta_r``, ``delta_s``
    (rad) and propeller speed ``n_rpm`` (RPM) as applied (saturated here), current speed ``v_c`` (m/s)
    towards ``beta_c`` (rad, NED), heave current ``w_c`` (m/s, BODY); ``p`` a ``ModelRecord``, ``body``
    a :class:`Body`.  Solves ``M (nu_dot - nu_c_dot) = tau + tau_liftdrag + tau_crossflow - C nu_r - D nu_r - g``:  The same terms as the matrix
    form, with the products written out: ``C_RB nu_r = [F; r_bG x F + w x (I_g w)]``,
    ``F = m w x (v_r + w x r_bG)`` (``spheroid_crb``), and ``C_A nu_r`` of ``m2c(MA, nu_r)``
    with the entries remus100.m zeroes left out.
    """
    u, v, w, p_, q, r = nu
    delta_r = min(max(delta_r, -p.delta_max), p.delta_max)
    delta_s = min(max(delta_s, -p.delta_max), p.delta_max)
    n_rps = min(max(n_rpm, -p.n_max), p.n_max) / 60.0

    u_c = v_c * vm.cos(beta_c - psi)           # current_in_body
    v_cb = v_c * vm.sin(beta_c - psi)
    u_r = u - u_c
    v_r = v - v_cb
    w_r = w - w_c
    alpha = vm.atan2(w_r, u_r)
    speed_r = vm.sqrt(u_r * u_r + v_r * v_r + w_r * w_r)
    speed = vm.sqrt(u * u + v * v + w * w)

    # Coriolis: rigid body (spheroid, angular velocity w) + added mass (relative velocity)
    rx, ry, rz = body.r_bg
    vgx = u_r + (q * rz - r * ry)
    vgy = v_r + (r * rx - p_ * rz)
    vgz = w_r + (p_ * ry - q * rx)
    fx = p.mass * (q * vgz - r * vgy)
    fy = p.mass * (r * vgx - p_ * vgz)
    fz = p.mass * (p_ * vgy - q * vgx)
    iwx = body.inertia[0] * p_
    iwy = body.inertia[1] * q
    iwz = body.inertia[2] * r
    m = body.ma_sym
    nu_r = (u_r, v_r, w_r, p_, q, r)
    a0 = a1 = a2 = b0 = b1 = b2 = 0.0
    for j in range(6):
        a0 += m[j] * nu_r[j]
        a1 += m[6 + j] * nu_r[j]
        a2 += m[12 + j] * nu_r[j]
        b0 += m[18 + j] * nu_r[j]
        b1 += m[24 + j] * nu_r[j]
        b2 += m[30 + j] * nu_r[j]
    c0 = fx
    c1 = fy - a2 * p_
    c2 = fz + a1 * p_
    c3 = (ry * fz - rz * fy) + (q * iwz - r * iwy) + (a2 * v_r - a1 * w_r + b2 * q - b1 * r)
    c4 = (rz * fx - rx * fz) + (r * iwx - p_ * iwz) + (b0 * r - b2 * p_)
    c5 = (rx * fy - ry * fx) + (p_ * iwy - q * iwx) + (b1 * p_ - b0 * q)

    # Dissipative and restoring forces
    u_g = vm.sqrt(u + v * v)                 # MSS: sqrt(u^1 + v^2), kept as is
    d11 = body.damping[0] * vm.exp(-p.surge_damping_decay * u_g)
    cl = body.cl_alpha * alpha                 # force_lift_drag (linear lift)
    cd = p.cd_0 + cl * cl / (math.pi * 0.3 * body.aspect)
    q_ld = 0.5 * p.rho * speed_r * speed_r * p.planform
    ca = vm.cos(alpha)
    sa = vm.sin(alpha)
    x_ld = -ca * q_ld * cd + sa * q_ld * cl
    z_ld = -sa * q_ld * cd - ca * q_ld * cl
    re = vm.sqrt(v_r * v_r + w_r * w_r) * p.length * 1e6       # cylinder_drag
    cd_2d = cylinder_cd(re) * (body.kappa_sub if re < RE_CRITICAL else body.kappa_super)
    s_h, s_v, s_hx, s_vx = _cross_flow_sums(body.stations, v_r, w_r, q, r)
    k_cf = -0.5 * p.rho_hull * p.diameter * cd_2d * (p.length / N_STRIPS)
    gx, gy, gz = body.g_moment                 # grvect
    wb = body.w_minus_b

    # Fins and propeller
    q_r = -0.5 * p.rho * (u_r * u_r + v_r * v_r) * p.fin_area * p.cl_delta_r
    q_s = -0.5 * p.rho * (u_r * u_r + w_r * w_r) * p.fin_area * p.cl_delta_s
    y_r = q_r * delta_r
    z_s = q_s * delta_s
    thrust, torque = _propeller_lane(n_rps, speed, p)

    f0 = (1.0 - p.t_prop) * thrust + q_r * delta_r * delta_r + q_s * delta_s * delta_s + x_ld - c0 \
        - d11 * u_r + wb * r31
    f1 = y_r + k_cf * s_h - c1 - body.damping[1] * v_r + wb * r32
    f2 = z_s + z_ld + k_cf * s_v - c2 - body.damping[2] * w_r + wb * r33
    f3 = p.roll_moment_scale * torque - c3 - body.damping[3] * p_ - (-gy * r33 + gz * r32)
    f4 = -p.x_s * z_s + k_cf * s_vx - c4 - body.damping[4] * q - (-gz * r31 + gx * r33)
    f5 = p.x_r * y_r + k_cf * s_hx - c5 - body.damping[5] * r - (-gx * r32 + gy * r31)
    force = (f0, f1, f2, f3, f4, f5)
    mi = body.m_inv
    d0 = d1 = d2 = d3 = d4 = d5 = 0.0
    for j in range(6):                         # M \ force, with M^-1 computed once
        d0 += mi[j] * force[j]
        d1 += mi[6 + j] * force[j]
        d2 += mi[12 + j] * force[j]
        d3 += mi[18 + j] * force[j]
        d4 += mi[24 + j] * force[j]
        d5 += mi[30 + j] * force[j]
    return d0 + r * v_cb, d1 - r * u_c, d2, d3, d4, d5     # + nu_c_dot = [r v_c, -r u_c, 0, 0, 0, 0]


@compiled(inline="always")
def _propeller_lane(n_rps, speed, p):
    """Propeller thrust X (N) and roll moment K (N m) at ``n_rps`` (rev/s), speed U (m/s), branch-free.

    KT and KQ are linear in the advance number (Wageningen fit); reversing (``n <= 0``) uses the
    bollard coefficients only.
    """
    d = p.d_prop
    n_abs = abs(n_rps)
    ahead = 1.0 if n_rps > 0.0 else 0.0        # reversing uses the bollard coefficients only
    va_over_d = p.wake_factor * speed / d
    thrust = p.rho * d ** 4 * (p.kt_0 * n_abs * n_rps
                               + ahead * (p.kt_max - p.kt_0) / p.ja_max * va_over_d * n_abs)
    torque = p.rho * d ** 5 * (p.kq_0 * n_abs * n_rps
                               + ahead * (p.kq_max - p.kq_0) / p.ja_max * va_over_d * n_abs)
    return thrust, torque
