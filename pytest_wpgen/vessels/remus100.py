"""The Remus 100 AUV (L = 1.6 m, D = 19 cm, m = 31.9 kg) with MSS's 3-D ALOS navigation.

Ports MSS ``remus100.m`` (a spheroid hull with Imlay added mass, linear and
cross-flow damping, hull lift and drag, a tail rudder, stern planes and a
single-screw propeller, in a time-varying ocean current) driven as
``SIMremus100.m`` in ControlFlag 4 with KinematicsFlag 2: 3-D adaptive
line-of-sight guidance (ALOS3D) with a 5 m sphere of acceptance, two LOS
observers, an integral sliding-mode heading autopilot on the rudder and a PID
pitch autopilot on the stern planes, integrated with unit quaternions.

State (13): ``nu = [u, v, w, p, q, r]`` BODY velocities (m/s, rad/s) about the
centre of origin CO; ``p = [x_n, y_e, z_d]`` NED position of CO (m, z down);
``quat = [eta, eps1, eps2, eps3]`` the BODY-to-NED unit quaternion.
Inputs ``ui = [delta_r, delta_s, n]``: rudder and stern-plane angles (rad,
saturated at 20 deg by the model) and propeller speed (RPM, saturated at 1525).

One step of the loop (SIMremus100, mode 4), for every lane of a batch in lockstep
(:func:`_lane`, one plan per lane; a batch of one is :meth:`Remus100.simulate`):

1. rudder ``delta_r = integralSMCheading(psi, r, psi_d, r_d, a_d = 0)``, sat 20 deg;
2. stern planes ``delta_s = -Kp ssa(theta - theta_d) - Kd q - Ki theta_int``, sat 20 deg;
3. ``ALOS3D`` gives ``psi_ref``, ``theta_ref`` (and ``y_e``, ``z_e``, the switch);
4. the LOS observers move ``theta_d, q_d`` and ``psi_d, r_d`` (``|r_d| <= r_max``),
   so the autopilots of the *next* step use them (an MSS quirk kept as is);
5. the ocean current follows its schedule (:class:`Remus100Current`);
6. the propeller speed moves 0.1 RPM towards ``n_d``;
7. the row is logged (state before the step, commands of the step);
8. forward Euler on ``nu``, then ``p += h R(q) nu+``, then
   ``q = expm(h Tquat(omega+)) q`` normalised (:func:`_quaternion_update`);
9. ``theta_int += h ssa(theta - theta_d)`` with the already-updated ``theta_d``.

Carried state (``_C_*``, rows of a (39, B) float64 array, one column per lane): the 13
states ``nu, p, quat`` above, then ``k`` (active waypoint), the crab-angle estimates
``alpha_hat``, ``beta_hat``, the LOS observers ``theta_d, q_d, psi_d, r_d``, the
integrators ``psi_int`` (SMC) and ``theta_int`` (pitch PID), the propeller command
``n_p``, the current ``V_c``, ``beta_Vc``, and the active leg as ALOS3D reads it
(waypoint ``k``, the point it heads for, azimuth and elevation with their cosines and
sines), cached when the lane switches.

The kernel is a :mod:`.lockstep` step compiled per lane capacity (rows a constant
distance apart, so that LLVM vectorises the lane loop); transcendentals come from :mod:`.vecmath` (libmvec), the same bits in every
lane.  The equations of motion of a lane (:func:`_nu_dot_lane`) are those of
MSS's matrix form (``remus100.m``; the tests' reference model) with the products
written out.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..frozen import frozen
from ..waypoints import Waypoints
from . import vecmath as vm
from .base import Vessel, check_parameters, record_type, to_record
from .lockstep import fixed_shape, make_closed_loop
from .gnc import euler2q, ssa_lanes
from .guidance import alos_3d_leg, los_observer_lanes, projection_lanes
from .hydro import _CYLINDER_CD, _RE_CRITICAL, cylinder_kappa, dmtrx_submerged, gravity, imlay61, spheroid
from .jit import compiled
from .logs import ROW_ATTITUDE, ROW_POSITION, ROW_SIGNALS, ROW_VELOCITY, ROW_Y_E, ROW_Z_E

__all__ = ["Remus100", "Remus100Navigation", "Remus100PitchGains", "Remus100Parameters", "Remus100Current"]

_DEG = math.pi / 180.0


# ---------------------------------------------------------------------------
# parameters
# ---------------------------------------------------------------------------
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
        if self.n_strips != _N_STRIPS:
            raise ValueError(f"Remus100Parameters.n_strips must be {_N_STRIPS} (MSS crossFlowDrag; the batched "
                             f"kernel sums its {_N_STRIPS + 1} stations written out); got {self.n_strips!r}")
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

    def compiled_constants(self) -> "_ModelConstants":
        """The scalar constants the compiled model reads."""
        a, _ = self._semi_axes
        span = self.diameter
        planform = self.planform_ratio * self.length * self.diameter
        return _ModelConstants(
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
class _ModelConstants:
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


@dataclass(frozen=True)
class Remus100Current:
    """The ocean current of SIMremus100 mode 4 (speed in m/s, directions in rad, times in s).

    ``V_c = v_c0`` until ``t_speed``, then ``V_c -> v_c_final`` with bandwidth
    ``w_speed``; ``beta_Vc = beta_c0`` until ``t_direction``, then ``-> beta_c_final``
    with ``w_direction`` (first-order, ``x = exp(-h w) x + (1 - exp(-h w)) x_final``).
    ``w_c`` is a constant heave current in BODY (MSS uses it directly as such).
    """

    v_c0: float = 0.5
    t_speed: float = 800.0
    v_c_final: float = 0.65
    w_speed: float = 0.05
    beta_c0: float = 150.0 * _DEG
    t_direction: float = 500.0
    beta_c_final: float = 160.0 * _DEG
    w_direction: float = 0.1
    w_c: float = 0.1


@dataclass(frozen=True)
class Remus100Navigation:
    """The navigation under test: 3-D ALOS, LOS observers, SMC heading, PID pitch (SIMremus100 mode 4).

    Distances in m, angles in rad, rates in rad/s, times in s, propeller in RPM.
    The pitch PID gains follow from pole placement on the pitch inertia M55
    (:attr:`Remus100Parameters.mass_matrix`): ``Kp = M55 w^2``, ``Kd = 2 zeta w M55``,
    ``Ki = Kp w / 10`` (5.0095, 10.019, 0.40076 by default).
    """

    delta_h: float = 20.0               # horizontal look-ahead distance Delta_h (m)
    delta_v: float = 20.0               # vertical look-ahead distance Delta_v (m)
    gamma_h: float = 0.001              # adaptation gain of beta_c_hat
    gamma_v: float = 0.001              # adaptation gain of alpha_c_hat
    m_theta: float = 20.0 * _DEG        # bound M_theta of the crab-angle estimates (rad)
    r_switch: float = 5.0               # radius of the sphere of acceptance R_switch (m)
    k_f: float = 0.5                    # LOS observer gain
    r_max: float = 5.0 * _DEG           # yaw-rate reference limit (rad/s)
    k_yaw: float = 5.0 / 20.0           # Nomoto gain K (1/s): max turn rate / max rudder
    t_yaw: float = 1.0                  # Nomoto time constant T (s)
    lam: float = 1.0                    # SMC lambda (SIMremus100 passes a literal 1 in mode 4)
    phi_b: float = 0.1                  # SMC boundary-layer thickness
    k_d: float = 0.0                    # SMC derivative gain
    k_sigma: float = 0.05               # SMC switching gain
    w_theta: float = 0.8                # pitch-loop natural frequency (rad/s)
    zeta_theta: float = 0.8             # pitch-loop relative damping
    delta_max: float = 20.0 * _DEG      # rudder and stern-plane command limit (rad)
    n_start: float = 1000.0             # initial propeller speed (RPM)
    n_d: float = 1300.0                 # desired propeller speed (RPM)
    n_rate: float = 0.1                 # propeller rate limit (RPM per step)
    n_max: float = 1525.0               # propeller command limit (RPM)

    def __post_init__(self):
        check_parameters(self, positive=("delta_h", "delta_v", "m_theta", "r_switch", "k_f", "r_max", "k_yaw",
                                         "t_yaw", "lam", "phi_b", "w_theta", "zeta_theta", "delta_max", "n_max"),
                         non_negative=("gamma_h", "gamma_v", "k_d", "k_sigma", "n_start", "n_d", "n_rate"))

    def pitch_gains(self, m55: float) -> "Remus100PitchGains":
        """The pitch PID gains for pitch inertia ``m55`` (kg m^2), by pole placement."""
        kp = m55 * self.w_theta ** 2
        return Remus100PitchGains(kp=kp, kd=m55 * 2.0 * self.zeta_theta * self.w_theta, ki=kp * self.w_theta / 10.0)


@dataclass(frozen=True)
class Remus100PitchGains:
    """Gains of the pitch PID on the stern planes: ``delta_s = -kp ssa(theta - theta_d) - kd q - ki theta_int``
    (N m per rad, per rad/s, per rad s; SIMremus100: 5.0095, 10.019, 0.40076)."""

    kp: float
    kd: float
    ki: float


@dataclass(frozen=True)
class _NavigationGains:
    """The navigation as the compiled loop reads it (pitch gains included)."""

    delta_h: float
    delta_v: float
    gamma_h: float
    gamma_v: float
    m_theta: float
    r_switch: float
    k_f: float
    r_max: float
    k_yaw: float
    t_yaw: float
    lam: float
    phi_b: float
    k_d: float
    k_sigma: float
    kp_theta: float
    kd_theta: float
    ki_theta: float
    delta_max: float
    n_start: float
    n_d: float
    n_rate: float
    n_max: float


_ModelRecord = record_type(_ModelConstants, "_ModelRecord")
_NavigationRecord = record_type(_NavigationGains, "_NavigationRecord")
_CurrentRecord = record_type(Remus100Current, "_CurrentRecord")

# Log rows after the shared Trajectory rows (``base.ROW_*`` (attitude from the quaternion)): the vessel's own signals.
_SIGNALS = (
    "delta_r",      # rudder command ui(1) (rad)
    "delta_s",      # stern-plane command ui(2) = -(pitch PID output) (rad)
    "n",            # propeller command (RPM)
    "theta_d",      # pitch reference after this step's observer update (rad)
    "q_d",          # its rate (rad/s)
    "psi_d",        # yaw reference after this step's observer update (rad)
    "r_d",          # its rate, saturated (rad/s)
    "psi_ref",      # ALOS yaw command (rad)
    "theta_ref",    # ALOS pitch command (rad)
    "alpha_c_hat",  # vertical crab-angle estimate used this step (rad)
    "beta_c_hat",   # horizontal crab-angle estimate used this step (rad)
    "Vc",           # current speed (m/s)
    "betaVc",       # current direction (rad)
    "U",            # speed sqrt(u^2 + v^2 + w^2) (m/s)
    "q_eta", "q_eps1", "q_eps2", "q_eps3",   # attitude quaternion
)
_N_ROWS = ROW_SIGNALS + len(_SIGNALS)
#: the lean log (the search): position, attitude, surge and sway speeds
_LEAN = ("x", "y", "z", "roll", "pitch", "yaw", "surge", "sway")
_N_STATE = 13
_N_STRIPS = 20             # MSS crossFlowDrag: 20 strips, 21 stations

# Carried state, one row per variable, one column per lane (see the module docstring).
_C_NU = 0                  # u v w p q r
_C_POS = 6                 # x y z
_C_QUAT = 9                # eta eps1 eps2 eps3
_C_K = 13
_C_ALPHA_HAT = 14
_C_BETA_HAT = 15
_C_THETA_D = 16
_C_Q_D = 17
_C_PSI_D = 18
_C_R_D = 19
_C_PSI_INT = 20
_C_THETA_INT = 21
_C_N_P = 22
_C_V_C = 23
_C_BETA_C = 24
# the active leg as ALOS3D reads it, cached when the lane switches (for waypoint _C_LEG_K)
_C_LEG_K = 25
_C_LEG_X = 26              # waypoint k (m, NED)
_C_LEG_Y = 27
_C_LEG_Z = 28
_C_NEXT_X = 29             # the point the leg heads for: waypoint k + 1, or far along the last leg
_C_NEXT_Y = 30
_C_NEXT_Z = 31
_C_PI_H = 32               # leg azimuth and elevation (rad)
_C_PI_V = 33
_C_COS_H = 34
_C_SIN_H = 35
_C_COS_V = 36
_C_SIN_V = 37
_C_HAS_NEXT = 38           # 1.0 while k < N - 1 (a switch is possible), else 0.0
_N_CARRY = 39
_VECTOR = vm.vector_width()    # doubles per vector of this process's vector path (1: scalar)
# ---------------------------------------------------------------------------
# equations of motion
# ---------------------------------------------------------------------------
# ---------------------------------------------------------------------------
# lane helpers: pure functions of scalars, inlined into the vectorised lane loop
# ---------------------------------------------------------------------------
@compiled(inline="always")
def _clip(x, x_max):
    """:func:`.gnc.sat`, inlined: ``x`` saturated to [-x_max, x_max]."""
    return min(max(x, -x_max), x_max)


@compiled(inline="always")
def _integral_smc_heading_lane(psi, r, psi_d, r_d, a_d, psi_int, k_d, k_sigma, lam, phi_b, k_nomoto, t_nomoto, h):
    """MSS's integral sliding-mode heading control without branches: (rudder command, next integral).

    ``sign(sigma)`` outside the boundary layer and ``sigma / phi_b`` inside is
    ``sigma / phi_b`` clipped to [-1, 1].
    """
    e_psi = ssa_lanes(psi - psi_d)
    e_r = r - r_d
    r_r_dot = a_d - 2.0 * lam * e_r - lam ** 2 * e_psi
    r_r = r_d - 2.0 * lam * e_psi - lam ** 2 * psi_int
    sigma = r - r_r
    switching = _clip(sigma / phi_b, 1.0)
    delta = (t_nomoto * r_r_dot + r_r - k_d * sigma - k_sigma * switching) / k_nomoto
    return delta, psi_int + h * e_psi


# ---------------------------------------------------------------------------
# equations of motion of one lane (remus100.m with the products written out)
# ---------------------------------------------------------------------------
class _Body(NamedTuple):
    """What the lane equations of motion read besides :class:`_ModelConstants` (float tuples)."""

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
    def of(cls, parameters: Remus100Parameters) -> "_Body":
        m_inv, ma, damping, inertia, r_bg, r_bb = parameters.compiled_body()
        c = parameters.compiled_constants()
        aspect = c.span * c.span / c.planform
        g_moment = r_bg * c.weight - r_bb * c.buoyancy
        dx = c.length / _N_STRIPS
        return cls(m_inv=_floats(m_inv.ravel()), ma_sym=_floats((0.5 * (ma + ma.T)).ravel()),
                   damping=_floats(damping), inertia=_floats(inertia), r_bg=_floats(r_bg),
                   kappa_sub=float(cylinder_kappa(c.length, c.diameter, True)),
                   kappa_super=float(cylinder_kappa(c.length, c.diameter, False)),
                   cl_alpha=math.pi * aspect / (1.0 + math.sqrt(1.0 + (aspect / 2.0) ** 2)), aspect=aspect,
                   g_moment=_floats(g_moment), w_minus_b=float(c.weight - c.buoyancy),
                   stations=tuple(-0.5 * c.length + i * dx for i in range(_N_STRIPS + 1)))


def _floats(values) -> tuple:
    return tuple(float(v) for v in values)


@compiled(inline="always")
def _cylinder_cd(re):
    """DNV-RP-C205 2-D drag Cd(Re) (MSS ``cylinderDrag``), clamped outside the table,
    branch-free (the interval found by counting, not by bisection)."""
    lo = 0
    for j in range(1, _CYLINDER_CD.shape[0] - 1):
        lo += _CYLINDER_CD[j, 0] <= re
    x0 = _CYLINDER_CD[lo, 0]
    y0 = _CYLINDER_CD[lo, 1]
    cd = y0 + (_CYLINDER_CD[lo + 1, 1] - y0) * (re - x0) / (_CYLINDER_CD[lo + 1, 0] - x0)
    last = _CYLINDER_CD.shape[0] - 1
    cd = _CYLINDER_CD[0, 1] if re <= _CYLINDER_CD[0, 0] else cd
    return _CYLINDER_CD[last, 1] if re >= _CYLINDER_CD[last, 0] else cd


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
def _nu_dot_lane(nu, r31, r32, r33, psi, delta_r, delta_s, n_rpm, v_c, beta_c, w_c, p, body):
    """The BODY acceleration of one lane (MSS ``remus100.m``, first six rows), on scalars: a 6-tuple.

    ``nu`` is the 6-tuple of BODY velocities, ``(r31, r32, r33)`` the third row of R(q),
    ``psi`` the yaw the current is resolved with; fin angles ``delta_r``, ``delta_s``
    (rad) and propeller speed ``n_rpm`` (RPM) as applied (saturated here), current speed ``v_c`` (m/s)
    towards ``beta_c`` (rad, NED), heave current ``w_c`` (m/s, BODY); ``p`` a ``_ModelRecord``, ``body``
    a :class:`_Body`.  Solves ``M (nu_dot - nu_c_dot) = tau + tau_liftdrag + tau_crossflow - C nu_r - D nu_r - g``:  The same terms as the matrix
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
    cd_2d = _cylinder_cd(re) * (body.kappa_sub if re < _RE_CRITICAL else body.kappa_super)
    s_h, s_v, s_hx, s_vx = _cross_flow_sums(body.stations, v_r, w_r, q, r)
    k_cf = -0.5 * p.rho_hull * p.diameter * cd_2d * (p.length / _N_STRIPS)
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


