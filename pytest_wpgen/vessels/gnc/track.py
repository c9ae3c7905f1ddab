"""The ALOS-3D track state: one block of a lockstep kernel's carried state, written once.

A vessel that follows its waypoints with :func:`.guidance.alos_3d_track` and steers on two
LOS observers (:func:`.observers.los_observer_lanes`: pitch ``theta_d, q_d`` and yaw ``psi_d,
r_d``) carries the same state from step to step: the active waypoint, the crab-angle
estimates, the observers and the active leg as :func:`.guidance.alos_3d_leg` gives it (cached
when the lane switches).  These are :data:`N_TRACK` consecutive rows of its ``carry``
(n_carry, L) float64 array (one column per lane, :mod:`..kernel.lockstep`) from a base row its
layout chooses (``C_TRACK``), at the offsets ``TRACK_*`` below:

=====================  ===================================================================
``TRACK_K``            active waypoint index ``k`` (0-based, as a float)
``TRACK_ALPHA_HAT``    vertical crab-angle estimate ``alpha_c_hat`` (rad)
``TRACK_BETA_HAT``     horizontal crab-angle estimate ``beta_c_hat`` (rad)
``TRACK_THETA_D``      pitch observer: reference ``theta_d`` (rad), its rate ``q_d`` (rad/s)
``TRACK_Q_D``
``TRACK_PSI_D``        yaw observer: reference ``psi_d`` (rad), its rate ``r_d`` (rad/s)
``TRACK_R_D``
``TRACK_LEG`` (+12)    the leg of waypoint ``TRACK_LEG_K``: ``x_k, y_k, z_k, x_next, y_next,
                       z_next`` (m, NED), ``pi_h, pi_v, cos pi_h, sin pi_h, cos pi_v, sin pi_v``
                       (rad and their cosines and sines), :func:`.guidance.alos_3d_leg`'s order
``TRACK_CAN_SWITCH``   1.0 while a next waypoint exists (``k < N - 1``), else 0.0
``TRACK_LEG_K``        the ``k`` the cached leg belongs to
=====================  ===================================================================

The lane form (each function works on lane ``b`` of ``carry``; ``base`` is the layout's
constant base row): :func:`load_track` at the start of a lane's step, :func:`store_track` at
its end; after the lane loop, :func:`cache_leg` for each lane that :func:`switched` (its next
step follows the new leg); :func:`start_track` for step 0.  :func:`load_track`,
:func:`store_track` and :func:`switched` are inlined by LLVM into the lane loop
(:func:`..kernel.intrinsics.lane_function`), where ``base`` is a constant again: the rows stay a
constant distance apart and the loop vectorises as before.  The loop over the lanes that switched
and its branch stay in the step: a helper holding them would take the arrays across a call that
may cache a leg, and numba then keeps their reference counts (atomic operations) on every step.
"""

from __future__ import annotations

from ..kernel.intrinsics import lane_function
from ..kernel.jit import compiled
from .guidance import alos_3d_leg

__all__ = ["TRACK_K", "TRACK_ALPHA_HAT", "TRACK_BETA_HAT", "TRACK_THETA_D", "TRACK_Q_D", "TRACK_PSI_D", "TRACK_R_D",
           "TRACK_LEG", "N_LEG", "TRACK_CAN_SWITCH", "TRACK_LEG_K", "N_TRACK", "start_track", "cache_leg",
           "switched", "load_track", "store_track"]

TRACK_K = 0
TRACK_ALPHA_HAT = 1
TRACK_BETA_HAT = 2
TRACK_THETA_D = 3
TRACK_Q_D = 4
TRACK_PSI_D = 5
TRACK_R_D = 6
TRACK_LEG = 7                  # N_LEG rows, alos_3d_leg's order
N_LEG = 12
TRACK_CAN_SWITCH = TRACK_LEG + N_LEG
TRACK_LEG_K = TRACK_CAN_SWITCH + 1
N_TRACK = TRACK_LEG_K + 1


