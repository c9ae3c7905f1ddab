"""MSS's 6-DOF hydrodynamics helpers in matrix form (``LIBRARY/modeling``, ``HYDRO``), used by
:func:`.remus100.remus100_nu_dot`, the reference the Remus 100's lane equations are tested against.

Conventions (Fossen 2021): ``nu = [u v w p q r]`` in BODY (m/s, rad/s) about CO; forces in N,
moments in N m; angles in rad; ``r_bg``/``r_bb`` the centres of gravity and buoyancy (m, BODY).
Matrices and vectors are written into caller-provided ``out`` arrays.
"""

from __future__ import annotations

import math

from pytest_wpgen.vessels.kernel import compiled
from pytest_wpgen.vessels.remus100.hull import CYLINDER_CD, RE_CRITICAL, _interp_clamped, cylinder_kappa


@compiled(cache=False)
def matvec6(a, x, out):
    """``out = a @ x`` for a 6x6 matrix ``a`` and a (6,) vector ``x``."""
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += a[i, j] * x[j]
        out[i] = acc


@compiled(cache=False)
def _neg_skew_into(a0, a1, a2, out, row, col):
    """Write -S(a) into the 3x3 block of ``out`` at (row, col)."""
    out[row, col] = 0.0
    out[row, col + 1] = a2
    out[row, col + 2] = -a1
    out[row + 1, col] = -a2
    out[row + 1, col + 1] = 0.0
    out[row + 1, col + 2] = a0
    out[row + 2, col] = a1
    out[row + 2, col + 1] = -a0
    out[row + 2, col + 2] = 0.0


@compiled(cache=False)
def m2c(mass, nu, out):
    """6-DOF Coriolis-centripetal matrix C(nu) of a 6x6 mass matrix (MSS ``m2c``), into ``out``.

    ``mass`` is symmetrised first, ``M = (M + M') / 2``; with
    ``[a; b] = M nu`` the result is ``[[0, -S(a)], [-S(a), -S(b)]]``.
    """
    a0 = a1 = a2 = b0 = b1 = b2 = 0.0
    for j in range(6):
        a0 += 0.5 * (mass[0, j] + mass[j, 0]) * nu[j]
        a1 += 0.5 * (mass[1, j] + mass[j, 1]) * nu[j]
        a2 += 0.5 * (mass[2, j] + mass[j, 2]) * nu[j]
        b0 += 0.5 * (mass[3, j] + mass[j, 3]) * nu[j]
        b1 += 0.5 * (mass[4, j] + mass[j, 4]) * nu[j]
        b2 += 0.5 * (mass[5, j] + mass[j, 5]) * nu[j]
    for i in range(3):
        for j in range(3):
            out[i, j] = 0.0
    _neg_skew_into(a0, a1, a2, out, 0, 3)
    _neg_skew_into(a0, a1, a2, out, 3, 0)
    _neg_skew_into(b0, b1, b2, out, 3, 3)


@compiled(cache=False)
def spheroid_crb(m, inertia, r_bg, nu2, out):
    """Rigid-body Coriolis matrix of :func:`spheroid` about CO (MSS ``spheroid``), into ``out``.

    The linear-velocity-independent form ``H' [[m S(w), 0], [0, -S(I_g w)]] H``
    with ``w = nu2`` (rad/s, BODY), mass ``m`` (kg), principal inertia
    ``inertia`` (3,) about the CG and CG offset ``r_bg`` (3,) (m).  With
    ``A = m S(w)`` and ``S = S(r_bg)``: ``[[A, A S'], [S A, S A S' - S(I_g w)]]``.
    """
    w0 = nu2[0]
    w1 = nu2[1]
    w2 = nu2[2]
    rx = r_bg[0]
    ry = r_bg[1]
    rz = r_bg[2]
    # A = m S(w) into the top-left block
    _neg_skew_into(-m * w0, -m * w1, -m * w2, out, 0, 0)
    # A S' = -A S(r): column j of S(r) is r x e_j
    for i in range(3):
        ai0 = out[i, 0]
        ai1 = out[i, 1]
        ai2 = out[i, 2]
        # row i of A times S(r)
        as0 = ai1 * rz - ai2 * ry
        as1 = -ai0 * rz + ai2 * rx
        as2 = ai0 * ry - ai1 * rx
        out[i, 3] = -as0
        out[i, 4] = -as1
        out[i, 5] = -as2
    # S A and S A S' (rows: S(r) times the columns of the top blocks)
    for j in range(6):
        c0 = out[0, j]
        c1 = out[1, j]
        c2 = out[2, j]
        out[3, j] = ry * c2 - rz * c1
        out[4, j] = rz * c0 - rx * c2
        out[5, j] = rx * c1 - ry * c0
    # - S(I_g w)
    iw0 = inertia[0] * w0
    iw1 = inertia[1] * w1
    iw2 = inertia[2] * w2
    out[3, 4] += iw2
    out[3, 5] -= iw1
    out[4, 3] -= iw2
    out[4, 5] += iw0
    out[5, 3] += iw1
    out[5, 4] -= iw0