# ---------------------------------------------------------------------------
# kinematics
# ---------------------------------------------------------------------------
@compiled(inline="always")
def _quaternion_update(eta, e1, e2, e3, w0, w1, w2, h):
    """``expm(h Tquat(omega)) q`` normalised, on scalars (the MSS step).

    ``Omega = Tquat(omega) = 0.5 [[0, -w'], [w, -S(w)]]`` satisfies ``Omega^2 = -(|w|/2)^2 I``, so with
    ``th = |w| h / 2``: ``expm(h Omega) = cos(th) I + sin(th) / (|w|/2) Omega`` (exact); ``w = [p, q, r]``
    (rad/s), ``h`` (s).
    """
    w_norm = vm.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    th = 0.5 * w_norm * h
    c = vm.cos(th)
    s_rotating = vm.sin(th) / w_norm          # sin(th) / (|w|/2) times the 0.5 of Omega
    s = s_rotating if th > 1e-8 else 0.5 * h * (1.0 - th * th / 6.0)
    # 2 Omega q = [-w.eps ; eta w - w x eps]
    q0 = c * eta + s * (-w0 * e1 - w1 * e2 - w2 * e3)
    q1 = c * e1 + s * (eta * w0 - (w1 * e3 - w2 * e2))
    q2 = c * e2 + s * (eta * w1 - (w2 * e1 - w0 * e3))
    q3 = c * e3 + s * (eta * w2 - (w0 * e2 - w1 * e1))
    norm = vm.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    return q0 / norm, q1 / norm, q2 / norm, q3 / norm


