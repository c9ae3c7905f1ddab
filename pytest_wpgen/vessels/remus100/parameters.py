"""Physical parameters of the Remus 100 (MSS ``remus100.m``; Allen et al. 2000) and the constants the
compiled model reads.  SI units (m, kg, s, N), angles in rad."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...frozen import frozen
from ..base import record_type
from .hull import dmtrx_submerged, gravity, imlay61, spheroid

__all__ = ["Remus100Parameters", "ModelConstants", "ModelRecord", "N_STRIPS"]

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class Remus100Parameters:
    """Physical parameters of the Remus 100 (``remus100.m``; Allen et al. 2000, Fossen 2027).

    SI units (m, kg, s, N), angles in rad.  The hull is a prolate spheroid with
    semi-axes ``a = spheroid_scale L / 2`` and ``b = spheroid_scale D / 2`` (the
    scale gives m = 31.9 kg).  Derived matrices (``mass_matrix`` etc.) are
    computed once, when the parameters are built.
    """

    length: float = 1.6                 # L_auv (m)
    diameter: float = 0.19              # D_auv (m)
    spheroid_scale: float = 1.0096      # semi-axis scale of the spheroid hull (-)
    r44: float = 0.3                    # added roll inertia A44 = r44 Ix (-)
    z_g: float = 0.02                   # CG below CO, r_bG = [0, 0, z_g] (m); r_bB = 0
    rho: float = 1026.0                 # water density for propeller, fins, lift/drag, added mass
    rho_hull: float = 1025.0            # water density of the spheroid mass and cross-flow drag
    latitude: float = 63.446827 * _DEG  # latitude for gravity (rad), Trondheim
    cd_hull: float = 0.42               # hull drag coefficient on the frontal area (Allen et al.)
    planform_ratio: float = 0.7         # planform S = ratio L D (m^2)
    d_prop: float = 0.14                # propeller diameter (m), 5.5 in
    t_prop: float = 0.1                 # thrust deduction (-)
    wake_factor: float = 0.944          # advance speed Va = wake_factor U (m/s)
    ja_max: float = 0.6632              # advance number at 2.5 m/s and 1525 RPM (-)
    kt_0: float = 0.4566                # thrust coefficient at Ja = 0
    kq_0: float = 0.0700                # torque coefficient at Ja = 0
    kt_max: float = 0.1798              # thrust coefficient at Ja_max
    kq_max: float = 0.0312              # torque coefficient at Ja_max
    roll_moment_scale: float = 0.1      # propeller roll moment scaled down ("to match experiments")
    s_fin: float = 0.00665              # area of one fin (m^2); rudder and stern planes are 2 S_fin
    cl_delta_r: float = 0.5             # rudder lift coefficient (-)
    cl_delta_s: float = 0.7             # stern-plane lift coefficient (-)
    t_surge: float = 20.0               # T1, linear-damping time constant in surge (s)
    t_sway: float = 20.0                # T2 (= T3 in heave) (s)
    t_yaw: float = 1.0                  # T6 (s)
    zeta_roll: float = 0.3              # zeta4, relative damping in roll (-)
    zeta_pitch: float = 0.8             # zeta5, relative damping in pitch (-)
    surge_damping_decay: float = 3.0    # D11 scaled by exp(-decay U_g) (s/m)
    delta_max: float = 20.0 * _DEG      # fin saturation in the model (rad)
    n_max: float = 1525.0               # propeller saturation in the model (RPM)
    n_strips: int = 20                  # strips of the cross-flow drag integral (MSS: 20; the kernel's)

    def __post_init__(self):
        if self.n_strips != N_STRIPS:
            raise ValueError(f"Remus100Parameters.n_strips must be {N_STRIPS} (MSS crossFlowDrag; the batched "
                             f"kernel sums its {N_STRIPS + 1} stations written out); got {self.n_strips!r}")
        a = self.spheroid_scale * self.length / 2.0
        b = self.spheroid_scale * self.diameter / 2.0
        r_bg = np.array([0.0, 0.0, self.z_g])
        r_bb = np.zeros(3)
        mrb, mass, inertia = spheroid(a, b, r_bg, rho=self.rho_hull)
        ma = imlay61(a, b, self.r44, rho=self.rho)
        weight = mass * gravity(self.latitude)
        m_total = mrb + ma
        damping = np.diag(dmtrx_submerged(self.t_surge, self.t_sway, self.t_yaw, self.zeta_roll,
                                          self.zeta_pitch, mrb, ma, weight, r_bg, r_bb)).copy()
        derived = {
            "semi_axes": (a, b),
            "mass": mass,
            "weight": weight,
            "inertia": inertia,
            "r_bg": r_bg,
            "r_bb": r_bb,
            "rigid_body_mass": mrb,
            "added_mass": ma,
            "mass_matrix": m_total,
            "mass_matrix_inverse": np.linalg.inv(m_total),
            "linear_damping": damping,
        }
        for key, value in derived.items():
            object.__setattr__(self, "_" + key, frozen(value) if isinstance(value, np.ndarray) else value)

    # derived, read-only ------------------------------------------------------
    @property
    def semi_axes(self) -> tuple[float, float]:
        """Spheroid semi-axes (a, b) (m)."""
        return self._semi_axes

    @property
    def mass(self) -> float:
        """Rigid-body mass m (kg), 31.9 kg by default."""
        return self._mass

    @property
    def weight(self) -> float:
        """W = m g (N); the vehicle is neutrally buoyant, B = W."""
        return self._weight

    @property
    def mass_matrix(self) -> np.ndarray:
        """M = MRB + MA (6x6) about CO; ``mass_matrix[4, 4]`` = 7.82735 sets the pitch gains."""
        return self._mass_matrix

    @property
    def rigid_body_mass(self) -> np.ndarray:
        """MRB (6x6) about CO."""
        return self._rigid_body_mass

    @property
    def added_mass(self) -> np.ndarray:
        """MA (6x6), Imlay (1961)."""
        return self._added_mass

    @property
    def linear_damping(self) -> np.ndarray:
        """Diagonal of the linear damping D (6,) before the surge fade-out exp(-3 U_g)."""
        return self._linear_damping

    def compiled_body(self):
        """The arrays the compiled model reads: (M^-1, MA, D diagonal, I_g, r_bG, r_bB)."""
        return (self._mass_matrix_inverse, self._added_mass, self._linear_damping,
                self._inertia, self._r_bg, self._r_bb)

    def compiled_constants(self) -> "ModelConstants":
        """The scalar constants the compiled model reads."""
        a, _ = self._semi_axes
        span = self.diameter
        planform = self.planform_ratio * self.length * self.diameter
        return ModelConstants(
            mass=self._mass,
            weight=self._weight,
            buoyancy=self._weight,
            length=self.length,
            diameter=self.diameter,
            span=span,
            planform=planform,
            cd_0=self.cd_hull * math.pi * self._semi_axes[1] ** 2 / planform,
            rho=self.rho,
            rho_hull=self.rho_hull,
            d_prop=self.d_prop,
            t_prop=self.t_prop,
            wake_factor=self.wake_factor,
            ja_max=self.ja_max,
            kt_0=self.kt_0,
            kq_0=self.kq_0,
            kt_max=self.kt_max,
            kq_max=self.kq_max,
            roll_moment_scale=self.roll_moment_scale,
            fin_area=2.0 * self.s_fin,
            cl_delta_r=self.cl_delta_r,
            cl_delta_s=self.cl_delta_s,
            x_r=-a,
            x_s=-a,
            surge_damping_decay=self.surge_damping_decay,
            delta_max=self.delta_max,
            n_max=self.n_max,
            n_strips=self.n_strips,
        )


@dataclass(frozen=True)
class ModelConstants:
    """The scalars of :class:`Remus100Parameters` as the compiled model reads them."""

    mass: float
    weight: float
    buoyancy: float
    length: float
    diameter: float
    span: float
    planform: float
    cd_0: float
    rho: float
    rho_hull: float
    d_prop: float
    t_prop: float
    wake_factor: float
    ja_max: float
    kt_0: float
    kq_0: float
    kt_max: float
    kq_max: float
    roll_moment_scale: float
    fin_area: float
    cl_delta_r: float
    cl_delta_s: float
    x_r: float
    x_s: float
    surge_damping_decay: float
    delta_max: float
    n_max: float
    n_strips: float


ModelRecord = record_type(ModelConstants, "ModelRecord")
N_STRIPS = 20             # MSS crossFlowDrag: 20 strips, 21 stations
