"""Physical parameters of the NPS AUV (MSS ``npsauv.m``; Healey & Lienard 1993) and the matrices derived
from them.  SI units: m, kg m^2, N, kg/m^3, s; fin limits in rad, propeller limit in RPM."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..base import record_type

__all__ = ["HealeyLienardDerivatives", "DerivativesRecord", "NPSAUVParameters", "strip_positions"]

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class HealeyLienardDerivatives:
    """Non-dimensional hydrodynamic derivatives of the NPS AUV (Healey & Lienard 1993).

    Names as in MSS ``npsauv.m``: ``Xqds`` is X_{q delta_s}, ``Xqdb2`` the
    coefficient of one bow plane (the two bow planes share it), the suffix ``n``
    marks a propulsion (``epsilon``) term.  Prime system: forces scale with
    ``r_2 u^2``, ``r_3 u q`` ..., moments one power of L higher.
    """

    Xpp: float = 7.0e-3
    Xqq: float = -1.5e-2
    Xrr: float = 4.0e-3
    Xpr: float = 7.5e-4
    Xudot: float = -7.6e-3
    Xwq: float = -2.0e-1
    Xvp: float = -3.0e-3
    Xvr: float = 2.0e-2
    Xqds: float = 2.5e-2
    Xqdb2: float = -1.3e-3
    Xrdr: float = -1.0e-3
    Xvv: float = 5.3e-2
    Xww: float = 1.7e-1
    Xvdr: float = 1.7e-3
    Xwds: float = 4.6e-2
    Xwdb2: float = 0.5e-2
    Xdsds: float = -1.0e-2
    Xdrdr: float = -1.0e-2
    Xqdsn: float = 2.0e-3
    Xwdsn: float = 3.5e-3
    Xdsdsn: float = -1.6e-3

    Ypdot: float = 1.2e-4
    Yrdot: float = 1.2e-3
    Ypq: float = 4.0e-3
    Yqr: float = -6.5e-3
    Yvdot: float = -5.5e-2
    Yp: float = 3.0e-3
    Yr: float = 3.0e-2
    Yvq: float = 2.4e-2
    Ywp: float = 2.3e-1
    Ywr: float = -1.9e-2
    Yv: float = -1.0e-1
    Yvw: float = 6.8e-2
    Ydr: float = 2.7e-2

    Zqdot: float = -6.8e-3
    Zpp: float = 1.3e-4
    Zpr: float = 6.7e-3
    Zrr: float = -7.4e-3
    Zwdot: float = -2.4e-1
    Zq: float = -1.4e-1
    Zvp: float = -4.8e-2
    Zvr: float = 4.5e-2
    Zw: float = -3.0e-1
    Zvv: float = -6.8e-2
    Zds: float = -7.3e-2
    Zdb2: float = -1.3e-2
    Zqn: float = -2.9e-3
    Zwn: float = -5.1e-3
    Zdsn: float = -1.0e-2

    Kpdot: float = -1.0e-3
    Krdot: float = -3.4e-5
    Kpq: float = -6.9e-5
    Kqr: float = 1.7e-2
    Kvdot: float = 1.2e-4
    Kp: float = -1.1e-2
    Kr: float = -8.4e-4
    Kvq: float = -5.1e-3
    Kwp: float = -1.3e-4
    Kwr: float = 1.4e-2
    Kv: float = 3.1e-3
    Kvw: float = -1.9e-1
    Kdb2: float = 0.0
    Kpn: float = -5.7e-4
    Kprop: float = 0.0

    Mqdot: float = -1.7e-2
    Mpp: float = 5.3e-5
    Mpr: float = 5.0e-3
    Mrr: float = 2.9e-3
    Mwdot: float = -6.8e-3
    Muq: float = -6.8e-2
    Mvp: float = 1.2e-3
    Mvr: float = 1.7e-2
    Muw: float = 1.0e-1
    Mvv: float = -2.6e-2
    Mds: float = -4.1e-2
    Mdb2: float = 3.5e-3
    Mqn: float = -1.6e-3
    Mwn: float = -2.9e-3
    Mdsn: float = -5.2e-3

    Npdot: float = -3.4e-5
    Nrdot: float = -3.4e-3
    Npq: float = -2.1e-2
    Nqr: float = 2.7e-3
    Nvdot: float = 1.2e-3
    Np: float = -8.4e-4
    Nr: float = -1.6e-2
    Nvq: float = -1.0e-2
    Nwp: float = -1.7e-2
    Nwr: float = 7.4e-3
    Nv: float = -7.4e-3
    Nvw: float = -2.7e-2
    Ndr: float = -1.3e-2
    Nprop: float = 0.0

    def added_mass(self) -> np.ndarray:
        """The non-dimensional added-mass matrix ``-[X_udot ...; ...; 0 N_vdot 0 N_pdot 0 N_rdot]`` (6x6)."""
        return -np.array([
            [self.Xudot, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, self.Yvdot, 0.0, self.Ypdot, 0.0, self.Yrdot],
            [0.0, 0.0, self.Zwdot, 0.0, self.Zqdot, 0.0],
            [0.0, self.Kvdot, 0.0, self.Kpdot, 0.0, self.Krdot],
            [0.0, 0.0, self.Mwdot, 0.0, self.Mqdot, 0.0],
            [0.0, self.Nvdot, 0.0, self.Npdot, 0.0, self.Nrdot],
        ])


def strip_positions(length: float, n_sections: int) -> np.ndarray:
    """Stations ``x_L = -L/2 : L/n : L/2`` (m) of the cross-flow strip integral.

    Computed as Octave evaluates a range in a ``for`` loop: ``base + i * inc``
    with the last element clipped to the limit, so the stations (and the drag)
    round as in MSS (the middle station is 4.4e-16 m, not 0).
    """
    base = -length / 2.0
    inc = length / n_sections
    limit = length / 2.0
    count = n_sections + 1
    stations = np.array([base + i * inc for i in range(count)])
    stations[0] = base
    if stations[-1] >= limit:
        stations[-1] = limit
    stations.setflags(write=False)
    return stations


@dataclass(frozen=True)
class NPSAUVParameters:
    """Physical parameters of the NPS AUV (``npsauv.m``) and the matrices derived from them.

    SI units: m, kg m^2, N, kg/m^3, s; fin limits in rad, propeller limit in RPM.
    ``r_bg``/``r_bb`` are the centres of gravity and buoyancy in BODY (m).  The
    derived ``mass`` (kg), ``mass_matrix`` M = M_RB + M_A (6x6), its inverse
    and the control-surface input matrix ``b_delta`` (2x4, pitch and yaw
    moments per rad, ``[tau5, tau6] = u^2 B_delta delta``) are computed once.
    """

    length: float = 5.3
    g: float = 9.81
    r_bg: tuple[float, float, float] = (0.0, 0.0, 0.061)
    r_bb: tuple[float, float, float] = (0.0, 0.0, 0.0)
    weight: float = 53400.0
    buoyancy: float = 53400.0
    rho: float = 1025.0
    I_x: float = 2038.0
    I_y: float = 13587.0
    I_z: float = 13587.0
    I_xy: float = -13.58
    I_yz: float = -13.58
    I_xz: float = -13.58
    C_dy: float = 0.5               # cross-flow drag coefficient, sway
    C_dz: float = 0.6               # cross-flow drag coefficient, heave
    H_x: float = 0.53               # average height of the block-shaped body (m)
    B_x: float = 0.53               # average width (m)
    n_sections: int = 10            # cross-flow strips: n_sections + 1 stations
    eps_drag: float = 1e-6          # keeps the strip's cross-flow speed > 0 (m/s)
    C_d0: float = 0.00385           # propeller/hull thrust-resistance coefficient
    eps_prop: float = 1e-10         # keeps u + eps_prop != 0 (m/s)
    t_actuator: float = 0.1         # time constant of all five actuators (s)
    delta_max: float = 20.0 * _DEG  # fin limits (rad)
    n_max: float = 1500.0           # propeller limit (RPM)
    derivatives: HealeyLienardDerivatives = field(default_factory=HealeyLienardDerivatives)

    mass: float = field(init=False, repr=False, compare=False)
    mass_matrix: np.ndarray = field(init=False, repr=False, compare=False)
    mass_matrix_inverse: np.ndarray = field(init=False, repr=False, compare=False)
    b_delta: np.ndarray = field(init=False, repr=False, compare=False)
    stations: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        for name in ("length", "g", "weight", "buoyancy", "rho", "I_x", "I_y", "I_z",
                     "t_actuator", "delta_max", "n_max"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"NPSAUVParameters.{name} must be a positive number; got {value!r}")
        if int(self.n_sections) != self.n_sections or self.n_sections < 1:
            raise ValueError(f"NPSAUVParameters.n_sections must be an integer >= 1; got {self.n_sections!r}")
        mass = self.weight / self.g
        m = _mass_matrix(self, mass)
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "mass_matrix", m)
        m_inv = np.linalg.inv(m)
        m_inv.setflags(write=False)
        object.__setattr__(self, "mass_matrix_inverse", m_inv)
        object.__setattr__(self, "b_delta", _b_delta(self))
        object.__setattr__(self, "stations", strip_positions(self.length, self.n_sections))

    def prime(self, k: int) -> float:
        """Prime-system scale ``r_k = (1/2) rho L^k``."""
        return (1 / 2) * self.rho * self.length ** k


def _mass_matrix(p: NPSAUVParameters, mass: float) -> np.ndarray:
    """M = M_RB + M_A (6x6), with M_A = r_3 T^-1 M_A' T^-1 and T^-1 = diag(1, 1, 1, L, L, L)."""
    x_g, y_g, z_g = p.r_bg
    s_rg = np.array([[0.0, -z_g, y_g], [z_g, 0.0, -x_g], [-y_g, x_g, 0.0]])
    inertia = np.array([[p.I_x, -p.I_xy, -p.I_xz],
                        [-p.I_xy, p.I_y, -p.I_yz],
                        [-p.I_xz, -p.I_yz, p.I_z]])
    m_rb = np.block([[mass * np.eye(3), -mass * s_rg], [mass * s_rg, inertia]])
    scale = np.array([1.0, 1.0, 1.0, p.length, p.length, p.length])
    m_a_prime = p.derivatives.added_mass()
    r_3 = p.prime(3)
    m_a = np.empty((6, 6))
    for i in range(6):          # (r3 T^-1) M_A' T^-1, a row then a column scaling
        for j in range(6):
            m_a[i, j] = ((r_3 * scale[i]) * m_a_prime[i, j]) * scale[j]
    m = m_rb + m_a
    m.setflags(write=False)
    return m


def _b_delta(p: NPSAUVParameters) -> np.ndarray:
    """B_delta (2x4): ``[tau5, tau6] = u^2 B_delta [delta_r, delta_s, delta_bp, delta_bs]``.

    As MSS's ``[~,~,M,B_delta] = npsauv()``, evaluated at rest where the
    propulsion factor ``epsilon`` is -1.
    """
    d = p.derivatives
    r_3 = p.prime(3)
    epsilon = -1.0
    b = np.array([
        [0.0, r_3 * d.Mdsn * epsilon + r_3 * d.Mds, r_3 * d.Mdb2, r_3 * d.Mdb2],
        [r_3 * d.Ndr, 0.0, 0.0, 0.0],
    ])
    b.setflags(write=False)
    return b


#: the hydrodynamic derivatives as the compiled model reads them
DerivativesRecord = record_type(HealeyLienardDerivatives, "DerivativesRecord")
