"""Shared 6-DOF hydrodynamics helpers (MSS ``LIBRARY/modeling`` and ``HYDRO``).

Two kinds of functions live here:

* **construction-time** helpers in plain numpy, run once when a vessel's
  parameters are built: :func:`gravity`, :func:`hmtrx`, :func:`spheroid`,
  :func:`imlay61`, :func:`dmtrx_submerged`;
* **per-step** helpers compiled with :func:`~pytest_wpgen.vessels.jit.compiled` that never
  allocate: matrices and vectors are written into caller-provided ``out``
  arrays (:func:`m2c`, :func:`spheroid_crb`, :func:`grvect`, :func:`gvect`,
  :func:`coeff_lift_drag`, :func:`force_lift_drag`, :func:`cylinder_drag`,
  :func:`cylinder_kappa`, :func:`hoerner_drag`, :func:`cross_flow_drag`,
  :func:`current_in_body`, :func:`first_order_approach`, :func:`matvec6`).

Conventions (Fossen 2021): generalized velocity ``nu = [u v w p q r]`` in BODY
(m/s, rad/s) about the body-fixed origin CO; forces in N, moments in N m; NED
positions in m (z down); angles in rad; ``r_bg``/``r_bb`` are the centres of
gravity and buoyancy relative to CO in BODY (m).  Water density ``rho`` in
kg/m^3 (MSS uses 1025 in some helpers and 1026 in others; the defaults, or the
value the caller passes, follow each MSS function).
"""

from __future__ import annotations

import math

import numpy as np

from .jit import compiled

__all__ = [
    "gravity", "hmtrx", "spheroid", "imlay61", "dmtrx_submerged",
    "m2c", "spheroid_crb", "grvect", "gvect", "coeff_lift_drag", "force_lift_drag",
    "cylinder_drag", "cylinder_kappa", "hoerner_drag", "cross_flow_drag", "current_in_body",
    "first_order_approach", "matvec6",
]


def _frozen(rows) -> np.ndarray:
    a = np.array(rows, dtype=np.float64)
    a.setflags(write=False)
    return a


# DNV-RP-C205 drag of a smooth circular cylinder: (Reynolds number, Cd), HYDRO/cylinderDrag.m.
_CYLINDER_CD = _frozen([
    (10211.0405297256, 1.20769), (15543.5423211490, 1.20369), (24434.8681540938, 1.20823),
    (35719.8807222993, 1.21060), (60880.7508493947, 1.21093), (86174.7436190610, 1.20901),
    (118086.431856986, 1.21134), (149262.255516420, 1.21148), (214708.876786124, 1.21171),
    (230940.445891927, 1.20109), (271581.385758833, 1.16918), (297098.185911873, 1.11163),
    (325252.018159382, 1.00926), (361942.848517458, 0.89411), (409798.156149477, 0.70855),
    (475302.392082697, 0.53155), (524734.960427919, 0.40785), (578921.928291835, 0.32683),
    (638292.879987135, 0.28422), (744046.366191920, 0.29711), (853237.628592033, 0.32280),
    (1068685.70450627, 0.38909), (1393381.37138896, 0.47033), (1831850.38455424, 0.53878),
    (2258395.50114555, 0.58372), (2899011.91287642, 0.62868), (3663279.03082383, 0.64803),
    (4937305.49552761, 0.67808),
])
# Finite-length reduction factor kappa(L/B) below / above the critical Reynolds number 2e5.
_KAPPA_SUBCRITICAL = _frozen([(2, 0.58), (5, 0.62), (10, 0.68), (20, 0.74), (40, 0.82),
                              (50, 0.87), (100, 0.98)])
_KAPPA_SUPERCRITICAL = _frozen([(2, 0.80), (5, 0.80), (10, 0.82), (20, 0.90), (40, 0.98),
                                (50, 0.99), (100, 1.00)])
_RE_CRITICAL = 2e5
# Hoerner's 2-D cross-flow drag of a ship section: (B / 2T, Cd), crossFlowDrag.m.
_HOERNER_CD = _frozen([
    (0.0108623, 1.96608), (0.176606, 1.96573), (0.353025, 1.89756), (0.451863, 1.78718),
    (0.472838, 1.58374), (0.492877, 1.27862), (0.493252, 1.21082), (0.558473, 1.08356),
    (0.646401, 0.998631), (0.833589, 0.87959), (0.988002, 0.828415), (1.30807, 0.759941),
    (1.63918, 0.691442), (1.85998, 0.657076), (2.31288, 0.630693), (2.59998, 0.596186),
    (3.00877, 0.586846), (3.45075, 0.585909), (3.7379, 0.559877), (4.00309, 0.559315),
])


