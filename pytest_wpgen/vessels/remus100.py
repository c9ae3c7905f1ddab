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

One step of the loop (SIMremus100, mode 4), all of it compiled in
:func:`_closed_loop`:

1. rudder ``delta_r = integralSMCheading(psi, r, psi_d, r_d, a_d = 0)``, sat 20 deg;
2. stern planes ``delta_s = -Kp ssa(theta - theta_d) - Kd q - Ki theta_int``, sat 20 deg;
3. ``ALOS3D`` gives ``psi_ref``, ``theta_ref`` (and ``y_e``, ``z_e``, the switch);
4. the LOS observers move ``theta_d, q_d`` and ``psi_d, r_d`` (``|r_d| <= r_max``),
   so the autopilots of the *next* step use them (an MSS quirk kept as is);
5. the ocean current follows its schedule (:class:`Remus100Current`);
6. the propeller speed moves 0.1 RPM towards ``n_d``;
7. the row is logged (state before the step, commands of the step);
8. forward Euler on ``nu``, then ``p += h R(q) nu+``, then
   ``q = expm(h Tquat(omega+)) q`` normalised (:func:`quaternion_step`);
9. ``theta_int += h ssa(theta - theta_d)`` with the already-updated ``theta_d``.

Carried state of the resumable loop (``_C_*``, one float64 array): the 13 states
``nu, p, quat`` above, then ``k`` (active waypoint), the crab-angle estimates
``alpha_hat``, ``beta_hat``, the LOS observers ``theta_d, q_d, psi_d, r_d``, the
integrators ``psi_int`` (SMC) and ``theta_int`` (pitch PID), the propeller command
``n_p`` and the current ``V_c``, ``beta_Vc``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..waypoints import Waypoints
from .autopilot import integral_smc_heading
from .adaptation import HOOK_STOP, RAN, step_status
from .base import (ROW_ATTITUDE, ROW_POSITION, ROW_SIGNALS, ROW_VELOCITY, ROW_Y_E, ROW_Z_E, Vessel,
                   check_parameters, record_type, to_record)
from .gnc import all_finite, euler2q, q2euler, rquat, sat, ssa
from .guidance import alos_3d, los_observer
from .hydro import (
    cross_flow_drag,
    current_in_body,
    cylinder_drag,
    dmtrx_submerged,
    first_order_approach,
    force_lift_drag,
    gravity,
    grvect,
    imlay61,
    m2c,
    matvec6,
    spheroid,
    spheroid_crb,
)
from .jit import compiled

__all__ = ["Remus100", "Remus100Navigation", "Remus100Parameters", "Remus100Current",
           "remus100_nu_dot", "quaternion_step"]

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
    n_strips: int = 20                  # strips of the cross-flow drag integral

    def __post_init__(self):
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
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(self, "_" + key, value)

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

    def pitch_gains(self, m55: float) -> tuple[float, float, float]:
        """(Kp, Kd, Ki) of the pitch PID for pitch inertia ``m55`` (kg m^2)."""
        kp = m55 * self.w_theta ** 2
        return kp, m55 * 2.0 * self.zeta_theta * self.w_theta, kp * self.w_theta / 10.0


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
_WORK_VECTORS = 5          # nu_r, tau (sum of forces), tau_ld, tau_cf, g
_N_STATE = 13

# Carried state of the resumable loop (see the module docstring).
_C_NU = 0
_C_POS = 6
_C_QUAT = 9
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
_N_CARRY = 25
_CA_ZEROED = ((4, 2), (2, 4), (4, 0), (0, 4), (5, 0), (0, 5), (5, 1), (1, 5))


# ---------------------------------------------------------------------------
# equations of motion
# ---------------------------------------------------------------------------
@compiled(inline="always")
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


