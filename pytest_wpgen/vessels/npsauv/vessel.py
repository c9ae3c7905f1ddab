"""The NPS AUV as a :class:`~..base.Vessel`: its MSS plan, current noise, and what its closed loop is given."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...waypoints import Waypoints
from ..base import Vessel, to_record
from ..gnc.observers import observer_decay
from .current import NPSAUVCurrent
from .layout import LAYOUT, N_STATE
from .model import N_STATE, model_records
from .navigation import NPSAUVNavigation, PIDGains, allocation_matrix
from .parameters import NPSAUVParameters
from .step import LoopRecord, LoopSettings, closed_loop, initial_lanes

__all__ = ["NPSAUV"]


_MSS_WAYPOINTS = Waypoints(np.column_stack((
    [0.0, 50.0, 100.0, 0.0, 100.0, 200.0, 400.0],
    [0.0, 200.0, 600.0, 950.0, 1300.0, 1800.0, 2200.0],
    [0.0, 10.0, 100.0, 200.0, 200.0, 200.0, 150.0],
)))


@dataclass(frozen=True)
class NPSAUV(Vessel):
    """NPS AUV in 3-D ALOS path following (MSS SIMnpsauv, ControlFlag 2).

    ``h = 0.05 s``, ``T_final = 1500 s``; search half-width ``delta = 150 m``.
    ``max_depth = 1000 m`` is MSS's own limit for this vehicle (SIMnpsauv checks
    depth commands with ``rangeCheck(z_step, 0, 1000)``, "max 1000 m"); the
    Healey & Lienard papers give no depth rating.  It admits the reference runs
    (<= 230 m) and the search space (original depth + 150 m).
    The run starts at the first waypoint heading for the second, at
    ``u_0 = 1 m/s`` with the propeller at ``n_0 = 1000 RPM``.
    """

    name = "npsauv"
    dim = 3
    h = 0.05
    t_final = 1500.0
    delta = 150.0
    max_depth = 1000.0
    compile_seconds = 30.0
    #: measured with the former block loop (lanes in blocks of one vector), which gained nothing
    #: from more lanes per call: populations of 10 on AVX2 took 11.0 ms per lane in calls of 4 or 8
    #: lanes, 12.0 in one call (bench_search, A/B/A/B); not measured again since the port to
    #: the lockstep skeleton of the other vessels
    call_lanes = 8

    parameters: NPSAUVParameters = field(default_factory=NPSAUVParameters)
    navigation: NPSAUVNavigation = field(default_factory=NPSAUVNavigation)
    current: NPSAUVCurrent = field(default_factory=NPSAUVCurrent)
    u_0: float = 1.0
    n_0: float = 1000.0

    @property
    def model(self) -> NPSAUVParameters:
        """The vehicle's parameters under their former name (every vessel calls them ``parameters``)."""
        return self.parameters

    @property
    def default_waypoints(self) -> Waypoints:
        return _MSS_WAYPOINTS

    def pid_gains(self, navigation: NPSAUVNavigation | None = None) -> PIDGains:
        """The PID gains of ``navigation`` (default: the vessel's) on this model's inertias."""
        nav = self.navigation if navigation is None else navigation
        m = self.parameters.mass_matrix
        return nav.pid_gains(m[4, 4], m[5, 5])

    def allocation(self, navigation: NPSAUVNavigation | None = None) -> np.ndarray:
        """The (4, 2) pseudo-inverse from [tau5, tau6] / u^2 to the four fin angles."""
        nav = self.navigation if navigation is None else navigation
        return allocation_matrix(self.parameters.b_delta, nav.allocation_weights)

    def _noise(self, rng: np.random.Generator, n_steps: int) -> np.ndarray:
        """(n_steps, 3) standard normal draws for the current's random walk.

        Columns in MSS's draw order within a step: beta_c, V_c, w_c (see
        :class:`NPSAUVCurrent` for how they are scaled and saturated).
        """
        return rng.standard_normal((n_steps, 3))

    def _settings(self, navigation: NPSAUVNavigation):
        gains = self.pid_gains(navigation)
        values = {f: getattr(navigation, f) for f in ("delta_h", "delta_v", "gamma_h", "gamma_v",
                                                      "m_theta", "r_switch", "k_f", "fin_max",
                                                      "n_max", "n_target", "n_increment")}
        values.update({f: getattr(gains, f) for f in ("kp_theta", "kd_theta", "ki_theta",
                                                      "kp_psi", "kd_psi", "ki_psi")})
        values.update({f: getattr(self.current, f) for f in ("V_c", "beta_c", "w_c", "sigma_beta",
                                                             "sigma_v", "sigma_w", "beta_max",
                                                             "v_max", "w_max")})
        values.update(u_0=self.u_0, n_0=self.n_0)
        return to_record(LoopRecord, LoopSettings(**values))

    _layout = LAYOUT

    def _initial_lanes(self, wpt, n_wpt, navigation, carry) -> None:
        initial_lanes(wpt, n_wpt, self._settings(navigation), carry)

    def _lockstep(self, lean, wpt, n_wpt, noise, navigation):
        b_pseudo = tuple(float(v) for v in self.allocation(navigation).ravel())
        # the current walks only with the noise on (a batch with noise gives its lanes without a
        # seed rows of zero draws); the noise array of a run without is one row of zeros
        has_noise = bool(noise.any())
        args = (wpt, n_wpt, noise, has_noise, self._settings(navigation), model_records(self.parameters), b_pseudo,
                observer_decay(self.h, navigation.k_f), float(self.h))
        return closed_loop(bool(lean), int(wpt.shape[0])), args

    def _state_fields(self, state):
        state = np.asarray(state, dtype=np.float64)
        return state[6:9].copy(), state[9:12].copy(), state[0:6].copy()
