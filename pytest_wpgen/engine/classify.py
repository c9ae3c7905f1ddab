"""Sub-path classes: stable / unstable / missing, per leg (paper, "Classification of sub-paths and paths").

For each leg the vessel completed, every selected signal (by default the
attitude angles roll, pitch and yaw) is tested for oscillation:

1. take the signal's samples on that leg (angles unwrapped along the run, so a
   yaw crossing +-pi is not mistaken for a jump);
2. remove the leg mean (``remove_mean``, the paper reading's default): what is
   measured is the *autocovariance*, the oscillation around the leg's level.
   A ship's yaw on a leg oscillates around the leg's course, which is almost
   never 0 rad; without the mean removal the constant course dominates the
   autocorrelation and hides the oscillation (``1.0 + 0.05 sin(2 pi t / 40)``
   would read "stable");
3. compute the full two-sided normalised autocorrelation,
   ``acf[k] = sum_t x_t x_{t+k} / sum_t x_t^2`` for lags -(K-1)..K-1 — MATLAB's
   ``xcorr(x, 'coeff')`` of the (centred) samples;
4. count the peaks of ``acf`` higher than ``threshold`` that are at least
   ``min_peak_distance * K`` lags apart (the authors' code: about K/100);
5. the signal is *unstable* under the peak rule:

   * ``"paper"``: more than one such peak ("more than one threshold peak
     above 0.1"; lag 0, acf = 1, always counts);
   * ``"authors-code"``: the peaks minus one for the lag-0 peak, at least one
     left.  The two-sided acf is symmetric, so side peaks come in pairs
     (lag -k and +k) and both rules give the same class on every signal; the
     rule is kept as the code wrote it so that a profile names it.

   Either way a signal is unstable exactly when its acf has a local maximum
   above ``threshold`` at a lag ``k >= min_peak_distance * K`` — the fast path
   (:func:`classify_lanes`) tests that directly on batched FFTs.

A leg is ``"unstable"`` when any of its signals is unstable, ``"stable"``
otherwise, and ``"missing"`` when the vessel never reached its end waypoint.

Legs come from one of two splits (``leg_split``):

* ``"guidance"`` (default): the guidance's active leg per sample; a leg is
  completed when the guidance switched past its end waypoint;
* ``"r-switch"`` (the authors' code): the first sample within ``R_switch`` (m,
  Euclidean over the waypoints' D coordinates) of waypoint k+1 ends leg k; the
  search for the next waypoint starts after it; a waypoint never come within
  ``R_switch`` of is skipped once (its leg merges into the next one found) and
  two in a row end the split; samples after the last boundary found join the
  last leg.  The legs found are classified in order, the rest are missing.

A constant signal (peak-to-peak range <= ``constant_tol``, e.g. a ship's roll
and pitch, which are identically zero) has no oscillation and counts as
stable; so does a leg of fewer than 3 samples.

:meth:`ClassifierSettings.authors_code` gives the authors' MATLAB choices
(threshold 0.01; surge and sway velocities for the Mariner; no mean removal;
their peak rule and leg split).  Named profiles carrying these settings live
in :mod:`pytest_wpgen.profiles`.

Two entry points classify runs: :func:`classify_trajectory` (one full
:class:`~pytest_wpgen.vessels.Trajectory`) and :func:`classify_lanes` (a batch
of :class:`LaneRecord` s, the lean per-lane log of a batched simulation: the
active leg per sample, the classified signals, the positions).  Both run the
same batched code; :func:`signal_is_unstable` is the per-signal reference with
scipy's ``find_peaks``, against which the fast path is tested.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from scipy import fft
from scipy.signal import find_peaks

from ..vessels.kernel import compiled

__all__ = [
    "LEG_CLASSES", "SIGNALS", "PEAK_RULES", "LEG_SPLITS", "ClassifierSettings", "LaneRecord",
    "normalised_autocorrelation", "count_peaks", "signal_is_unstable",
    "classify_leg", "leg_classes", "leg_segments", "classify_lanes", "classify_trajectory",
    "trajectory_signals", "path_type", "missed_waypoint",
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

#: Peak rules: the paper's text and the authors' code (equivalent on a symmetric acf, see the module doc).
PEAK_RULES = ("paper", "authors-code")
#: Leg splits: the guidance's active leg, or the authors' first sample within R_switch.
LEG_SPLITS = ("guidance", "r-switch")


@dataclass(frozen=True)
class ClassifierSettings:
    """How legs are classified.

    threshold : minimum autocorrelation peak height (dimensionless; paper 0.1).
    signals : names from :data:`SIGNALS` (paper: roll, pitch, yaw).
    min_peak_distance : minimum spacing of counted peaks, as a fraction of the
        leg's sample count (authors' code: 1/100).
    remove_mean : subtract the leg mean before the autocorrelation, i.e. use the
        autocovariance (default yes, the paper reading; the authors' code: no).
    constant_tol : a signal whose peak-to-peak range on the leg is at most this
        (its own units: rad, m/s, rad/s) is constant, hence stable.
    peak_rule : one of :data:`PEAK_RULES`.
    leg_split : one of :data:`LEG_SPLITS`; ``"r-switch"`` needs the vessel's
        R_switch and the positions of the run.
    """

    threshold: float = 0.1
    signals: tuple[str, ...] = ("roll", "pitch", "yaw")
    min_peak_distance: float = 0.01
    remove_mean: bool = True
    constant_tol: float = 1e-12
    peak_rule: str = "paper"
    leg_split: str = "guidance"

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
        if not isinstance(self.remove_mean, (bool, np.bool_)):
            raise ValueError(f"remove_mean must be True or False; got {self.remove_mean!r}")
        if self.peak_rule not in PEAK_RULES:
            raise ValueError(f"unknown peak rule {self.peak_rule!r}; known: {', '.join(PEAK_RULES)}")
        if self.leg_split not in LEG_SPLITS:
            raise ValueError(f"unknown leg split {self.leg_split!r}; known: {', '.join(LEG_SPLITS)}")

    def replace(self, **changes: Any) -> "ClassifierSettings":
        """A copy with some fields changed (validated)."""
        return type(self)(**{**asdict(self), **changes})

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        d = asdict(self)
        d["signals"] = list(self.signals)
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "ClassifierSettings":
        """Inverse of :meth:`to_dict`.  Results saved before mean removal was a choice did not remove it."""
        data = {"remove_mean": False, **data}
        return cls(**{**data, "signals": tuple(data.get("signals", cls.signals))})


# ---- the reference: one signal at a time ---------------------------------------------------
def normalised_autocorrelation(x: np.ndarray, remove_mean: bool = True) -> np.ndarray:
    """Two-sided normalised autocorrelation (2K - 1,) of a signal (K,), lag 0 in the middle = 1.

    ``remove_mean`` (default) centres the signal first, which makes it the
    normalised autocovariance; ``remove_mean=False`` is ``xcorr(x, 'coeff')`` of
    the raw samples.  Raises ``ValueError`` for an all-zero (after centring: a
    constant) signal, whose normalisation is undefined.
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


def _min_lag(settings: ClassifierSettings, k: int) -> int:
    """The smallest lag (samples) a counted side peak may have on a leg of ``k`` samples."""
    return max(1, int(settings.min_peak_distance * k))


def _peaks_say_unstable(n_peaks: int, rule: str) -> bool:
    if rule == "paper":
        return n_peaks > 1                  # more than one peak; lag 0 is one
    return n_peaks - 1 >= 1                 # authors' code: minus one for the lag-0 peak


def signal_is_unstable(x: np.ndarray, settings: ClassifierSettings = ClassifierSettings()) -> bool:
    """True when the signal oscillates (the reference implementation, one signal, scipy's find_peaks)."""
    x = np.asarray(x, dtype=np.float64)
    if x.size < 3 or np.ptp(x) <= settings.constant_tol:
        return False
    acf = normalised_autocorrelation(x, settings.remove_mean)
    return _peaks_say_unstable(count_peaks(acf, settings.threshold, _min_lag(settings, x.size)),
                               settings.peak_rule)


def classify_leg(signals: np.ndarray, settings: ClassifierSettings = ClassifierSettings()) -> str:
    """``"unstable"`` if any column of ``signals`` (K, S) is unstable, else ``"stable"`` (reference)."""
    signals = np.asarray(signals, dtype=np.float64)
    if signals.ndim == 1:
        signals = signals[:, None]
    return "unstable" if any(signal_is_unstable(signals[:, j], settings) for j in range(signals.shape[1])) \
        else "stable"


def leg_classes(signals: np.ndarray, leg: np.ndarray, n_legs: int, n_completed: int,
                settings: ClassifierSettings = ClassifierSettings()) -> tuple[str, ...]:
    """Classes of the ``n_legs`` legs from per-sample signals (K, S) and leg indices (K,) (reference).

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
    return tuple("missing" if i >= n_completed else classify_leg(signals[rows(i)], settings)
                 for i in range(n_legs))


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


# ---- lanes: what a (batched) simulation logs -------------------------------------------------
@dataclass(frozen=True, eq=False)
class LaneRecord:
    """The part of one simulated run the classifier reads (one lane of a batch).

    leg : (K,) active leg index per sample (0..N-2; -1 once the last waypoint is active).
    signals : name -> (K,) samples of every signal the settings name (rad for the
        angles, unwrapped or not; m/s, rad/s); extra names are ignored.
    n_legs : N - 1.
    n_completed : legs whose end waypoint the guidance reached (its waypoint switches).
    position : (K, >= D) NED positions (m); needed by the ``"r-switch"`` split only.
    waypoints : (N, D) the plan followed (m); needed by the ``"r-switch"`` split only.
    """

    leg: np.ndarray
    signals: Mapping[str, np.ndarray]
    n_legs: int
    n_completed: int
    position: np.ndarray | None = None
    waypoints: np.ndarray | None = field(default=None)

    @classmethod
    def from_trajectory(cls, trajectory: Any, names: Sequence[str] = tuple(SIGNALS)) -> "LaneRecord":
        """The record of a full :class:`~pytest_wpgen.vessels.Trajectory` (views, no copies)."""
        signals = {}
        for name in names:
            if name not in SIGNALS:
                raise ValueError(f"unknown classification signal {name!r}; known: {', '.join(SIGNALS)}")
            attribute, column, _ = SIGNALS[name]
            signals[name] = np.asarray(getattr(trajectory, attribute))[:, column]
        n_legs = trajectory.waypoints.n - 1
        return cls(leg=np.asarray(trajectory.leg), signals=signals, n_legs=n_legs,
                   n_completed=min(len(trajectory.switch_times), n_legs),
                   position=np.asarray(trajectory.position), waypoints=np.asarray(trajectory.waypoints.array))


def _r_switch_bounds(position: np.ndarray, waypoints: np.ndarray, r_switch: float) -> list[tuple[int, int]]:
    """The authors' split: (start, stop) row ranges of the legs found, in order (see the module doc)."""
    dim = waypoints.shape[1]
    pos = np.asarray(position, dtype=np.float64)[:, :dim]
    k = pos.shape[0]
    bounds: list[tuple[int, int]] = []
    start = 0
    for j in range(1, waypoints.shape[0]):
        d2 = np.sum((pos[start:] - waypoints[j]) ** 2, axis=1)
        inside = np.flatnonzero(d2 < r_switch * r_switch)
        if inside.size:
            end = start + int(inside[0])
            bounds.append((start, end + 1))
            start = end + 1
        if len(bounds) < j - 1:                           # two waypoints in a row never approached
            break
    if start < k:
        if bounds:
            bounds[-1] = (bounds[-1][0], k)
        else:
            bounds.append((0, k))
    return bounds


def leg_segments(lane: LaneRecord, settings: ClassifierSettings = ClassifierSettings(),
                 r_switch: float | None = None) -> tuple[list[tuple[int, int]], int]:
    """``(segments, n_legs)``: the (start, stop) rows of each leg to classify, in leg order, under
    ``settings.leg_split``; legs after the segments are missing."""
    if settings.leg_split == "r-switch":
        if r_switch is None or not r_switch > 0:
            raise ValueError(f'the "r-switch" leg split needs the vessel\'s R_switch (m > 0); got {r_switch!r}')
        if lane.position is None or lane.waypoints is None:
            raise ValueError('the "r-switch" leg split needs the positions and the waypoints of the run')
        segments = _r_switch_bounds(lane.position, np.asarray(lane.waypoints, dtype=np.float64), float(r_switch))
        return segments[: lane.n_legs], lane.n_legs
    leg = np.asarray(lane.leg)
    if not 0 <= lane.n_completed <= lane.n_legs:
        raise ValueError(f"n_completed must be in 0..{lane.n_legs}; got {lane.n_completed}")
    if leg.size == 0 or lane.n_completed == 0:
        return [], lane.n_legs
    change = np.flatnonzero(leg[1:] != leg[:-1]) + 1
    starts = np.r_[0, change]
    stops = np.r_[change, leg.size]
    labels = leg[starts]
    segments: list[tuple[int, int]] = []
    for i in range(lane.n_completed):
        hit = np.flatnonzero(labels == i)
        if hit.size > 1:
            raise ValueError(f"leg {i} is not one contiguous run of samples; classify it with leg_classes")
        segments.append((int(starts[hit[0]]), int(stops[hit[0]])) if hit.size else (0, 0))
    return segments, lane.n_legs


def _unwrapped(x: np.ndarray, is_angle: bool) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    # a 2*pi wrap needs a range > pi: skip the unwrap pass otherwise
    return np.unwrap(x) if is_angle and x.size and np.ptp(x) > np.pi else x


def _length_groups(lengths: np.ndarray, spread: float = 1.1) -> list[np.ndarray]:
    """Indices grouped by similar length (longest / shortest <= spread), to share one FFT size."""
    order = np.argsort(lengths, kind="stable")
    groups, current, first = [], [], None
    for i in order:
        if current and lengths[i] > spread * first:
            groups.append(np.asarray(current))
            current = []
        if not current:
            first = lengths[i]
        current.append(i)
    if current:
        groups.append(np.asarray(current))
    return groups


@compiled
def _scan_rows(r, lengths, min_lags, threshold):  # pragma: no cover - compiled
    """Per row of one-sided autocorrelations ``r`` (m, >= K_i; lag 0 first, not normalised): 1 when a
    strict local maximum of ``r / r[0]`` above ``threshold`` lies at a lag in ``[min_lag, K_i - 2]``,
    0 when none does, -1 when undecided (a flat top above the threshold: scipy's plateau rule decides)."""
    m = r.shape[0]
    out = np.zeros(m, dtype=np.int8)
    for i in range(m):
        r0 = r[i, 0]
        flat = False
        found = False
        for k in range(max(1, min_lags[i]), lengths[i] - 1):
            a = r[i, k] / r0
            if a > threshold:
                before = r[i, k - 1] / r0
                after = r[i, k + 1] / r0
                if a > before and a > after:
                    found = True
                    break
                if a == before or a == after:
                    flat = True
        out[i] = 1 if found else (-1 if flat else 0)
    return out


def _batch_unstable(pieces: Sequence[np.ndarray], settings: ClassifierSettings) -> np.ndarray:
    """(M,) bool: which of the signal pieces (each (K_i,), K_i >= 3, not constant) oscillate.

    Pieces of similar length share one zero-padded real FFT of size
    ``next_fast_len(2 K_max - 1)`` (exact linear lags for every row).  A piece is
    unstable when its acf has a strict local maximum above the threshold at a
    lag ``>= min_peak_distance * K_i`` — what the reference's peak count says
    (the lag-0 peak is the highest and suppresses only nearer peaks; the
    highest farther peak survives the spacing rule).  Rows with a flat top
    above the threshold (scipy's plateau rule) are left to the reference.
    """
    out = np.zeros(len(pieces), dtype=bool)
    lengths = np.array([p.size for p in pieces], dtype=np.int64)
    for group in _length_groups(lengths):
        ks = lengths[group]
        kmax = int(ks.max())
        n = fft.next_fast_len(2 * kmax - 1, real=True)
        block = np.zeros((group.size, kmax))
        for row, i in enumerate(group):
            x = pieces[i]
            block[row, : x.size] = x - x.mean() if settings.remove_mean else x
        spectrum = fft.rfft(block, n, axis=1)
        r = fft.irfft(spectrum.real ** 2 + spectrum.imag ** 2, n, axis=1)
        min_lags = np.maximum(1, (settings.min_peak_distance * ks).astype(np.int64))
        verdict = _scan_rows(r, ks, min_lags, float(settings.threshold))   # > threshold, as find_peaks' height
        out[group] = verdict == 1
        for row in np.flatnonzero(verdict < 0):
            out[group[row]] = signal_is_unstable(pieces[group[row]], settings)
    return out


def classify_lanes(lanes: Sequence[LaneRecord], settings: ClassifierSettings = ClassifierSettings(),
                   r_switch: float | None = None) -> list[tuple[str, ...]]:
    """The leg classes of every lane of a batch (a tuple of N - 1 classes per lane).

    Only the legs the split says were completed and the signals the settings
    name are read; signals are tried in order and a leg found unstable is not
    looked at again.  ``r_switch`` (m) is needed by the ``"r-switch"`` split.
    Same classes as the reference :func:`leg_classes` (tested).
    """
    classes: list[list[str]] = []
    spans: list[list[tuple[int, int]]] = []
    for lane_index, lane in enumerate(lanes):
        segments, n_legs = leg_segments(lane, settings, r_switch)
        classes.append(["stable"] * len(segments) + ["missing"] * (n_legs - len(segments)))
        spans.append(segments)
    unstable = [np.zeros(len(s), dtype=bool) for s in spans]
    for name in settings.signals:
        if name not in SIGNALS:
            raise ValueError(f"unknown classification signal {name!r}; known: {', '.join(SIGNALS)}")
        is_angle = SIGNALS[name][2]
        pieces, owners = [], []
        for lane_index, lane in enumerate(lanes):
            todo = [j for j in range(len(spans[lane_index])) if not unstable[lane_index][j]]
            if not todo:
                continue
            try:
                x = lane.signals[name]
            except KeyError:
                raise ValueError(f"the lane record has no {name!r} signal (has {', '.join(lane.signals)})") from None
            x = _unwrapped(x, is_angle)
            for j in todo:
                a, b = spans[lane_index][j]
                piece = x[a:b]
                if piece.size < 3 or np.ptp(piece) <= settings.constant_tol:
                    continue
                pieces.append(piece)
                owners.append((lane_index, j))
        if pieces:
            for (lane_index, j), hit in zip(owners, _batch_unstable(pieces, settings)):
                if hit:
                    unstable[lane_index][j] = True
    for lane_index, flags in enumerate(unstable):
        for j in np.flatnonzero(flags):
            classes[lane_index][j] = "unstable"
    return [tuple(c) for c in classes]


def trajectory_signals(trajectory: Any, names: Sequence[str]) -> np.ndarray:
    """The named signals of a :class:`~pytest_wpgen.vessels.Trajectory` as a (K, S) array.

    Angles are unwrapped along the whole run.
    """
    columns = []
    for name in names:
        if name not in SIGNALS:
            raise ValueError(f"unknown classification signal {name!r}; known: {', '.join(SIGNALS)}")
        attribute, column, is_angle = SIGNALS[name]
        columns.append(_unwrapped(getattr(trajectory, attribute)[:, column], is_angle))
    return np.stack(columns, axis=1) if columns else np.empty((0, 0))


def classify_trajectory(trajectory: Any, settings: ClassifierSettings = ClassifierSettings(),
                        r_switch: float | None = None) -> tuple[str, ...]:
    """Leg classes of a simulated run (one per leg of its plan).

    Under the ``"guidance"`` split the completed legs are those the guidance
    switched past; the ``"r-switch"`` split needs the vessel's ``r_switch`` (m).
    """
    return classify_lanes([LaneRecord.from_trajectory(trajectory, settings.signals)], settings, r_switch)[0]


def path_type(classes: Sequence[str]) -> tuple[str, ...]:
    """The path type: the tuple of leg classes (validated)."""
    classes = tuple(classes)
    bad = [c for c in classes if c not in LEG_CLASSES]
    if bad:
        raise ValueError(f"unknown leg class(es) {bad}; known: {', '.join(LEG_CLASSES)}")
    return classes


def missed_waypoint(leg_classes: Sequence[str]) -> int | None:
    """The number of the first waypoint the vessel never reached (the end of the first
    ``"missing"`` leg), or None when it reached them all."""
    for i, cls in enumerate(leg_classes):
        if cls == "missing":
            return i + 2
    return None