@compiled(cache=False)
def grvect(weight, buoyancy, r_33, r_bg, r_bb, out):
    """Restoring forces g(R) of a submerged body (MSS ``gRvect``), into ``out`` (6,).

    ``r_33`` is the third row ``[R31, R32, R33]`` of the BODY-to-NED rotation
    matrix (any array whose first three entries are that row); ``weight`` and
    ``buoyancy`` in N; ``r_bg``, ``r_bb`` in m (BODY).  Enters the equations of
    motion as ``M nu_dot + ... + g = tau``.
    """
    r31 = r_33[0]
    r32 = r_33[1]
    r33 = r_33[2]
    wb = weight - buoyancy
    gx = r_bg[0] * weight - r_bb[0] * buoyancy
    gy = r_bg[1] * weight - r_bb[1] * buoyancy
    gz = r_bg[2] * weight - r_bb[2] * buoyancy
    out[0] = -wb * r31
    out[1] = -wb * r32
    out[2] = -wb * r33
    out[3] = -gy * r33 + gz * r32
    out[4] = -gz * r31 + gx * r33
    out[5] = -gx * r32 + gy * r31


@compiled(cache=False)
def gvect(weight, buoyancy, theta, phi, r_bg, r_bb, out):
    """Restoring forces g(eta) of a submerged body in Euler angles (MSS ``gvect``), into ``out``.

    Same as :func:`grvect` with ``[R31, R32, R33] = [-sin(theta),
    cos(theta) sin(phi), cos(theta) cos(phi)]``; ``theta`` (pitch) and ``phi``
    (roll) in rad, ``weight``/``buoyancy`` in N, ``r_bg``/``r_bb`` in m.
    """
    sth = math.sin(theta)
    cth = math.cos(theta)
    sphi = math.sin(phi)
    cphi = math.cos(phi)
    wb = weight - buoyancy
    gx = r_bg[0] * weight - r_bb[0] * buoyancy
    gy = r_bg[1] * weight - r_bb[1] * buoyancy
    gz = r_bg[2] * weight - r_bb[2] * buoyancy
    out[0] = wb * sth
    out[1] = -wb * cth * sphi
    out[2] = -wb * cth * cphi
    out[3] = -gy * cth * cphi + gz * cth * sphi
    out[4] = gz * sth + gx * cth * cphi
    out[5] = -gx * cth * sphi - gy * sth


@compiled(cache=False)
def coeff_lift_drag(b, s, cd_0, alpha, sigma):
    """Lift and drag coefficients (CL, CD) of a lifting body (MSS ``coeffLiftDrag``).

    Span ``b`` (m), planform area ``s`` (m^2), parasitic drag ``cd_0`` (-),
    angle of attack ``alpha`` (rad) and blend ``sigma`` in [0, 1] between the
    linear lift ``CL_alpha alpha`` and the Newtonian ``2 sign(a) sin^2(a) cos(a)``;
    ``CD = CD_0 + CL^2 / (pi e AR)`` with Oswald efficiency e = 0.3.
    """
    e = 0.3
    aspect = b * b / s
    cl_alpha = math.pi * aspect / (1.0 + math.sqrt(1.0 + (aspect / 2.0) ** 2))
    cl = (1.0 - sigma) * cl_alpha * alpha
    if sigma != 0.0:
        sgn = 1.0 if alpha > 0.0 else (-1.0 if alpha < 0.0 else 0.0)
        cl += sigma * 2.0 * sgn * math.sin(alpha) ** 2 * math.cos(alpha)
    cd = cd_0 + cl * cl / (math.pi * e * aspect)
    return cl, cd