# ---------------------------------------------------------------------------
# construction-time helpers (numpy)
# ---------------------------------------------------------------------------
def gravity(latitude: float) -> float:
    """Gravity (m/s^2) at geodetic ``latitude`` (rad), WGS-84 (MSS ``gravity``)."""
    s2 = math.sin(latitude) ** 2
    return 9.7803253359 * (1.0 + 0.001931850400 * s2) / math.sqrt(1.0 - 0.006694384442 * s2)


def _skew(a) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def hmtrx(r) -> np.ndarray:
    """6x6 system transformation H(r) = [[I, S(r)'], [0, I]] (MSS ``Hmtrx``).

    Moves a generalized velocity from the point ``r`` (m, BODY) to CO:
    ``M_CO = H' M_r H``.
    """
    h = np.eye(6)
    h[:3, 3:] = _skew(r).T
    return h


def spheroid(a: float, b: float, r_bg, rho: float = 1025.0):
    """Rigid-body mass of a prolate spheroid with semi-axes ``a`` > ``b`` (m), MSS ``spheroid``.

    Returns ``(MRB, m, inertia)``: the 6x6 rigid-body mass matrix about CO with
    the CG at ``r_bg`` (m, BODY), the mass ``m = 4/3 pi rho a b^2`` (kg) and the
    principal moments of inertia about the CG ``[Ix, Iy, Iz]`` (kg m^2).  The
    velocity-dependent Coriolis matrix is :func:`spheroid_crb`.
    """
    m = 4.0 / 3.0 * math.pi * rho * a * b ** 2
    ix = 2.0 / 5.0 * m * b ** 2
    iy = 1.0 / 5.0 * m * (a ** 2 + b ** 2)
    inertia = np.array([ix, iy, iy])
    h = hmtrx(np.asarray(r_bg, dtype=np.float64))
    mrb = h.T @ np.diag([m, m, m, ix, iy, iy]) @ h
    return mrb, m, inertia


def imlay61(a: float, b: float, r44: float = 0.0, rho: float = 1026.0) -> np.ndarray:
    """6x6 added mass MA of a prolate spheroid (Imlay 1961), MSS ``imlay61``.

    ``a`` > ``b`` > 0 are the semi-axes (m); the added roll inertia is
    ``r44 * Ix`` (a slender spheroid has none in theory).  The Coriolis matrix
    of the added mass is ``m2c(MA, nu_r)``.
    """
    if not (a > b > 0.0):
        raise ValueError(f"imlay61 needs semi-axes a > b > 0; got a = {a}, b = {b}")
    m = 4.0 / 3.0 * math.pi * rho * a * b ** 2
    ix = 2.0 / 5.0 * m * b ** 2
    iy = 1.0 / 5.0 * m * (a ** 2 + b ** 2)
    e = math.sqrt(1.0 - (b / a) ** 2)
    log_term = math.log((1.0 + e) / (1.0 - e))
    alpha_0 = 2.0 * (1.0 - e ** 2) / e ** 3 * (0.5 * log_term - e)
    beta_0 = 1.0 / e ** 2 - (1.0 - e ** 2) / (2.0 * e ** 3) * log_term
    k1 = alpha_0 / (2.0 - alpha_0)
    k2 = beta_0 / (2.0 - beta_0)
    k_prime = e ** 4 * (beta_0 - alpha_0) / (
        (2.0 - e ** 2) * (2.0 * e ** 2 - (2.0 - e ** 2) * (beta_0 - alpha_0)))
    return np.diag([m * k1, m * k2, m * k2, r44 * ix, k_prime * iy, k_prime * iy])


