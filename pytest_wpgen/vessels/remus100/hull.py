"""Shared 6-DOF hydrodynamics helpers (MSS ``LIBRARY/modeling`` and ``HYDRO``).

Construction-time helpers, run once when a vessel's parameters are built: :func:`gravity`,
:func:`hmtrx`, :func:`spheroid`, :func:`imlay61`, :func:`dmtrx_submerged` (numpy), and the
DNV-RP-C205 cylinder drag tables with :func:`cylinder_kappa`.  (The per-step helpers in MSS's
matrix form are the tests' reference models, ``tests/reference_models/hydro.py``.)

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

from ..kernel.jit import compiled

__all__ = ["gravity", "hmtrx", "spheroid", "imlay61", "dmtrx_submerged", "cylinder_kappa", "CYLINDER_CD",
           "RE_CRITICAL"]


def _frozen(rows) -> np.ndarray:
    a = np.array(rows, dtype=np.float64)
    a.setflags(write=False)
    return a


# DNV-RP-C205 drag of a smooth circular cylinder: (Reynolds number, Cd), HYDRO/cylinderDrag.m.
CYLINDER_CD = _frozen([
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
RE_CRITICAL = 2e5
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


