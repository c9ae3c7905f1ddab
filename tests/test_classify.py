"""Sub-path classification on synthetic signals (paper, "Classification of sub-paths and paths").

Specification: an angle oscillating along a leg (a sine) makes the leg
unstable; a smooth ramp or a constant (including the all-zero roll and pitch of
a ship) is stable; a leg whose end waypoint was never reached is missing.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import correlate

from pytest_wpgen.engine.classify import (
    ClassifierSettings,
    classify_leg,
    count_peaks,
    leg_classes,
    normalised_autocorrelation,
    path_type,
    signal_is_unstable,
)

T = np.linspace(0.0, 100.0, 2001)


def sine(periods: float = 5.0, amplitude: float = 0.2, offset: float = 0.0) -> np.ndarray:
    return offset + amplitude * np.sin(2 * np.pi * periods * T / T[-1])


# ---- the autocorrelation ---------------------------------------------------------------------
def test_autocorrelation_without_mean_removal_is_matlab_xcorr_coeff():
    x = np.random.default_rng(0).normal(size=257) + 0.3
    expected = correlate(x, x, mode="full") / np.dot(x, x)
    np.testing.assert_allclose(normalised_autocorrelation(x, remove_mean=False), expected, atol=1e-12)
    assert normalised_autocorrelation(x, remove_mean=False)[256] == pytest.approx(1.0)


def test_autocorrelation_removes_the_mean_by_default_an_autocovariance():
    x = np.random.default_rng(0).normal(size=257) + 0.3
    c = x - x.mean()
    np.testing.assert_allclose(normalised_autocorrelation(x), correlate(c, c, mode="full") / np.dot(c, c),
                               atol=1e-12)


def test_autocorrelation_of_an_all_zero_signal_is_undefined():
    with pytest.raises(ValueError, match="all-zero"):
        normalised_autocorrelation(np.zeros(10))


def test_peaks_are_counted_above_the_threshold_only():
    acf = normalised_autocorrelation(sine())
    assert count_peaks(acf, 0.1) > 1
    assert count_peaks(acf, 0.99) == 1              # only lag 0


# ---- one signal -----------------------------------------------------------------------------
def test_a_sine_is_unstable():
    assert signal_is_unstable(sine())


def test_a_sine_around_a_small_offset_is_unstable_too():
    assert signal_is_unstable(sine(amplitude=0.2, offset=0.1))


def test_a_smooth_ramp_is_stable():
    assert not signal_is_unstable(np.linspace(0.0, 1.0, 2001))        # a turn
    assert not signal_is_unstable(np.linspace(-0.5, 0.5, 2001))       # through zero heading


def test_an_exponential_settling_is_stable():
    assert not signal_is_unstable(1.0 - np.exp(-T / 10.0))


def test_a_constant_is_stable():
    assert not signal_is_unstable(np.full(2001, 0.7))


def test_an_all_zero_signal_is_stable_not_an_error():
    # a ship's roll and pitch: no oscillation
    assert not signal_is_unstable(np.zeros(2001))


def test_too_short_a_leg_is_stable():
    assert not signal_is_unstable(np.array([0.0, 1.0]))


def test_a_quickly_damped_wobble_is_unstable_only_under_the_authors_lower_threshold():
    # exp(-t/6.25) sin(2 pi t / 20): the second autocorrelation peak is exp(-20/6.25) = 0.04
    wobble = np.exp(-T / 6.25) * np.sin(2 * np.pi * T / 20.0)
    assert not signal_is_unstable(wobble, ClassifierSettings())                 # paper: 0.1
    assert signal_is_unstable(wobble, ClassifierSettings(threshold=0.01))      # authors' code


def test_an_oscillation_around_a_non_zero_mean_is_unstable():
    # issue 13, item 1: 1.0 + 0.05 sin(2 pi t / 40) over 8000 samples read "stable" (1 peak) while the
    # same oscillation around 0 read "unstable": yaw oscillates around the leg's course.  t in s at the
    # Mariner's sample time h = 0.1 s: 20 periods of 400 samples
    t = 0.1 * np.arange(8000)
    around_one = 1.0 + 0.05 * np.sin(2 * np.pi * t / 40)
    around_zero = 0.05 * np.sin(2 * np.pi * t / 40)
    assert signal_is_unstable(around_one)
    assert signal_is_unstable(around_zero)
    assert classify_leg(around_one) == classify_leg(around_zero) == "unstable"
    assert count_peaks(normalised_autocorrelation(around_one), 0.1, 80) > 1


def test_the_authors_raw_autocorrelation_hides_that_oscillation_as_they_wrote_it():
    t = 0.1 * np.arange(8000)
    around_one = 1.0 + 0.05 * np.sin(2 * np.pi * t / 40)
    raw = ClassifierSettings(remove_mean=False)
    assert not signal_is_unstable(around_one, raw)
    assert count_peaks(normalised_autocorrelation(around_one, remove_mean=False), 0.1, 80) == 1


# ---- legs and paths -----------------------------------------------------------------------------
def test_a_leg_with_any_unstable_signal_is_unstable():
    calm = np.zeros(2001)
    assert classify_leg(np.stack([calm, calm, sine()], axis=1)) == "unstable"
    assert classify_leg(np.stack([calm, calm, np.linspace(0, 1, 2001)], axis=1)) == "stable"


def test_legs_are_classified_from_their_own_samples_and_unreached_legs_are_missing():
    n = 2001
    signals = np.concatenate([np.linspace(0, 1, n), sine(), np.full(n, 1.0)])[:, None]
    leg = np.repeat([0, 1, 2], n)
    # four legs; the vessel completed two, was on the third when the run ended, never began the fourth
    assert leg_classes(signals, leg, n_legs=4, n_completed=2) == ("stable", "unstable", "missing", "missing")
    assert leg_classes(signals, leg, n_legs=4, n_completed=0) == ("missing",) * 4


def test_samples_after_the_last_waypoint_are_ignored():
    n = 2001
    signals = np.concatenate([np.linspace(0, 1, n), sine()])[:, None]
    leg = np.repeat([0, -1], n)                     # -1: the last waypoint is active
    assert leg_classes(signals, leg, n_legs=1, n_completed=1) == ("stable",)


def test_path_type_is_the_tuple_of_leg_classes():
    assert path_type(["stable", "unstable", "missing"]) == ("stable", "unstable", "missing")
    with pytest.raises(ValueError, match="unknown leg class"):
        path_type(["wobbly"])


# ---- settings -------------------------------------------------------------------------------------
def test_defaults_follow_the_paper():
    s = ClassifierSettings()
    assert s.threshold == 0.1 and s.signals == ("roll", "pitch", "yaw")
    assert s.remove_mean and s.peak_rule == "paper" and s.leg_split == "guidance"


def test_settings_saved_before_mean_removal_was_a_choice_read_as_raw():
    old = {"threshold": 0.1, "signals": ["roll", "pitch", "yaw"], "min_peak_distance": 0.01, "constant_tol": 1e-12}
    assert ClassifierSettings.from_dict(old).remove_mean is False


def test_settings_round_trip_through_a_dict():
    s = ClassifierSettings(threshold=0.05, signals=("yaw", "r"), remove_mean=True)
    assert ClassifierSettings.from_dict(s.to_dict()) == s


@pytest.mark.parametrize("bad", [{"threshold": 0.0}, {"threshold": 1.5}, {"signals": ("heading",)}, {"signals": ()},
                                 {"peak_rule": "matlab"}, {"leg_split": "halfway"}, {"remove_mean": "yes"}])
def test_bad_settings_are_refused(bad):
    with pytest.raises(ValueError):
        ClassifierSettings(**bad)