@compiled
def cache_leg(wpt, n_wpt, carry, base, b):
    """Cache the leg of lane ``b``'s active waypoint (row ``base + TRACK_K``) as ALOS3D reads it
    (:func:`.guidance.alos_3d_leg`, scalar ``math``): ``wpt`` (L, N, 3) the waypoints of every lane
    (NED, m), ``n_wpt`` (L,) how many of them are lane ``b``'s plan."""
    n = n_wpt[b]
    k = int(carry[base + TRACK_K, b])
    leg = alos_3d_leg(wpt[b], n, k)
    for j in range(N_LEG):
        carry[base + TRACK_LEG + j, b] = leg[j]
    carry[base + TRACK_CAN_SWITCH, b] = 1.0 if k < n - 1 else 0.0
    carry[base + TRACK_LEG_K, b] = k


@compiled
def start_track(wpt, n_wpt, psi_d, carry, base, b):
    """The track state of step 0 of lane ``b``: waypoint 0 active, the crab-angle estimates and the
    observers at zero but the yaw reference ``psi_d`` (rad), the first leg cached."""
    for j in range(TRACK_LEG):
        carry[base + j, b] = 0.0
    carry[base + TRACK_PSI_D, b] = psi_d
    cache_leg(wpt, n_wpt, carry, base, b)


@compiled
def switched(carry, base, b):
    """Whether lane ``b`` switched waypoint in its last step: its cached leg belongs to another ``k``
    (then :func:`cache_leg`, so that its next step follows the new leg)."""
    lane_function()
    return carry[base + TRACK_K, b] != carry[base + TRACK_LEG_K, b]


@compiled
def load_track(carry, base, b):
    """Lane ``b``'s track state: ``(k, alpha_hat, beta_hat, theta_d, q_d, psi_d, r_d, leg, can_switch)``,
    ``k`` as a float, angles in rad and rates in rad/s, ``leg`` the 12-tuple of
    :func:`.guidance.alos_3d_leg` (what :func:`.guidance.alos_3d_track` reads), ``can_switch`` a bool."""
    lane_function()
    leg = (carry[base + TRACK_LEG, b], carry[base + TRACK_LEG + 1, b], carry[base + TRACK_LEG + 2, b],
           carry[base + TRACK_LEG + 3, b], carry[base + TRACK_LEG + 4, b], carry[base + TRACK_LEG + 5, b],
           carry[base + TRACK_LEG + 6, b], carry[base + TRACK_LEG + 7, b], carry[base + TRACK_LEG + 8, b],
           carry[base + TRACK_LEG + 9, b], carry[base + TRACK_LEG + 10, b], carry[base + TRACK_LEG + 11, b])
    return (carry[base + TRACK_K, b], carry[base + TRACK_ALPHA_HAT, b], carry[base + TRACK_BETA_HAT, b],
            carry[base + TRACK_THETA_D, b], carry[base + TRACK_Q_D, b], carry[base + TRACK_PSI_D, b],
            carry[base + TRACK_R_D, b], leg, carry[base + TRACK_CAN_SWITCH, b] != 0.0)


@compiled
def store_track(carry, base, b, k, switch, alpha_hat, beta_hat, theta_d, q_d, psi_d, r_d):
    """Lane ``b``'s track state after its step: waypoint ``k + 1`` active if ``switch`` else ``k``, the
    updated crab-angle estimates (rad) and observers (rad, rad/s).  The new leg of a lane that
    switched is cached after the lane loop (:func:`switched`, :func:`cache_leg`)."""
    lane_function()
    carry[base + TRACK_K, b] = k + 1.0 if switch else k
    carry[base + TRACK_ALPHA_HAT, b] = alpha_hat
    carry[base + TRACK_BETA_HAT, b] = beta_hat
    carry[base + TRACK_THETA_D, b] = theta_d
    carry[base + TRACK_Q_D, b] = q_d
    carry[base + TRACK_PSI_D, b] = psi_d
    carry[base + TRACK_R_D, b] = r_d
