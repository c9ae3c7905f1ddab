"""Sub-path classes: stable / unstable / missing, per leg (paper, "Classification of sub-paths and paths").

For each leg the vessel completed (it reached the leg's end waypoint), every
selected signal (by default the attitude angles roll, pitch and yaw) is tested
for oscillation:

1. take the signal's samples on that leg (angles unwrapped, so a wrapped yaw
   crossing +-pi is not mistaken for a jump);
2. compute its full two-sided normalised autocorrelation,
   ``acf[k] = sum_t x_t x_{t+k} / sum_t x_t^2`` for lags -(K-1)..K-1 — MATLAB's
   ``xcorr(x, 'coeff')``, without mean removal, as in the authors' code;
3. count the peaks of ``acf`` higher than ``threshold`` that are at least
   ``min_peak_distance * K`` lags apart (the authors' code: about K/100);
4. the signal is *unstable* if there is more than one such peak.  The lag-0 peak
   (acf = 1) always counts, so this means "the signal correlates with a shifted
   copy of itself": it oscillates.

A leg is ``"unstable"`` when any of its signals is unstable, ``"stable"``
otherwise, and ``"missing"`` when the vessel never reached its end waypoint
(the paper: "the vessel fails to reach a waypoint"); this covers the leg it
was on when the run ended and every later leg, which it never started.
The *path type* is the tuple of the leg classes.

A constant signal (peak-to-peak range <= ``constant_tol``, e.g. a ship's roll
and pitch, which are identically zero) has no oscillation and counts as
stable; its normalised autocorrelation would be 0/0 for an all-zero signal.
So would a leg of fewer than 3 samples (no peak can be told apart).

Defaults follow the paper (threshold 0.1; roll, pitch, yaw for every vessel).
:meth:`ClassifierSettings.authors_code` gives the authors' MATLAB choices
(threshold 0.01; surge and sway velocities for the Mariner).  Because the mean
is not removed, an oscillation around a non-zero value (heading 1 rad) shows
less than the same oscillation around zero; ``remove_mean=True`` classifies
the fluctuation alone.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy import fft
from scipy.signal import find_peaks

__all__ = [
    "LEG_CLASSES", "SIGNALS", "ClassifierSettings",
    "normalised_autocorrelation", "count_peaks", "signal_is_unstable",
    "classify_leg", "leg_classes", "classify_trajectory", "trajectory_signals", "path_type",
]

#: The sub-path classes.
LEG_CLASSES = ("stable", "unstable", "missing")

#: Signal names a classifier can use -> (Trajectory attribute, column, is an angle).
SIGNALS: Mapping[str, tuple[str, int, bool]] = {
    "roll": ("attitude", 0, True),
    "pitch": ("attitude", 1, True),
    "yaw": ("attitude", 2, True),
    "surge": ("velocity", 0, False),
    "sway": ("velocity", 1, False),
    "heave": ("velocity", 2, False),
    "p": ("velocity", 3, False),
    "q": ("velocity", 4, False),
    "r": ("velocity", 5, False),
}


@dataclass(frozen=True)
class ClassifierSettings:
    """How legs are classified.

    threshold : minimum autocorrelation peak height (dimensionless; paper 0.1).
    signals : names from :data:`SIGNALS` (paper: roll, pitch, yaw).
    min_peak_distance : minimum spacing of counted peaks, as a fraction of the
        leg's sample count (authors' code: 1/100).
    remove_mean : subtract the leg mean before the autocorrelation (default no,
        as in ``xcorr(x, 'coeff')``).
    constant_tol : a signal whose peak-to-peak range on the leg is at most this
        (its own units: rad, m/s, rad/s) is constant, hence stable.
    """

    threshold: float = 0.1
    signals: tuple[str, ...] = ("roll", "pitch", "yaw")
    min_peak_distance: float = 0.01
    remove_mean: bool = False
    constant_tol: float = 1e-12

    def __post_init__(self) -> None:
        object.__setattr__(self, "signals", tuple(self.signals))
        if not self.signals:
            raise ValueError("a classifier needs at least one signal")
        unknown = [s for s in self.signals if s not in SIGNALS]
        if unknown:
            raise ValueError(f"unknown classification signal(s) {unknown}; known: {', '.join(SIGNALS)}")
        if not (0.0 < float(self.threshold) < 1.0):
            raise ValueError(f"classification threshold must be in (0, 1); got {self.threshold!r}")
        if not (0.0 <= float(self.min_peak_distance) < 1.0):
            raise ValueError(f"min_peak_distance must be a fraction in [0, 1); got {self.min_peak_distance!r}")
        if float(self.constant_tol) < 0.0:
            raise ValueError(f"constant_tol must be >= 0; got {self.constant_tol!r}")

    @classmethod
    def authors_code(cls, vessel: str) -> "ClassifierSettings":
        """The authors' MATLAB choices: threshold 0.01; the Mariner uses surge and sway."""
        signals = ("surge", "sway") if vessel == "mariner" else ("roll", "pitch", "yaw")
        return cls(threshold=0.01, signals=signals)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        d = asdict(self)
        d["signals"] = list(self.signals)
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "ClassifierSettings":
        """Inverse of :meth:`to_dict`."""
        return cls(**{**data, "signals": tuple(data.get("signals", cls.signals))})