@compiled(inline="always")
def _euler_of_quaternion(eta, e1, e2, e3):
    """Zyx Euler angles (phi, theta, psi) of a quaternion, normalised first (MSS ``q2euler``)."""
    norm = vm.sqrt(eta * eta + e1 * e1 + e2 * e2 + e3 * e3)
    eta = eta / norm
    e1 = e1 / norm
    e2 = e2 / norm
    e3 = e3 / norm
    r31 = min(max(2.0 * (e1 * e3 - e2 * eta), -1.0), 1.0)       # |R31| > 1 by rounding: sign(R31)
    return (vm.atan2(2.0 * (e2 * e3 + e1 * eta), 1.0 - 2.0 * (e1 * e1 + e2 * e2)), -vm.asin(r31),
            vm.atan2(2.0 * (e1 * e2 + e3 * eta), 1.0 - 2.0 * (e2 * e2 + e3 * e3)))


# ---------------------------------------------------------------------------
# the closed loop: every lane of a batch in lockstep (lockstep.make_closed_loop)
# ---------------------------------------------------------------------------
class _StepConstants(NamedTuple):
    """Lane-uniform numbers of a run, computed once in Python (libm, as the one-plan loop had them)."""

    decay_speed: float          # exp(-h w_speed), exp(-h w_direction) of the current schedule
    decay_direction: float
    observer_phi: float         # exp(-h / T_f) of the LOS observer


