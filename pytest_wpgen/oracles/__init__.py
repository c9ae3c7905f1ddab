"""Oracles over simulated runs: sub-path classification (:mod:`.classify`)."""
