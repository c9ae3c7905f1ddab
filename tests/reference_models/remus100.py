"""The Remus 100's equations of motion in MSS's matrix form (``remus100.m``) and the quaternion
step as a matrix exponential: the references of the lane forms the simulator runs.
"""

from __future__ import annotations

import math

from pytest_wpgen.vessels.gnc.kinematics import quaternion_update
from pytest_wpgen.vessels.kernel import compiled
from .hydro import cross_flow_drag, current_in_body, cylinder_drag, force_lift_drag, grvect, m2c, matvec6, spheroid_crb

#: the entries of C_A that remus100.m sets to zero
_CA_ZEROED = ((4, 2), (2, 4), (4, 0), (0, 4), (5, 0), (0, 5), (5, 1), (1, 5))


@compiled(inline="always", cache=False)
def _propeller(n_rps, speed, p):
    """Propeller thrust X (N) and roll moment K (N m) at ``n_rps`` (rev/s), speed U (m/s).

    KT and KQ are linear in the advance number (Wageningen fit); reversing
    (``n <= 0``) uses the bollard coefficients only.
    """
    d = p.d_prop
    d4 = d ** 4
    d5 = d ** 5
    n_abs = abs(n_rps)
    if n_rps > 0.0:
        va_over_d = p.wake_factor * speed / d
        thrust = p.rho * d4 * (p.kt_0 * n_abs * n_rps
                               + (p.kt_max - p.kt_0) / p.ja_max * va_over_d * n_abs)
        torque = p.rho * d5 * (p.kq_0 * n_abs * n_rps
                               + (p.kq_max - p.kq_0) / p.ja_max * va_over_d * n_abs)
    else:
        thrust = p.rho * d4 * p.kt_0 * n_abs * n_rps
        torque = p.rho * d5 * p.kq_0 * n_abs * n_rps
    return thrust, torque


@compiled(inline="always", cache=False)
def remus100_nu_dot(nu, psi, rot, delta_r, delta_s, n_rpm, v_c, beta_c, w_c, p, body, work,
                    c_work, nu_dot):
    """BODY acceleration ``nu_dot`` (6,) of the Remus 100 (MSS ``remus100.m``, first six rows).

    ``nu`` (6,) BODY velocities, ``psi`` yaw (rad) for the current direction,
    ``rot`` the BODY-to-NED rotation (3x3), fin angles ``delta_r``, ``delta_s``
    (rad) and propeller speed ``n_rpm`` (RPM) as applied (saturated here),
    current speed ``v_c`` (m/s) towards ``beta_c`` (rad, NED) and heave current
    ``w_c`` (m/s, BODY).  ``p`` is a ``ModelRecord``, ``body`` the arrays of
    :meth:`Remus100Parameters.compiled_body`, ``work`` a (5, 6) and ``c_work`` a
    (2, 6, 6) scratch array.  Solves
    ``M (nu_dot - nu_c_dot) = tau + tau_liftdrag + tau_crossflow - C nu_r - D nu_r - g``.
    """
    m_inv, ma, damping, inertia, r_bg, r_bb = body
    nu_r = work[0]
    force = work[1]
    tau_ld = work[2]
    tau_cf = work[3]
    g = work[4]
    c_rb = c_work[0]
    c_a = c_work[1]

    delta_r = min(max(delta_r, -p.delta_max), p.delta_max)
    delta_s = min(max(delta_s, -p.delta_max), p.delta_max)
    n_rps = min(max(n_rpm, -p.n_max), p.n_max) / 60.0

    u_c, v_c_body = current_in_body(v_c, beta_c, psi)
    for j in range(6):
        nu_r[j] = nu[j]
    nu_r[0] -= u_c
    nu_r[1] -= v_c_body
    nu_r[2] -= w_c
    u_r = nu_r[0]
    v_r = nu_r[1]
    w_r = nu_r[2]
    alpha = math.atan2(w_r, u_r)
    speed_r = math.sqrt(u_r * u_r + v_r * v_r + w_r * w_r)
    speed = math.sqrt(nu[0] * nu[0] + nu[1] * nu[1] + nu[2] * nu[2])

    # Coriolis: rigid body (spheroid form, angular velocity) + added mass (relative velocity)
    spheroid_crb(p.mass, inertia, r_bg, nu[3:6], c_rb)
    m2c(ma, nu_r, c_a)
    for i, j in _CA_ZEROED:
        c_a[i, j] = 0.0

    # Dissipative and restoring forces
    u_g = math.sqrt(nu[0] + nu[1] * nu[1])      # MSS: sqrt(u^1 + v^2), kept as is
    d11 = damping[0] * math.exp(-p.surge_damping_decay * u_g)
    force_lift_drag(p.span, p.planform, p.cd_0, alpha, speed_r, p.rho, tau_ld)
    cd_2d = cylinder_drag(p.length, p.diameter, v_r, w_r)
    cross_flow_drag(p.length, p.diameter, cd_2d, nu_r, p.rho_hull, tau_cf, int(p.n_strips))
    grvect(p.weight, p.buoyancy, rot[2], r_bg, r_bb, g)

    # Fins and propeller
    u_rh2 = u_r * u_r + v_r * v_r
    u_rv2 = u_r * u_r + w_r * w_r
    q_r = -0.5 * p.rho * u_rh2 * p.fin_area * p.cl_delta_r
    q_s = -0.5 * p.rho * u_rv2 * p.fin_area * p.cl_delta_s
    x_fins = q_r * delta_r * delta_r + q_s * delta_s * delta_s
    y_r = q_r * delta_r
    z_s = q_s * delta_s
    thrust, torque = _propeller(n_rps, speed, p)

    force[0] = (1.0 - p.t_prop) * thrust + x_fins
    force[1] = y_r
    force[2] = z_s
    force[3] = p.roll_moment_scale * torque
    force[4] = -p.x_s * z_s
    force[5] = p.x_r * y_r
    for i in range(6):
        c_nu = 0.0
        for j in range(6):
            c_nu += (c_rb[i, j] + c_a[i, j]) * nu_r[j]
        d_ii = d11 if i == 0 else damping[i]
        force[i] = force[i] + tau_ld[i] + tau_cf[i] - c_nu - d_ii * nu_r[i] - g[i]

    matvec6(m_inv, force, nu_dot)          # M \ force, with M^-1 computed once
    r = nu[5]
    nu_dot[0] += r * v_c_body               # nu_c_dot = [r v_c, -r u_c, 0, 0, 0, 0]
    nu_dot[1] -= r * u_c



@compiled(inline="always", cache=False)
def quaternion_step(quat, omega, h):
    """``quat <- expm(h Tquat(omega)) quat``, normalised (in place); ``omega`` = [p, q, r] (rad/s).

    ``Omega = Tquat(omega) = 0.5 [[0, -w'], [w, -S(w)]]`` satisfies
    ``Omega^2 = -(|w|/2)^2 I``, so with ``th = |w| h / 2``:
    ``expm(h Omega) = cos(th) I + sin(th) / (|w|/2) Omega`` (exact; the MSS step).
    """
    q = quaternion_update(quat[0], quat[1], quat[2], quat[3], omega[0], omega[1], omega[2], h)
    for j in range(4):
        quat[j] = q[j]


