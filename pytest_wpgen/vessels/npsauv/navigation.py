"""The NPS AUV's navigation under test (MSS ``SIMnpsauv.m``, ControlFlag 2): its parameters, the MIMO
PID gains by pole placement, the control allocation and the propeller command.

3-D adaptive LOS guidance (:func:`..gnc.guidance.alos_3d_track`) and two LOS observers give the
pitch and yaw references; the PID moments (:func:`..gnc.autopilots.pid_moment`) are allocated to
the rudder, the stern plane and the two bow planes by a weighted pseudo-inverse (:func:`allocate`).
Distances in m, angles in rad, frequencies in rad/s, propeller speeds in RPM.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Real

import numpy as np

from ..base import check_parameters
from ..gnc.saturation import sat
from ..kernel.jit import compiled

__all__ = ["PIDGains", "NPSAUVNavigation", "allocation_matrix", "allocate", "propeller_command"]

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class PIDGains:
    """MIMO PID gains for the pitch (theta) and yaw (psi) moments (N m per rad, rad/s, rad s)."""

    kp_theta: float
    kd_theta: float
    ki_theta: float
    kp_psi: float
    kd_psi: float
    ki_psi: float


@dataclass(frozen=True)
class NPSAUVNavigation:
    """The navigation under test: ALOS guidance, LOS observers, PID and allocation (SIMnpsauv).

    Distances in m, angles in rad, frequencies in rad/s, propeller speeds in RPM.
    The PID gains follow from pole placement on the pitch and yaw inertias
    (:meth:`pid_gains`); the allocation weights ``W = diag(allocation_weights)``
    make the rudder and stern plane 5 times as expensive as the bow planes.
    """

    delta_h: float = 20.0               # horizontal look-ahead distance Delta_h (m)
    delta_v: float = 20.0               # vertical look-ahead distance Delta_v (m)
    gamma_h: float = 0.001              # adaptation gain, horizontal crab angle
    gamma_v: float = 0.001              # adaptation gain, vertical crab angle
    m_theta: float = 20.0 * _DEG        # bound on the crab-angle estimates M_theta (rad)
    r_switch: float = 5.0               # radius of the sphere of acceptance R_switch (m)
    k_f: float = 0.4                    # LOS observer gain
    wn_theta: float = 0.6               # closed-loop natural frequency, pitch (rad/s)
    zeta_theta: float = 0.8             # closed-loop damping ratio, pitch
    wn_psi: float = 1.0                 # closed-loop natural frequency, yaw (rad/s)
    zeta_psi: float = 0.8               # closed-loop damping ratio, yaw
    allocation_weights: tuple[float, float, float, float] = (5.0, 5.0, 1.0, 1.0)
    fin_max: float = 20.0 * _DEG        # command limit of the four fins (rad)
    n_max: float = 1500.0               # propeller command limit (RPM)
    n_target: float = 1300.0            # propeller target speed (RPM)
    n_increment: float = 1.0            # RPM added to the actual speed while below target

    def __post_init__(self):
        check_parameters(self, positive=("delta_h", "delta_v", "gamma_h", "gamma_v", "m_theta", "r_switch", "k_f",
                                         "wn_theta", "zeta_theta", "wn_psi", "zeta_psi", "fin_max", "n_max"),
                         non_negative=("n_target", "n_increment"))
        try:
            weights = tuple(self.allocation_weights)
        except TypeError:
            weights = ()
        if len(weights) != 4 or not all(isinstance(w, Real) and not isinstance(w, bool)
                                        and math.isfinite(w) and w > 0 for w in weights):
            raise ValueError(
                f"NPSAUVNavigation.allocation_weights must be 4 positive numbers "
                f"(rudder, stern plane, port and starboard bow plane); got {self.allocation_weights!r}")
        object.__setattr__(self, "allocation_weights", tuple(float(w) for w in weights))
        if not 0.0 <= self.n_target <= self.n_max:
            raise ValueError(f"NPSAUVNavigation.n_target must be in [0, n_max = {self.n_max}] RPM; "
                             f"got {self.n_target!r}")

    def pid_gains(self, m_55: float, m_66: float) -> PIDGains:
        """Pole placement (Fossen 2021, Alg. 15.2) on the inertias ``M55`` (pitch), ``M66`` (yaw).

        ``Kp = M wn^2``, ``Kd = M 2 zeta wn``, ``Ki = Kp wn / 10``.
        """
        kp_theta = m_55 * self.wn_theta ** 2
        kp_psi = m_66 * self.wn_psi ** 2
        return PIDGains(
            kp_theta=kp_theta, kd_theta=m_55 * (2 * self.zeta_theta * self.wn_theta),
            ki_theta=(1 / 10) * kp_theta * self.wn_theta,
            kp_psi=kp_psi, kd_psi=m_66 * (2 * self.zeta_psi * self.wn_psi),
            ki_psi=(1 / 10) * kp_psi * self.wn_psi,
        )


def allocation_matrix(b_delta: np.ndarray, weights) -> np.ndarray:
    """Weighted pseudo-inverse ``B+ = W^-1 B' (B W^-1 B')^-1`` (4x2; Fossen 2021, sec. 11.2.2).

    ``[delta_r, delta_s, delta_bp, delta_bs] = B+ [tau5, tau6] / u^2``.  For the
    NPS AUV ``B W^-1 B'`` is diagonal and is inverted entry by entry, which is
    exactly what MSS's ``invQR`` yields for a diagonal matrix.
    """
    b = np.asarray(b_delta, dtype=np.float64)
    w_inv = 1.0 / np.asarray(weights, dtype=np.float64)
    b_w = b * w_inv                                 # B W^-1
    gram = np.empty((2, 2))
    for i in range(2):
        for j in range(2):
            acc = 0.0
            for k in range(4):
                acc = acc + b_w[i, k] * b[j, k]
            gram[i, j] = acc
    if gram[0, 1] == 0.0 and gram[1, 0] == 0.0:
        gram_inv = np.diag(1.0 / np.diag(gram))
    else:
        gram_inv = np.linalg.inv(gram)
    pseudo = np.empty((4, 2))
    for i in range(4):
        for j in range(2):
            pseudo[i, j] = b_w[0, i] * gram_inv[0, j] + b_w[1, i] * gram_inv[1, j]
    pseudo.setflags(write=False)
    return pseudo


@compiled(inline="always")
def allocate(u, tau_pitch, tau_yaw, b_pseudo, fin_max):
    """Fin commands ``sat(B+ [tau5, tau6] / u^2, fin_max)`` (rad), as MSS orders it.

    ``b_pseudo`` is the (4, 2) pseudo-inverse as a row-major 8-tuple.
    """
    inv_u2 = 1 / u ** 2
    return (sat(inv_u2 * b_pseudo[0] * tau_pitch + inv_u2 * b_pseudo[1] * tau_yaw, fin_max),
            sat(inv_u2 * b_pseudo[2] * tau_pitch + inv_u2 * b_pseudo[3] * tau_yaw, fin_max),
            sat(inv_u2 * b_pseudo[4] * tau_pitch + inv_u2 * b_pseudo[5] * tau_yaw, fin_max),
            sat(inv_u2 * b_pseudo[6] * tau_pitch + inv_u2 * b_pseudo[7] * tau_yaw, fin_max))


@compiled(inline="always")
def propeller_command(n, n_target, n_increment, n_max):
    """Propeller command (RPM): the actual speed, plus ``n_increment`` while below target, saturated."""
    return sat(n + n_increment if n < n_target else n, n_max)