@compiled(inline="always")
def _ocean_current(t, v_c, beta_c, cur, decay_speed, decay_direction):
    """The current speed (m/s) and direction (rad) of step time ``t`` (s), SIMremus100 mode 4.

    Constant until ``cur.t_speed`` / ``cur.t_direction``, then a first-order approach to
    the final values (``x -> decay x + (1 - decay) x_final``); ``decay_*`` are the
    precomputed ``exp(-h w)``.
    """
    v_c = decay_speed * v_c + (1.0 - decay_speed) * cur.v_c_final if t > cur.t_speed else cur.v_c0
    beta_c = (decay_direction * beta_c + (1.0 - decay_direction) * cur.beta_c_final if t > cur.t_direction
              else cur.beta_c0)
    return v_c, beta_c


@compiled(inline="always")
def _propeller_command(n_p, nav):
    """Move the propeller command ``n_rate`` RPM towards ``n_d`` and saturate it (SIMremus100)."""
    step = (1.0 if n_p < nav.n_d else 0.0) - (1.0 if n_p > nav.n_d else 0.0)
    return _clip(n_p + step * nav.n_rate, nav.n_max)


@compiled
def _cache_leg(wpt, n, carry, b):
    """Cache the active leg of lane ``b`` of ``carry`` (waypoints ``wpt[:n]``) as
    :func:`.guidance.alos_3d` computes it each step (:func:`.guidance.alos_3d_leg`: libm, the same values)."""
    k = int(carry[_C_K, b])
    x_k, y_k, z_k, x_next, y_next, z_next, pi_h, pi_v, cos_h, sin_h, cos_v, sin_v = alos_3d_leg(wpt, n, k)
    carry[_C_LEG_K, b] = k
    carry[_C_LEG_X, b] = x_k
    carry[_C_LEG_Y, b] = y_k
    carry[_C_LEG_Z, b] = z_k
    carry[_C_NEXT_X, b] = x_next
    carry[_C_NEXT_Y, b] = y_next
    carry[_C_NEXT_Z, b] = z_next
    carry[_C_PI_H, b] = pi_h
    carry[_C_PI_V, b] = pi_v
    carry[_C_COS_H, b] = cos_h
    carry[_C_SIN_H, b] = sin_h
    carry[_C_COS_V, b] = cos_v
    carry[_C_SIN_V, b] = sin_v
    carry[_C_HAS_NEXT, b] = 1.0 if k < n - 1 else 0.0