@compiled(inline="always")
def remus100_nu_dot(nu, psi, rot, delta_r, delta_s, n_rpm, v_c, beta_c, w_c, p, body, work,
                    c_work, nu_dot):
    """BODY acceleration ``nu_dot`` (6,) of the Remus 100 (MSS ``remus100.m``, first six rows).

    ``nu`` (6,) BODY velocities, ``psi`` yaw (rad) for the current direction,
    ``rot`` the BODY-to-NED rotation (3x3), fin angles ``delta_r``, ``delta_s``
    (rad) and propeller speed ``n_rpm`` (RPM) as applied (saturated here),
    current speed ``v_c`` (m/s) towards ``beta_c`` (rad, NED) and heave current
    ``w_c`` (m/s, BODY).  ``p`` is a ``_ModelRecord``, ``body`` the arrays of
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


# ---------------------------------------------------------------------------
# kinematics
# ---------------------------------------------------------------------------
@compiled(inline="always")
def quaternion_step(quat, omega, h):
    """``quat <- expm(h Tquat(omega)) quat``, normalised (in place); ``omega`` = [p, q, r] (rad/s).

    ``Omega = Tquat(omega) = 0.5 [[0, -w'], [w, -S(w)]]`` satisfies
    ``Omega^2 = -(|w|/2)^2 I``, so with ``th = |w| h / 2``:
    ``expm(h Omega) = cos(th) I + sin(th) / (|w|/2) Omega`` (exact; the MSS step).
    """
    w0 = omega[0]
    w1 = omega[1]
    w2 = omega[2]
    w_norm = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    th = 0.5 * w_norm * h
    c = math.cos(th)
    if th > 1e-8:
        s = math.sin(th) / w_norm          # sin(th) / (|w|/2) times the 0.5 of Omega
    else:
        s = 0.5 * h * (1.0 - th * th / 6.0)
    eta = quat[0]
    e1 = quat[1]
    e2 = quat[2]
    e3 = quat[3]
    # 2 Omega q = [-w.eps ; eta w - w x eps]
    q0 = c * eta + s * (-w0 * e1 - w1 * e2 - w2 * e3)
    q1 = c * e1 + s * (eta * w0 - (w1 * e3 - w2 * e2))
    q2 = c * e2 + s * (eta * w1 - (w2 * e1 - w0 * e3))
    q3 = c * e3 + s * (eta * w2 - (w0 * e2 - w1 * e1))
    norm = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    quat[0] = q0 / norm
    quat[1] = q1 / norm
    quat[2] = q2 / norm
    quat[3] = q3 / norm


@compiled(inline="always")
def _yaw_of_quaternion(quat):
    """Yaw (rad) as ``remus100.m`` computes it from the state quaternion (no normalisation)."""
    return math.atan2(2.0 * (quat[0] * quat[3] + quat[1] * quat[2]),
                      1.0 - 2.0 * (quat[2] * quat[2] + quat[3] * quat[3]))


# ---------------------------------------------------------------------------
# the closed loop
# ---------------------------------------------------------------------------
@compiled(inline="always")
def _ocean_current(t, v_c, beta_c, cur, decay_speed, decay_direction):
    """The current speed (m/s) and direction (rad) of step time ``t`` (s), SIMremus100 mode 4.

    Constant until ``cur.t_speed`` / ``cur.t_direction``, then a first-order approach to
    the final values; ``decay_*`` are the precomputed ``exp(-h w)``.
    """
    if t > cur.t_speed:
        v_c = first_order_approach(v_c, cur.v_c_final, decay_speed)
    else:
        v_c = cur.v_c0
    if t > cur.t_direction:
        beta_c = first_order_approach(beta_c, cur.beta_c_final, decay_direction)
    else:
        beta_c = cur.beta_c0
    return v_c, beta_c


@compiled(inline="always")
def _kinematics_step(nu, pos, quat, nu_dot, rot, h):
    """The MSS quaternion step: forward Euler on ``nu``, then ``pos += h R(q) nu+``
    (``rot`` = R(q) of the old attitude), then the exact quaternion update with the
    new angular velocity.  All arrays are updated in place."""
    for j in range(6):
        nu[j] += h * nu_dot[j]
    for j in range(3):
        pos[j] += h * (rot[j, 0] * nu[0] + rot[j, 1] * nu[1] + rot[j, 2] * nu[2])
    quaternion_step(quat, nu[3:6], h)




@compiled(inline="always")
def _propeller_command(n_p, nav):
    """Move the propeller command ``n_rate`` RPM towards ``n_d`` and saturate it (SIMremus100)."""
    if n_p < nav.n_d:
        n_p = n_p + nav.n_rate
    elif n_p > nav.n_d:
        n_p = n_p - nav.n_rate
    return sat(n_p, nav.n_max)


@compiled
def _initial_state(wpt, nav, cur, u_0, carry):
    """The carried state of step 0: at the NED origin heading for waypoint 2 at surge ``u_0``."""
    carry[:] = 0.0
    carry[_C_NU] = u_0
    psi0 = math.atan2(wpt[1, 1] - wpt[0, 1], wpt[1, 0] - wpt[0, 0])
    euler2q(0.0, 0.0, psi0, carry[_C_QUAT:_C_QUAT + 4])
    carry[_C_PSI_D] = psi0
    carry[_C_N_P] = nav.n_start
    carry[_C_V_C] = cur.v_c0
    carry[_C_BETA_C] = cur.beta_c0


@compiled(inline="always")
def _save_scalars(carry, k, alpha_hat, beta_hat, theta_d, q_d, psi_d, r_d, psi_int, theta_int, n_p,
                  v_c, beta_c):
    carry[_C_K] = k
    carry[_C_ALPHA_HAT] = alpha_hat
    carry[_C_BETA_HAT] = beta_hat
    carry[_C_THETA_D] = theta_d
    carry[_C_Q_D] = q_d
    carry[_C_PSI_D] = psi_d
    carry[_C_R_D] = r_d
    carry[_C_PSI_INT] = psi_int
    carry[_C_THETA_INT] = theta_int
    carry[_C_N_P] = n_p
    carry[_C_V_C] = v_c
    carry[_C_BETA_C] = beta_c


@compiled
def _closed_loop(wpt, start, stop, stop_at_last_waypoint, noise, p, body, nav, cur, h,
                 carry, log, k_used, k_after, period, hook):
    """The SIMremus100 loop in mode 4 (3-D ALOS, quaternions), steps ``start .. stop - 1``.

    Column ``i`` of ``log`` is sample ``i``; the loop starts from and leaves its
    state in ``carry`` (``_C_*``).  Every ``period`` steps (0: never) ``hook(steps
    done)`` is called with the state saved; a non-zero answer stops the loop.
    ``noise`` is (n_steps, 2) increments of the current direction (rad) and
    speed (m/s), or empty for a noise-free run.  Returns ``(rows, status)``.
    Nothing is allocated per step.
    """
    n_wpt = wpt.shape[0]
    has_noise = noise.shape[0] > 0
    nu = carry[_C_NU:_C_NU + 6]
    pos = carry[_C_POS:_C_POS + 3]
    quat = carry[_C_QUAT:_C_QUAT + 4]
    k = int(carry[_C_K])
    alpha_hat = carry[_C_ALPHA_HAT]
    beta_hat = carry[_C_BETA_HAT]
    theta_d = carry[_C_THETA_D]
    q_d = carry[_C_Q_D]
    psi_d = carry[_C_PSI_D]
    r_d = carry[_C_R_D]
    psi_int = carry[_C_PSI_INT]
    theta_int = carry[_C_THETA_INT]
    n_p = carry[_C_N_P]
    v_c = carry[_C_V_C]
    beta_c = carry[_C_BETA_C]

    rot = np.empty((3, 3))
    nu_dot = np.empty(6)
    work = np.empty((_WORK_VECTORS, 6))
    c_work = np.empty((2, 6, 6))
    decay_speed = math.exp(-h * cur.w_speed)
    decay_direction = math.exp(-h * cur.w_direction)
    next_hook = (start // period + 1) * period if period > 0 else -1

    rows = stop
    status = RAN
    for i in range(start, stop):
        t = i * h
        phi, theta, psi = q2euler(quat)

        # autopilots, with the references of the previous step
        delta_r, psi_int_next = integral_smc_heading(
            psi, nu[5], psi_d, r_d, 0.0, psi_int, nav.k_d, nav.k_sigma, nav.lam, nav.phi_b,
            nav.k_yaw, nav.t_yaw, h)
        delta_r = sat(delta_r, nav.delta_max)
        delta_s = (-nav.kp_theta * ssa(theta - theta_d) - nav.kd_theta * nu[4]
                   - nav.ki_theta * theta_int)
        delta_s = sat(delta_s, nav.delta_max)

        # guidance and LOS observers
        (psi_ref, theta_ref, y_e, z_e, alpha_c_hat, beta_c_hat, k_next, alpha_hat,
         beta_hat) = alos_3d(pos[0], pos[1], pos[2], wpt, k, alpha_hat, beta_hat,
                             nav.delta_h, nav.delta_v, nav.gamma_h, nav.gamma_v, nav.m_theta,
                             h, nav.r_switch)
        theta_d, q_d = los_observer(theta_d, q_d, theta_ref, h, nav.k_f)
        psi_d, r_d = los_observer(psi_d, r_d, psi_ref, h, nav.k_f)
        r_d = sat(r_d, nav.r_max)

        # ocean current and propeller
        v_c, beta_c = _ocean_current(t, v_c, beta_c, cur, decay_speed, decay_direction)
        if has_noise:
            beta_c += noise[i, 0]
            v_c += noise[i, 1]
        n_p = _propeller_command(n_p, nav)

        log[ROW_POSITION, i] = pos[0]
        log[ROW_POSITION + 1, i] = pos[1]
        log[ROW_POSITION + 2, i] = pos[2]
        log[ROW_ATTITUDE, i] = phi
        log[ROW_ATTITUDE + 1, i] = theta
        log[ROW_ATTITUDE + 2, i] = psi
        for j in range(6):
            log[ROW_VELOCITY + j, i] = nu[j]
        log[ROW_Y_E, i] = y_e
        log[ROW_Z_E, i] = z_e
        log[ROW_SIGNALS, i] = delta_r
        log[ROW_SIGNALS + 1, i] = -delta_s
        log[ROW_SIGNALS + 2, i] = n_p
        log[ROW_SIGNALS + 3, i] = theta_d
        log[ROW_SIGNALS + 4, i] = q_d
        log[ROW_SIGNALS + 5, i] = psi_d
        log[ROW_SIGNALS + 6, i] = r_d
        log[ROW_SIGNALS + 7, i] = psi_ref
        log[ROW_SIGNALS + 8, i] = theta_ref
        log[ROW_SIGNALS + 9, i] = alpha_c_hat
        log[ROW_SIGNALS + 10, i] = beta_c_hat
        log[ROW_SIGNALS + 11, i] = v_c
        log[ROW_SIGNALS + 12, i] = beta_c
        log[ROW_SIGNALS + 13, i] = math.sqrt(nu[0] * nu[0] + nu[1] * nu[1] + nu[2] * nu[2])
        for j in range(4):
            log[ROW_SIGNALS + 14 + j, i] = quat[j]
        k_used[i] = k
        k_after[i] = k_next

        # plant, with the inputs ui = [delta_r, -delta_s, n_p]
        rquat(quat, rot)
        remus100_nu_dot(nu, _yaw_of_quaternion(quat), rot, delta_r, -delta_s, n_p,
                        v_c, beta_c, cur.w_c, p, body, work, c_work, nu_dot)
        _kinematics_step(nu, pos, quat, nu_dot, rot, h)

        theta_int += h * ssa(theta - theta_d)
        psi_int = psi_int_next
        k = k_next

        finite = all_finite(nu) and all_finite(pos) and all_finite(quat)
        status = step_status(finite, k, n_wpt, stop_at_last_waypoint)
        if status != RAN:
            rows = i + 1
            break
        if i + 1 == next_hook:
            next_hook += period
            if i + 1 < stop:
                _save_scalars(carry, k, alpha_hat, beta_hat, theta_d, q_d, psi_d, r_d, psi_int, theta_int,
                              n_p, v_c, beta_c)
                if hook(i + 1) != 0:
                    status = HOOK_STOP
                    rows = i + 1
                    break
    _save_scalars(carry, k, alpha_hat, beta_hat, theta_d, q_d, psi_d, r_d, psi_int, theta_int, n_p,
                  v_c, beta_c)
    return rows, status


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
    at ``initial_surge`` m/s.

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
    depth_rating = 100.0

    max_depth: float | None = depth_rating

    parameters: Remus100Parameters = field(default_factory=Remus100Parameters)
    current: Remus100Current = field(default_factory=Remus100Current)
    navigation: Remus100Navigation = field(default_factory=Remus100Navigation)
    initial_surge: float = 1.0

    @property
    def default_waypoints(self) -> Waypoints:
        return _MSS_WAYPOINTS

    def _noise(self, rng: np.random.Generator, n_steps: int) -> np.ndarray:
        return rng.standard_normal((n_steps, 2)) * _NOISE_STD

    def _gains(self, navigation: Remus100Navigation) -> _NavigationGains:
        kp, kd, ki = navigation.pitch_gains(float(self.parameters.mass_matrix[4, 4]))
        values = {f: getattr(navigation, f) for f in _NavigationRecord._fields
                  if f not in ("kp_theta", "kd_theta", "ki_theta")}
        return _NavigationGains(kp_theta=kp, kd_theta=kd, ki_theta=ki, **values)

    _n_rows = _N_ROWS
    _signals = _SIGNALS
    _n_carry = _N_CARRY
    _n_state = _N_STATE

    def _initial_state(self, wpt, navigation, carry) -> None:
        _initial_state(wpt, to_record(_NavigationRecord, self._gains(navigation)),
                       to_record(_CurrentRecord, self.current), float(self.initial_surge), carry)

    def _loop(self, wpt, stop_at_last_waypoint, noise, navigation, log, k_used, k_after, carry):
        p = to_record(_ModelRecord, self.parameters.compiled_constants())
        body = self.parameters.compiled_body()
        nav = to_record(_NavigationRecord, self._gains(navigation))
        cur = to_record(_CurrentRecord, self.current)
        h = self.h

        def run(start, stop, period, hook):
            return _closed_loop(wpt, start, stop, stop_at_last_waypoint, noise, p, body, nav, cur, h,
                                carry, log, k_used, k_after, period, hook)
        return run

    def _state_fields(self, state):
        state = np.ascontiguousarray(state, dtype=np.float64)
        return (state[_C_POS:_C_POS + 3].copy(), np.array(q2euler(state[_C_QUAT:_C_QUAT + 4])),
                state[_C_NU:_C_NU + 6].copy())

