"""The Mariner as a :class:`~..base.Vessel`: its MSS plan, noise, and what its closed loop is given."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...waypoints import Waypoints
from ..base import Vessel, to_record
from ..gnc.observers import observer_decay
from .layout import LAYOUT
from .model import MassRecord, MassTerms
from .navigation import MarinerNavigation, NavigationGains, NavigationRecord
from .parameters import MarinerParameters, ParameterRecord
from .step import closed_loop, initial_lanes

__all__ = ["Mariner"]


_MSS_WAYPOINTS = Waypoints(np.column_stack((
    [0.0, 2000.0, 5000.0, 3000.0, 6000.0, 10000.0],
    [0.0, 0.0, 5000.0, 8000.0, 12000.0, 12000.0],
)))

#: MSS measurement noise standard deviations on (r rad/s, x m, y m, psi rad).
_NOISE_STD = np.array([1e-4, 0.01, 0.01, 1e-4])


@dataclass(frozen=True)
class Mariner(Vessel):
    """Mariner-class cargo ship in LOS path following (MSS SIMmariner, ControlFlag 2).

    ``h = 0.05 s``, ``T_final = 3000 s``; search half-width ``delta = 400 m``.
    """

    name = "mariner"
    dim = 2
    h = 0.05
    t_final = 3000.0
    delta = 400.0
    compile_seconds = 10.0
    max_depth = None

    parameters: MarinerParameters = field(default_factory=MarinerParameters)
    navigation: MarinerNavigation = field(default_factory=MarinerNavigation)

    @property
    def default_waypoints(self) -> Waypoints:
        return _MSS_WAYPOINTS

    def _noise(self, rng: np.random.Generator, n_steps: int) -> np.ndarray:
        return rng.standard_normal((n_steps, 4)) * _NOISE_STD

    _layout = LAYOUT

    def _initial_lanes(self, wpt, n_wpt, navigation, carry) -> None:
        initial_lanes(wpt, n_wpt, float(self.parameters.U0), carry)

    def _lockstep(self, lean, wpt, n_wpt, noise, navigation):
        gains = NavigationGains(**{f: getattr(navigation, f) for f in NavigationRecord._fields})
        model = (to_record(ParameterRecord, self.parameters),
                 to_record(MassRecord, MassTerms.of(self.parameters)))
        args = (wpt, n_wpt, noise, model, to_record(NavigationRecord, gains), float(self.h),
                observer_decay(self.h, navigation.k_f))
        return closed_loop(bool(lean), int(wpt.shape[0])), args

    def _state_fields(self, state):
        u, v, r, x_n, y_e, psi, _ = state
        return (np.array([x_n, y_e, 0.0]), np.array([0.0, 0.0, psi]),
                np.array([self.parameters.U0 + u, v, 0.0, 0.0, 0.0, r]))
