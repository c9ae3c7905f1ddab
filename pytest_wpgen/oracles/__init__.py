"""Oracles over simulated runs: ready-made checks (:mod:`.builtin`) and the sub-path classifier they use.

The classifier lives in the engine (:mod:`pytest_wpgen.engine.classify`, it scores every case
of a search); the names a person composes an oracle from are re-exported here.
"""

from ..engine.classify import (LEG_CLASSES, ClassifierSettings, classify_leg, classify_trajectory, leg_classes,
                               signal_is_unstable, trajectory_signals)
from .approach import Approach, closest_approach
from .builtin import (OracleFailure, Verdict, adaptation_fired_within, adaptation_legitimate, all_of,
                      attitude_within, bounded_cross_track, no_adaptation, no_sustained_oscillation,
                      reached_all_waypoints)
from .violation import SIGNALS, Violation, fail_at

__all__ = ["Verdict", "OracleFailure", "Violation", "fail_at", "SIGNALS", "Approach", "closest_approach", "all_of", "reached_all_waypoints", "bounded_cross_track",
           "attitude_within", "no_sustained_oscillation", "adaptation_fired_within", "adaptation_legitimate",
           "no_adaptation",
           "LEG_CLASSES", "ClassifierSettings", "classify_trajectory", "classify_leg", "leg_classes",
           "trajectory_signals", "signal_is_unstable"]