def dmtrx_submerged(t1: float, t2: float, t6: float, zeta4: float, zeta5: float,
                    mrb: np.ndarray, ma: np.ndarray, weight: float, r_bg, r_bb) -> np.ndarray:
    """Linear damping of a submerged vehicle (MSS ``Dmtrx`` with hydrostatics ``[W r_bg r_bb]``).

    Time constants ``t1`` (surge), ``t2`` (sway and heave), ``t6`` (yaw) in s
    and relative damping ratios ``zeta4`` (roll), ``zeta5`` (pitch), with the
    natural frequencies ``sqrt(W (z_g - z_b) / M_ii)``.  Returns the 6x6
    diagonal matrix (N s/m, N m s/rad).
    """
    m = mrb + ma
    bg_z = r_bg[2] - r_bb[2]
    w4 = math.sqrt(weight * bg_z / m[3, 3])
    w5 = math.sqrt(weight * bg_z / m[4, 4])
    return np.diag([m[0, 0] / t1, m[1, 1] / t2, m[2, 2] / t2,
                    m[3, 3] * 2.0 * zeta4 * w4, m[4, 4] * 2.0 * zeta5 * w5, m[5, 5] / t6])


# ---------------------------------------------------------------------------
# per-step helpers (compiled, no allocation)
# ---------------------------------------------------------------------------
@compiled
def matvec6(a, x, out):
    """``out = a @ x`` for a 6x6 matrix ``a`` and a (6,) vector ``x``."""
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += a[i, j] * x[j]
        out[i] = acc


@compiled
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


@compiled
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


@compiled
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


@compiled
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


@compiled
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


@compiled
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


@compiled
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


@compiled
def _interp_clamped(table, x):
    """Linear interpolation in a (n, 2) table sorted on column 0, clamped at both ends."""
    n = table.shape[0]
    if x <= table[0, 0]:
        return table[0, 1]
    if x >= table[n - 1, 0]:
        return table[n - 1, 1]
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if table[mid, 0] <= x:
            lo = mid
        else:
            hi = mid
    x0 = table[lo, 0]
    y0 = table[lo, 1]
    return y0 + (table[hi, 1] - y0) * (x - x0) / (table[hi, 0] - x0)


@compiled
def cylinder_kappa(length, beam, subcritical):
    """Finite-length factor kappa(L/B) of DNV-RP-C205 (sub- or supercritical flow)."""
    if subcritical:
        return _interp_clamped(_KAPPA_SUBCRITICAL, length / beam)
    return _interp_clamped(_KAPPA_SUPERCRITICAL, length / beam)


@compiled
def cylinder_drag(length, beam, v_r, w_r):
    """2-D cross-flow drag coefficient of a cylinder hull (MSS ``HYDRO/cylinderDrag``).

    ``Cd(Re) kappa(L/B)`` with ``Re = sqrt(v_r^2 + w_r^2) L / 1e-6`` (kinematic
    viscosity of water 1e-6 m^2/s); length and beam in m, relative sway and
    heave velocity in m/s.  Cd is clamped outside the DNV table; kappa switches
    tables at the critical Reynolds number 2e5.
    """
    re = math.sqrt(v_r * v_r + w_r * w_r) * length * 1e6
    cd = _interp_clamped(_CYLINDER_CD, re)
    return cd * cylinder_kappa(length, beam, re < _RE_CRITICAL)


@compiled
def hoerner_drag(beam, draft):
    """2-D cross-flow drag coefficient of a ship section after Hoerner (MSS ``Hoerner``)."""
    return _interp_clamped(_HOERNER_CD, beam / (2.0 * draft))


@compiled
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


@compiled
def current_in_body(v_c, beta_c, psi):
    """Horizontal ocean current in BODY: ``(u_c, v_c)`` (m/s), as MSS's AUV models.

    ``v_c`` (m/s) is the current speed and ``beta_c`` (rad) its direction in
    NED (the direction it flows towards, from north); ``psi`` is the yaw (rad).
    The vehicle's roll and pitch are ignored, as in MSS.  Its BODY rate of
    change is ``[r v_c, -r u_c, 0, 0, 0, 0]``.
    """
    return v_c * math.cos(beta_c - psi), v_c * math.sin(beta_c - psi)


@compiled
def first_order_approach(x, x_target, decay):
    """One step of ``x -> x_target`` with ``decay = exp(-h w)``: ``decay x + (1 - decay) x_target``.

    MSS's time-varying current (SIMremus100 mode 4) moves its speed and
    direction this way (``w`` the bandwidth in rad/s, ``h`` the step in s).
    """
    return decay * x + (1.0 - decay) * x_target
