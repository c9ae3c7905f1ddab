"""The Remus 100 as a :class:`~..base.Vessel`: its MSS plan, current noise, and what its closed loop is given."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...waypoints import Waypoints
from ..base import Vessel, to_record
from ..gnc.kinematics import euler_of_quaternion
from ..gnc.observers import observer_decay
from .current import CurrentRecord, Remus100Current
from .layout import C_NU, C_POS, C_QUAT, LAYOUT
from .model import Body
from .navigation import NavigationGains, NavigationRecord, Remus100Navigation
from .parameters import ModelRecord, Remus100Parameters
from .step import StepConstants, closed_loop, initial_lanes

__all__ = ["Remus100"]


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

    def _gains(self, navigation: Remus100Navigation) -> NavigationGains:
        pitch = navigation.pitch_gains(float(self.parameters.mass_matrix[4, 4]))
        values = {f: getattr(navigation, f) for f in NavigationRecord._fields
                  if f not in ("kp_theta", "kd_theta", "ki_theta")}
        return NavigationGains(kp_theta=pitch.kp, kd_theta=pitch.kd, ki_theta=pitch.ki, **values)

    _layout = LAYOUT

    def _initial_lanes(self, wpt, n_wpt, navigation, carry) -> None:
        initial_lanes(wpt, n_wpt, to_record(NavigationRecord, self._gains(navigation)),
                       to_record(CurrentRecord, self.current), float(self.u_0), carry)

    def _lockstep(self, lean, wpt, n_wpt, noise, navigation):
        gains = self._gains(navigation)
        constants = StepConstants(decay_speed=math.exp(-self.h * self.current.w_speed),
                                   decay_direction=math.exp(-self.h * self.current.w_direction),
                                   observer_phi=observer_decay(self.h, gains.k_f))
        args = (wpt, n_wpt, noise, to_record(ModelRecord, self.parameters.compiled_constants()),
                Body.of(self.parameters), to_record(NavigationRecord, gains),
                to_record(CurrentRecord, self.current), float(self.h), constants)
        return closed_loop(bool(lean), int(wpt.shape[0])), args

    def _state_fields(self, state):
        state = np.ascontiguousarray(state, dtype=np.float64)
        attitude = np.array(euler_of_quaternion(*(float(v) for v in state[C_QUAT:C_QUAT + 4])))
        return state[C_POS:C_POS + 3].copy(), attitude, state[C_NU:C_NU + 6].copy()   # as the log has them
