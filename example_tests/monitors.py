"""A runtime monitor of the kind a self-adaptive navigation would run (the "M" of MAPE-K).

It watches the yaw rate and raises an alarm when the heading keeps reversing: more
than ``max_reversals`` sign changes of r (each with |r| above ``min_rate``) within
any ``window`` seconds.  The example tests check it against the cases WPgen finds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class YawOscillationMonitor:
    window: float = 300.0          # s
    max_reversals: int = 3
    min_rate: float = np.radians(0.05)   # rad/s: ignore reversals in the noise

    def reversal_times(self, t: np.ndarray, r: np.ndarray) -> np.ndarray:
        """Times (s) at which the yaw rate changed sign with |r| above ``min_rate`` on both sides."""
        significant = np.abs(r) > self.min_rate
        idx = np.flatnonzero(significant)
        signs = np.sign(r[idx])
        flips = idx[1:][signs[1:] != signs[:-1]]
        return t[flips]

    def alarm(self, trajectory) -> bool:
        """True when some window holds more than ``max_reversals`` reversals."""
        times = self.reversal_times(np.asarray(trajectory.t), np.asarray(trajectory.velocity[:, 5]))
        if times.size <= self.max_reversals:
            return False
        spans = times[self.max_reversals:] - times[:-self.max_reversals]
        return bool(np.any(spans <= self.window))
