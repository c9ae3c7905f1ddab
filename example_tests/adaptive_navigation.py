"""A reference self-adaptive navigation: a small MAPE-K loop over the vessels' MSS navigation.

It is what a navigation team would plug into ``vessel.simulate(plan, adaptation=...)``
and what the example tests check (``test_self_adaptation.py``).  Every ``check_every``
seconds of simulated time it runs one MAPE-K iteration:

Monitor    the attitude on the active leg so far (yaw for the ship and the NPS AUV,
           yaw and pitch for the Remus 100; the last ``window`` seconds, at about 1 Hz), the position and speed;
Analyse    will this leg be unstable?  The symptom is WPgen's own criterion (the paper's
           sub-path test: the angle's autocorrelation has more than one peak above 0.1)
           applied to the leg so far, extended by holding the present attitude until the
           vessel is expected at the next waypoint - the test is over a whole leg, so the
           Monitor predicts it.  Only a settled angle (rate below ``settle_rate``) is
           extrapolated;
Plan       a gentler navigation: a longer look-ahead distance (``look_ahead_factor``),
           or, once that would leave its bounds, a lower autopilot bandwidth
           (``gain_factor``);
Legitimate every planned value inside ``bounds`` (the MAPLE-K extension), else the plan
           is dropped and the reason kept;
Execute    return the new navigation (the simulator applies it from that time on);
Knowledge  what was seen and done (:attr:`log`), the legs already adapted (one
           adaptation per leg), the plan's waypoints (through the observation).

Parameters are per vessel (:meth:`AdaptiveNavigation.for_vessel`).  A new run (time
going back) resets the knowledge, so one object can serve many runs.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pytest_wpgen.oracles import ClassifierSettings, signal_is_unstable

__all__ = ["AdaptiveNavigation", "PLANS", "BOUNDS"]

#: What each vessel's Plan step changes: (look-ahead parameters, autopilot bandwidth parameters).
PLANS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "mariner": (("delta_h",), ("wn",)),
    "remus100": (("delta_h", "delta_v"), ("w_theta",)),
    "npsauv": (("delta_h", "delta_v"), ("wn_psi", "wn_theta")),
}

#: The legitimate region of each planned parameter (m, rad/s), per vessel.
BOUNDS: dict[str, dict[str, tuple[float, float]]] = {
    "mariner": {"delta_h": (300.0, 1500.0), "wn": (0.03, 0.08)},
    "remus100": {"delta_h": (10.0, 60.0), "delta_v": (10.0, 60.0), "w_theta": (0.4, 1.2)},
    "npsauv": {"delta_h": (10.0, 60.0), "delta_v": (10.0, 60.0), "wn_psi": (0.5, 1.5), "wn_theta": (0.3, 1.0)},
}

# window (s), analysis period (s), youngest leg analysed (s), settled rate (rad/s)
_TIMING = {
    "mariner": (600.0, 10.0, 60.0, math.radians(0.05)),
    "remus100": (120.0, 5.0, 15.0, math.radians(0.1)),
    "npsauv": (120.0, 5.0, 15.0, math.radians(0.1)),
}
_ANGLES = ("roll", "pitch", "yaw")

#: Attitude angles the Monitor watches (2 yaw, 1 pitch).  The ship has only yaw.  The NPS
#: AUV's failure mode is a rudder-saturated yaw limit cycle; its pitch loop settles so
#: slowly after a dive that the whole-leg prediction mistakes it for an oscillation
#: (a false alarm on MSS's own plan), so only its yaw is watched.
_SIGNALS_WATCHED = {"mariner": (2,), "remus100": (2, 1), "npsauv": (2,)}
_RATE_COLUMN = {0: 3, 1: 4, 2: 5}      # attitude column -> body rate column (p, q, r)


#: What the Monitor tests a predicted window with: tuned on the raw autocorrelation (the authors'
#: xcorr, no mean removal); on a short window the autocovariance reads the settling of pitch after
#: a depth change as an oscillation.
MONITOR_CLASSIFIER = ClassifierSettings(remove_mean=False)


@dataclass
class AdaptiveNavigation:
    """A MAPE-K adaptation callback (see the module docstring).

    ``signals``: attitude columns monitored (0 roll, 1 pitch, 2 yaw); ``window``,
    ``check_every`` and ``min_leg_time`` in s, ``settle_rate`` in rad/s; ``plan``:
    (look-ahead names, bandwidth names) of the vessel's navigation; ``bounds``: the
    legitimate ``(low, high)`` of each planned parameter.
    """

    vessel: str
    signals: tuple[int, ...]
    window: float
    check_every: float
    min_leg_time: float
    settle_rate: float
    plan: tuple[tuple[str, ...], tuple[str, ...]]
    bounds: dict[str, tuple[float, float]]
    look_ahead_factor: float = 1.5
    gain_factor: float = 0.8
    classifier: ClassifierSettings = field(default_factory=lambda: MONITOR_CLASSIFIER)
    # Knowledge
    log: list[tuple[float, str]] = field(default_factory=list, repr=False)
    _adapted_legs: set[int] = field(default_factory=set, repr=False)
    _last_check: float = field(default=-math.inf, repr=False)

    @classmethod
    def for_vessel(cls, name: str, **changes: Any) -> "AdaptiveNavigation":
        """The reference settings for vessel ``name`` (``"mariner"``, ``"remus100"``, ``"npsauv"``)."""
        window, check_every, min_leg_time, settle_rate = _TIMING[name]
        settings = dict(vessel=name, signals=_SIGNALS_WATCHED[name], window=window,
                        check_every=check_every, min_leg_time=min_leg_time, settle_rate=settle_rate,
                        plan=PLANS[name], bounds=dict(BOUNDS[name]))
        settings.update(changes)
        return cls(**settings)

    # -- the MAPE-K loop ------------------------------------------------------------------
    def __call__(self, obs):
        if obs.t < self._last_check:            # a new run: forget the previous one
            self.reset()
        if obs.t - self._last_check < self.check_every:
            return None
        self._last_check = obs.t
        symptom = self.monitor_and_analyse(obs)
        if symptom is None:
            return None
        self._adapted_legs.add(obs.leg)          # one try per leg
        changes = self.plan_changes(obs.navigation)
        reason = self.legitimate(changes)
        if reason:
            self.log.append((obs.t, f"{symptom}; plan rejected: {reason}"))
            return None
        self.log.append((obs.t, f"{symptom}; adapt {changes}"))
        return self.execute(obs.navigation, changes)

    def reset(self) -> None:
        self.log.clear()
        self._adapted_legs.clear()
        self._last_check = -math.inf

    def monitor_and_analyse(self, obs) -> str | None:
        """The symptom predicted for the active leg (a short text), or None."""
        leg = obs.leg
        if leg < 0 or leg in self._adapted_legs or obs.t - obs.leg_start < self.min_leg_time:
            return None
        recent = obs.recent(self.window, current_leg=True)
        stride = max(1, int(round(1.0 / obs.h)))           # about 1 Hz is plenty for an attitude angle
        attitude = recent.attitude[::stride]
        rates = obs.velocity
        # time to the next waypoint at the present speed (the ship switches R_switch before it)
        position = obs.position[:obs.waypoints.dim]
        target = obs.waypoints.array[leg + 1]
        speed = max(float(np.linalg.norm(rates[:3])), 0.1)
        r_switch = obs.navigation.r_switch if obs.waypoints.dim == 2 else 0.0
        remaining = max(0.0, float(np.linalg.norm(target - position)) - r_switch) / speed
        n_ahead = int(remaining / (stride * obs.h))
        for column in self.signals:
            if abs(rates[_RATE_COLUMN[column]]) > self.settle_rate:
                continue                                     # still turning: nothing to extrapolate
            angle = attitude[:, column]
            if np.ptp(angle) > math.pi:                      # a yaw crossing +-pi
                angle = np.unwrap(angle)
            predicted = np.concatenate((angle, np.full(n_ahead, angle[-1])))
            if signal_is_unstable(predicted, self.classifier):
                return (f"{_ANGLES[column]} predicted to oscillate on leg {leg + 1} "
                        f"({obs.t - obs.leg_start:.0f} s into it, {remaining:.0f} s to go)")
        return None

    def plan_changes(self, navigation) -> dict[str, float]:
        """A longer look-ahead; a lower bandwidth once the look-ahead would leave its bounds."""
        look_ahead, bandwidth = self.plan
        longer = {name: getattr(navigation, name) * self.look_ahead_factor for name in look_ahead}
        if not self.legitimate(longer):
            return longer
        return {name: getattr(navigation, name) * self.gain_factor for name in bandwidth}

    def legitimate(self, changes: dict[str, float]) -> str:
        """Why ``changes`` are not legitimate ('' when they are)."""
        for name, value in changes.items():
            low, high = self.bounds.get(name, (-math.inf, math.inf))
            if not low <= value <= high:
                return f"{name} = {value:.4g} outside [{low:g}, {high:g}]"
        return ""

    def execute(self, navigation, changes: dict[str, float]):
        return dataclasses.replace(navigation, **changes)