@compiled(cache=False)
def force_lift_drag(b, s, cd_0, alpha, u_r, rho, out):
    """Hull lift and drag as BODY forces (MSS ``forceLiftDrag``, linear lift), into ``out`` (6,).

    Span ``b`` (m), planform ``s`` (m^2), ``cd_0`` (-), angle of attack
    ``alpha`` (rad), relative speed ``u_r`` (m/s), density ``rho`` (MSS: 1026).
    Only surge and heave are non-zero.
    """
    cl, cd = coeff_lift_drag(b, s, cd_0, alpha, 0.0)
    q_s = 0.5 * rho * u_r * u_r * s
    f_drag = q_s * cd
    f_lift = q_s * cl
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    out[0] = -ca * f_drag + sa * f_lift
    out[1] = 0.0
    out[2] = -sa * f_drag - ca * f_lift
    out[3] = 0.0
    out[4] = 0.0
    out[5] = 0.0


@compiled(cache=False)
def cylinder_drag(length, beam, v_r, w_r):
    """2-D cross-flow drag coefficient of a cylinder hull (MSS ``HYDRO/cylinderDrag``).

    ``Cd(Re) kappa(L/B)`` with ``Re = sqrt(v_r^2 + w_r^2) L / 1e-6`` (kinematic
    viscosity of water 1e-6 m^2/s); length and beam in m, relative sway and
    heave velocity in m/s.  Cd is clamped outside the DNV table; kappa switches
    tables at the critical Reynolds number 2e5.
    """
    re = math.sqrt(v_r * v_r + w_r * w_r) * length * 1e6
    cd = _interp_clamped(CYLINDER_CD, re)
    return cd * cylinder_kappa(length, beam, re < RE_CRITICAL)


@compiled(cache=False)
def cross_flow_drag(length, draft, cd_2d, nu_r, rho, out, n_strips=20):
    """Cross-flow drag by strip theory (MSS ``crossFlowDrag``), into ``out`` (6,).

    The hull of ``length`` (m) is cut into ``n_strips`` strips at
    ``x_L = -L/2, -L/2 + dx, ..., L/2`` (``n_strips + 1`` points, as MATLAB's
    colon); each contributes ``-rho/2 T Cd |v_r + x_L r| (v_r + x_L r) dx`` in
    sway (and the same with ``w_r``, ``q`` in heave), with moments about CO.
    ``draft`` T (m) is the projected height, ``cd_2d`` the 2-D drag coefficient
    (:func:`cylinder_drag` or :func:`hoerner_drag`), ``rho`` the density (MSS: 1025).
    """
    dx = length / n_strips
    v_r = nu_r[1]
    w_r = nu_r[2]
    q = nu_r[4]
    r = nu_r[5]
    sum_h = 0.0
    sum_v = 0.0
    sum_hx = 0.0
    sum_vx = 0.0
    for i in range(n_strips + 1):
        x_l = -0.5 * length + i * dx
        vh = v_r + x_l * r
        vv = w_r + x_l * q
        u_h = abs(vh) * vh
        u_v = abs(vv) * vv
        sum_h += u_h
        sum_v += u_v
        sum_hx += x_l * u_h
        sum_vx += x_l * u_v
    k = -0.5 * rho * draft * cd_2d * dx
    out[0] = 0.0
    out[1] = k * sum_h
    out[2] = k * sum_v
    out[3] = 0.0
    out[4] = k * sum_vx
    out[5] = k * sum_hx


@compiled(cache=False)
def current_in_body(v_c, beta_c, psi):
    """Horizontal ocean current in BODY: ``(u_c, v_c)`` (m/s), as MSS's AUV models.

    ``v_c`` (m/s) is the current speed and ``beta_c`` (rad) its direction in
    NED (the direction it flows towards, from north); ``psi`` is the yaw (rad).
    The vehicle's roll and pitch are ignored, as in MSS.  Its BODY rate of
    change is ``[r v_c, -r u_c, 0, 0, 0, 0]``.
    """
    return v_c * math.cos(beta_c - psi), v_c * math.sin(beta_c - psi)


@compiled(cache=False)
def first_order_approach(x, x_target, decay):
    """One step of ``x -> x_target`` with ``decay = exp(-h w)``: ``decay x + (1 - decay) x_target``.

    MSS's time-varying current (SIMremus100 mode 4) moves its speed and
    direction this way (``w`` the bandwidth in rad/s, ``h`` the step in s).
    """
    return decay * x + (1.0 - decay) * x_target
