"""Oracles over simulated runs: sub-path classification (:mod:`.classify`) and ready-made checks (:mod:`.builtin`)."""

from .builtin import (OracleFailure, Verdict, adaptation_fired_within, adaptation_legitimate, all_of,
                      attitude_within, bounded_cross_track, no_adaptation, no_sustained_oscillation,
                      reached_all_waypoints)

__all__ = ["Verdict", "OracleFailure", "all_of", "reached_all_waypoints", "bounded_cross_track",
           "attitude_within", "no_sustained_oscillation", "adaptation_fired_within", "adaptation_legitimate",
           "no_adaptation"]