def _make_step(lean: bool, lanes: int):
    """The lockstep step of the Remus 100 for a lane capacity ``lanes`` (:mod:`.lockstep`), writing
    the full log or (``lean``) the lean one."""
    n_log = len(_LEAN) if lean else _N_ROWS

    @compiled
    def step(i, noise_row, n_lanes, carry, log, args):
        wpt, n_wpt, noise, p, body, nav, cur, h, constants = args
        vm.wide_vectors()
        # constant shapes: LLVM sees the rows a constant distance apart (lockstep module)
        carry = fixed_shape(carry, (_N_CARRY, lanes))
        log = fixed_shape(log, (n_log, lanes))
        noise = fixed_shape(noise, (2, lanes))
        t = i * h
        # Spare lanes (a valid plan, never reported) fill the last vector: computing them costs
        # less than the scalar remainder loop would (each scalar vecmath call is a vector call).
        n_run = min(lanes, -(-n_lanes // _VECTOR) * _VECTOR)
        # The lane loop: SIMremus100 mode 4 in MSS's order, one lane per iteration.  Its body
        # stays here, written out: as a numba-inlined function (arrays passed) it is not vectorised.
        for b in range(n_run):
            u = carry[_C_NU + 0, b]
            v = carry[_C_NU + 1, b]
            w = carry[_C_NU + 2, b]
            p_ = carry[_C_NU + 3, b]
            q = carry[_C_NU + 4, b]
            r = carry[_C_NU + 5, b]
            x = carry[_C_POS + 0, b]
            y = carry[_C_POS + 1, b]
            z = carry[_C_POS + 2, b]
            eta = carry[_C_QUAT + 0, b]
            e1 = carry[_C_QUAT + 1, b]
            e2 = carry[_C_QUAT + 2, b]
            e3 = carry[_C_QUAT + 3, b]
            k = carry[_C_K, b]
            alpha_hat = carry[_C_ALPHA_HAT, b]
            beta_hat = carry[_C_BETA_HAT, b]
            theta_d = carry[_C_THETA_D, b]
            q_d = carry[_C_Q_D, b]
            psi_d = carry[_C_PSI_D, b]
            r_d = carry[_C_R_D, b]
            psi_int = carry[_C_PSI_INT, b]
            theta_int = carry[_C_THETA_INT, b]
            phi, theta, psi = _euler_of_quaternion(eta, e1, e2, e3)

            # 1-2. autopilots, with the references of the previous step
            delta_r, psi_int_next = _integral_smc_heading_lane(
                psi, r, psi_d, r_d, 0.0, psi_int, nav.k_d, nav.k_sigma, nav.lam, nav.phi_b, nav.k_yaw, nav.t_yaw, h)
            delta_r = _clip(delta_r, nav.delta_max)
            delta_s = _clip(-nav.kp_theta * ssa_lanes(theta - theta_d) - nav.kd_theta * q - nav.ki_theta * theta_int,
                          nav.delta_max)

            # 3. ALOS3D on the cached leg (guidance.alos_3d)
            dx = x - carry[_C_LEG_X, b]
            dy = y - carry[_C_LEG_Y, b]
            dz = z - carry[_C_LEG_Z, b]
            cos_h = carry[_C_COS_H, b]
            sin_h = carry[_C_SIN_H, b]
            y_e = -sin_h * dx + cos_h * dy
            z_e = carry[_C_SIN_V, b] * (cos_h * dx + sin_h * dy) + carry[_C_COS_V, b] * dz
            ex = carry[_C_NEXT_X, b] - x
            ey = carry[_C_NEXT_Y, b] - y
            ez = carry[_C_NEXT_Z, b] - z
            inside = 1.0 if vm.sqrt(ex * ex + ey * ey + ez * ez) < nav.r_switch else 0.0
            psi_ref = carry[_C_PI_H, b] - beta_hat - vm.atan(y_e / nav.delta_h)
            theta_ref = carry[_C_PI_V, b] + alpha_hat + vm.atan(z_e / nav.delta_v)
            alpha_next = alpha_hat + h * nav.gamma_v * nav.delta_v / vm.sqrt(nav.delta_v ** 2 + z_e ** 2) \
                * projection_lanes(alpha_hat, z_e, nav.m_theta)
            beta_next = beta_hat + h * nav.gamma_h * nav.delta_h / vm.sqrt(nav.delta_h ** 2 + y_e ** 2) \
                * projection_lanes(beta_hat, y_e, nav.m_theta)

            # 4. LOS observers: the references of the next step
            theta_d, q_d = los_observer_lanes(theta_d, q_d, theta_ref, h, nav.k_f, constants.observer_phi)
            psi_d, r_d = los_observer_lanes(psi_d, r_d, psi_ref, h, nav.k_f, constants.observer_phi)
            r_d = _clip(r_d, nav.r_max)

            # 5-6. ocean current (plus this step's noise) and propeller
            v_c, beta_c = _ocean_current(t, carry[_C_V_C, b], carry[_C_BETA_C, b], cur, constants.decay_speed,
                                         constants.decay_direction)
            beta_c += noise[noise_row, 0, b]
            v_c += noise[noise_row, 1, b]
            n_p = _propeller_command(carry[_C_N_P, b], nav)

            # 7. the log row: the state before the step, the commands of the step
            if lean:
                log[i, 0, b] = x
                log[i, 1, b] = y
                log[i, 2, b] = z
                log[i, 3, b] = phi
                log[i, 4, b] = theta
                log[i, 5, b] = psi
                log[i, 6, b] = u
                log[i, 7, b] = v
            else:
                log[i, ROW_POSITION, b] = x
                log[i, ROW_POSITION + 1, b] = y
                log[i, ROW_POSITION + 2, b] = z
                log[i, ROW_ATTITUDE, b] = phi
                log[i, ROW_ATTITUDE + 1, b] = theta
                log[i, ROW_ATTITUDE + 2, b] = psi
                log[i, ROW_VELOCITY, b] = u
                log[i, ROW_VELOCITY + 1, b] = v
                log[i, ROW_VELOCITY + 2, b] = w
                log[i, ROW_VELOCITY + 3, b] = p_
                log[i, ROW_VELOCITY + 4, b] = q
                log[i, ROW_VELOCITY + 5, b] = r
                log[i, ROW_Y_E, b] = y_e
                log[i, ROW_Z_E, b] = z_e
                log[i, ROW_SIGNALS, b] = delta_r
                log[i, ROW_SIGNALS + 1, b] = -delta_s
                log[i, ROW_SIGNALS + 2, b] = n_p
                log[i, ROW_SIGNALS + 3, b] = theta_d
                log[i, ROW_SIGNALS + 4, b] = q_d
                log[i, ROW_SIGNALS + 5, b] = psi_d
                log[i, ROW_SIGNALS + 6, b] = r_d
                log[i, ROW_SIGNALS + 7, b] = psi_ref
                log[i, ROW_SIGNALS + 8, b] = theta_ref
                log[i, ROW_SIGNALS + 9, b] = alpha_hat
                log[i, ROW_SIGNALS + 10, b] = beta_hat
                log[i, ROW_SIGNALS + 11, b] = v_c
                log[i, ROW_SIGNALS + 12, b] = beta_c
                log[i, ROW_SIGNALS + 13, b] = vm.sqrt(u * u + v * v + w * w)
                log[i, ROW_SIGNALS + 14, b] = eta
                log[i, ROW_SIGNALS + 15, b] = e1
                log[i, ROW_SIGNALS + 16, b] = e2
                log[i, ROW_SIGNALS + 17, b] = e3

            # 8. plant with ui = [delta_r, -delta_s, n_p]; forward Euler on nu, p += h R(q) nu+,
            #    the exact quaternion step with the new angular velocity
            r11 = 1.0 - 2.0 * (e2 * e2 + e3 * e3)
            r12 = 2.0 * (e1 * e2 - e3 * eta)
            r13 = 2.0 * (e1 * e3 + e2 * eta)
            r21 = 2.0 * (e1 * e2 + e3 * eta)
            r22 = 1.0 - 2.0 * (e1 * e1 + e3 * e3)
            r23 = 2.0 * (e2 * e3 - e1 * eta)
            r31 = 2.0 * (e1 * e3 - e2 * eta)
            r32 = 2.0 * (e2 * e3 + e1 * eta)
            r33 = 1.0 - 2.0 * (e1 * e1 + e2 * e2)
            yaw = vm.atan2(2.0 * (eta * e3 + e1 * e2), 1.0 - 2.0 * (e2 * e2 + e3 * e3))   # remus100.m: not normalised
            nu_dot = _nu_dot_lane((u, v, w, p_, q, r), r31, r32, r33, yaw, delta_r, -delta_s, n_p, v_c, beta_c,
                                  cur.w_c, p, body)
            u += h * nu_dot[0]
            v += h * nu_dot[1]
            w += h * nu_dot[2]
            p_ += h * nu_dot[3]
            q += h * nu_dot[4]
            r += h * nu_dot[5]
            quat = _quaternion_update(eta, e1, e2, e3, p_, q, r, h)

            carry[_C_NU + 0, b] = u
            carry[_C_NU + 1, b] = v
            carry[_C_NU + 2, b] = w
            carry[_C_NU + 3, b] = p_
            carry[_C_NU + 4, b] = q
            carry[_C_NU + 5, b] = r
            carry[_C_POS + 0, b] = x + h * (r11 * u + r12 * v + r13 * w)
            carry[_C_POS + 1, b] = y + h * (r21 * u + r22 * v + r23 * w)
            carry[_C_POS + 2, b] = z + h * (r31 * u + r32 * v + r33 * w)
            carry[_C_QUAT + 0, b] = quat[0]
            carry[_C_QUAT + 1, b] = quat[1]
            carry[_C_QUAT + 2, b] = quat[2]
            carry[_C_QUAT + 3, b] = quat[3]
            # 9. guidance, observer and integrator states (theta_int with the updated theta_d)
            carry[_C_K, b] = k + inside * carry[_C_HAS_NEXT, b]
            carry[_C_ALPHA_HAT, b] = alpha_next
            carry[_C_BETA_HAT, b] = beta_next
            carry[_C_THETA_D, b] = theta_d
            carry[_C_Q_D, b] = q_d
            carry[_C_PSI_D, b] = psi_d
            carry[_C_R_D, b] = r_d
            carry[_C_PSI_INT, b] = psi_int_next
            carry[_C_THETA_INT, b] = theta_int + h * ssa_lanes(theta - theta_d)
            carry[_C_N_P, b] = n_p
            carry[_C_V_C, b] = v_c
            carry[_C_BETA_C, b] = beta_c
        for b in range(n_run):
            if carry[_C_K, b] != carry[_C_LEG_K, b]:    # switched: the next step follows the new leg
                _cache_leg(wpt[b], n_wpt[b], carry, b)

    return step


@functools.cache
def _kernel(lean: bool, lanes: int):
    """The compiled lockstep loop for a lane capacity (built on first use; numba caches each on disk)."""
    return make_closed_loop(_make_step(lean, lanes), _N_STATE, _C_K)


@compiled
def _initial_lanes(wpt, n_wpt, nav, cur, u_0, carry):
    """The carried state of step 0 of every lane: at the NED origin heading for waypoint 2 at surge ``u_0``."""
    quat = np.empty(4)
    carry[:, :] = 0.0
    for b in range(carry.shape[1]):
        carry[_C_NU, b] = u_0
        psi0 = math.atan2(wpt[b, 1, 1] - wpt[b, 0, 1], wpt[b, 1, 0] - wpt[b, 0, 0])
        euler2q(0.0, 0.0, psi0, quat)
        for j in range(4):
            carry[_C_QUAT + j, b] = quat[j]
        carry[_C_PSI_D, b] = psi0
        carry[_C_N_P, b] = nav.n_start
        carry[_C_V_C, b] = cur.v_c0
        carry[_C_BETA_C, b] = cur.beta_c0
        _cache_leg(wpt[b], n_wpt[b], carry, b)


# ---------------------------------------------------------------------------
# the vessel
# ---------------------------------------------------------------------------
_MSS_WAYPOINTS = Waypoints(np.column_stack((
    [0.0, -20.0, -100.0, 0.0, 200.0, 200.0, 400.0],
    [0.0, 200.0, 600.0, 950.0, 1300.0, 1800.0, 2200.0],
    [0.0, 10.0, 100.0, 100.0, 50.0, 50.0, 50.0],
)))

#: MSS current noise per step: beta_Vc += randn / 1000 (rad), V_c += 0.002 randn (m/s).
_NOISE_STD = np.array([1e-3, 0.002])


@dataclass(frozen=True)
class Remus100(Vessel):
    """Remus 100 AUV in 3-D ALOS path following (MSS SIMremus100, ControlFlag 4, quaternions).

    ``h = 0.05 s``, ``T_final = 1400 s``; search half-width ``delta = 150 m``.
    The vehicle starts at the NED origin (as SIMremus100) heading for waypoint 2
    at surge ``u_0`` m/s.

    ``max_depth`` is the REMUS 100's 100 m depth rating (SIMremus100's ``z_max``):
    deeper waypoints are refused and the search clips depth to it.  MSS's mode 4
    itself enforces no limit (one MSS reference run goes to 120 m); simulate such
    plans as MSS does with ``dataclasses.replace(vessel, max_depth=None)``.
    """

    name = "remus100"
    dim = 3
    h = 0.05
    t_final = 1400.0
    delta = 150.0
    compile_seconds = 15.0
    depth_rating = 100.0

    max_depth: float | None = depth_rating

    parameters: Remus100Parameters = field(default_factory=Remus100Parameters)
    current: Remus100Current = field(default_factory=Remus100Current)
    navigation: Remus100Navigation = field(default_factory=Remus100Navigation)
    u_0: float = 1.0

    @property
    def initial_surge(self) -> float:
        """The initial surge speed ``u_0`` (m/s) under its former name."""
        return self.u_0

    @property
    def default_waypoints(self) -> Waypoints:
        return _MSS_WAYPOINTS

    def _noise(self, rng: np.random.Generator, n_steps: int) -> np.ndarray:
        return rng.standard_normal((n_steps, 2)) * _NOISE_STD

    def _gains(self, navigation: Remus100Navigation) -> _NavigationGains:
        pitch = navigation.pitch_gains(float(self.parameters.mass_matrix[4, 4]))
        values = {f: getattr(navigation, f) for f in _NavigationRecord._fields
                  if f not in ("kp_theta", "kd_theta", "ki_theta")}
        return _NavigationGains(kp_theta=pitch.kp, kd_theta=pitch.kd, ki_theta=pitch.ki, **values)

    _n_rows = _N_ROWS
    _signals = _SIGNALS
    _n_carry = _N_CARRY
    _n_state = _N_STATE
    _row_k = _C_K
    _lean = _LEAN

    def _initial_lanes(self, wpt, n_wpt, navigation, carry) -> None:
        _initial_lanes(wpt, n_wpt, to_record(_NavigationRecord, self._gains(navigation)),
                       to_record(_CurrentRecord, self.current), float(self.u_0), carry)

    def _lockstep(self, lean, wpt, n_wpt, noise, navigation):
        gains = self._gains(navigation)
        t_f = 1.0 / (gains.k_f + 2.0 * math.sqrt(gains.k_f) + 1.0)
        constants = _StepConstants(decay_speed=math.exp(-self.h * self.current.w_speed),
                                   decay_direction=math.exp(-self.h * self.current.w_direction),
                                   observer_phi=math.exp(-self.h / t_f))
        args = (wpt, n_wpt, noise, to_record(_ModelRecord, self.parameters.compiled_constants()),
                _Body.of(self.parameters), to_record(_NavigationRecord, gains),
                to_record(_CurrentRecord, self.current), float(self.h), constants)
        return _kernel(bool(lean), int(wpt.shape[0])), args

    def _state_fields(self, state):
        state = np.ascontiguousarray(state, dtype=np.float64)
        attitude = np.array(_euler_of_quaternion(*(float(v) for v in state[_C_QUAT:_C_QUAT + 4])))
        return state[_C_POS:_C_POS + 3].copy(), attitude, state[_C_NU:_C_NU + 6].copy()   # as the log has them