def normalised_autocorrelation(x: np.ndarray, remove_mean: bool = False) -> np.ndarray:
    """Two-sided normalised autocorrelation (2K - 1,) of a signal (K,), lag 0 in the middle = 1.

    Raises ``ValueError`` for an all-zero signal, whose normalisation is undefined.
    """
    x = np.asarray(x, dtype=np.float64)
    if remove_mean:
        x = x - x.mean()
    if not np.any(x):
        raise ValueError("the normalised autocorrelation of an all-zero signal is undefined")
    k = x.size
    n = fft.next_fast_len(2 * k - 1, real=True)   # >= 2k - 1: no circular wrap of the lags
    spectrum = fft.rfft(x, n)
    r = fft.irfft(spectrum.real ** 2 + spectrum.imag ** 2, n)   # zero-padded: the exact linear lags
    # r[0] is the signal's energy sum(x^2); dividing by it makes lag 0 exactly 1
    return np.concatenate([r[n - k + 1:], r[:k]]) / r[0]


def count_peaks(acf: np.ndarray, threshold: float, min_distance: int = 1) -> int:
    """Number of local maxima of ``acf`` higher than ``threshold``, at least ``min_distance`` apart."""
    peaks, _ = find_peaks(acf, height=np.nextafter(threshold, np.inf), distance=max(1, int(min_distance)))
    return int(peaks.size)


def signal_is_unstable(x: np.ndarray, settings: ClassifierSettings = ClassifierSettings()) -> bool:
    """True when the signal oscillates: more than one autocorrelation peak above the threshold."""
    x = np.asarray(x, dtype=np.float64)
    if x.size < 3 or np.ptp(x) <= settings.constant_tol:
        return False
    acf = normalised_autocorrelation(x, settings.remove_mean)
    distance = int(settings.min_peak_distance * x.size)
    return count_peaks(acf, settings.threshold, distance) > 1


def classify_leg(signals: np.ndarray, settings: ClassifierSettings = ClassifierSettings()) -> str:
    """``"unstable"`` if any column of ``signals`` (K, S) is unstable, else ``"stable"``."""
    signals = np.asarray(signals, dtype=np.float64)
    if signals.ndim == 1:
        signals = signals[:, None]
    return "unstable" if any(signal_is_unstable(signals[:, j], settings) for j in range(signals.shape[1])) \
        else "stable"


def leg_classes(signals: np.ndarray, leg: np.ndarray, n_legs: int, n_completed: int,
                settings: ClassifierSettings = ClassifierSettings()) -> tuple[str, ...]:
    """Classes of the ``n_legs`` legs from per-sample signals (K, S) and leg indices (K,).

    Legs ``0 .. n_completed - 1`` (whose end waypoint was reached) are classified
    from their samples; the others are ``"missing"``.
    """
    signals = np.asarray(signals, dtype=np.float64)
    if signals.ndim == 1:
        signals = signals[:, None]
    leg = np.asarray(leg)
    if signals.shape[0] != leg.shape[0]:
        raise ValueError(f"signals have {signals.shape[0]} samples but leg has {leg.shape[0]}")
    if not 0 <= n_completed <= n_legs:
        raise ValueError(f"n_completed must be in 0..{n_legs}; got {n_completed}")
    rows = _leg_rows(leg)
    out = []
    for i in range(n_legs):
        if i >= n_completed:
            out.append("missing")
        else:
            out.append(classify_leg(signals[rows(i)], settings))
    return tuple(out)


def _leg_rows(leg: np.ndarray):
    """A function leg index -> the rows of that leg: a slice when every leg is one contiguous run
    (as a simulation logs them), a boolean mask otherwise."""
    if leg.size == 0:
        return lambda i: slice(0, 0)
    starts = np.flatnonzero(np.r_[True, leg[1:] != leg[:-1]])
    labels = leg[starts]
    if np.unique(labels).size != labels.size:
        return lambda i: leg == i
    ends = np.r_[starts[1:], leg.size]
    runs = {int(label): slice(int(a), int(b)) for label, a, b in zip(labels, starts, ends)}
    return lambda i: runs.get(i, slice(0, 0))


def trajectory_signals(trajectory: Any, names: Sequence[str]) -> np.ndarray:
    """The named signals of a :class:`~pytest_wpgen.vessels.Trajectory` as a (K, S) array.

    Angles are unwrapped along the whole run.
    """
    columns = []
    for name in names:
        if name not in SIGNALS:
            raise ValueError(f"unknown classification signal {name!r}; known: {', '.join(SIGNALS)}")
        attribute, column, is_angle = SIGNALS[name]
        x = np.asarray(getattr(trajectory, attribute)[:, column], dtype=np.float64)
        # a 2*pi wrap needs a range > pi: skip the unwrap pass otherwise
        columns.append(np.unwrap(x) if is_angle and x.size and np.ptp(x) > np.pi else x)
    return np.stack(columns, axis=1) if columns else np.empty((0, 0))


def classify_trajectory(trajectory: Any, settings: ClassifierSettings = ClassifierSettings()) -> tuple[str, ...]:
    """Leg classes of a simulated run (one per leg of its plan).

    The number of completed legs is the number of waypoint switches.
    """
    signals = trajectory_signals(trajectory, settings.signals)
    n_legs = trajectory.waypoints.n - 1
    n_completed = min(len(trajectory.switch_times), n_legs)
    return leg_classes(signals, trajectory.leg, n_legs, n_completed, settings)


def path_type(classes: Sequence[str]) -> tuple[str, ...]:
    """The path type: the tuple of leg classes (validated)."""
    classes = tuple(classes)
    bad = [c for c in classes if c not in LEG_CLASSES]
    if bad:
        raise ValueError(f"unknown leg class(es) {bad}; known: {', '.join(LEG_CLASSES)}")
    return classes
