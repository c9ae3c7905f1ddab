"""Analysis of search results: hypervolume, statistics, RQ tables, plots, and evaluation campaigns.

Modules, one job each:

* :mod:`.hypervolume` — exact 2-D hypervolume; the CI-gating and the campaign normalisations;
* :mod:`.statistics` — Mann–Whitney U, Vargha–Delaney Â12, the paper's magnitude classes;
* :mod:`.pathtypes` — RQ3 sub-path shares and unique path types;
* :mod:`.campaign` — campaign spec (profiles, result form), tasks and seeds, the resumable runner, backends;
* :mod:`.compact` — the compact result form: both fronts, their classes under every profile, convergence;
* :mod:`.results` — reading a campaign folder (compact or full files), with what was skipped and why;
* :mod:`.rq` — the RQ1–RQ3 numbers per vessel, for one front and one classifier;
* :mod:`.paper`, :mod:`.sidebyside` — the paper's figures, and ours next to them with reasons;
* :mod:`.tables`, :mod:`.plots`, :mod:`.report` — Markdown/CSV tables, PNG plots, ``wpgen report``;
* :mod:`.commands` — the ``experiment`` and ``report`` subcommands (``python -m wpgen_experiments``).

Only the light names are imported here; the rest load on first use.
"""

from pytest_wpgen.engine.hypervolume import CampaignNormalisation, campaign_normalisation, hypervolume_2d, normalised_objectives
from .statistics import compare, magnitude, mann_whitney_u, vargha_delaney_a12

__all__ = [
    "hypervolume_2d", "normalised_objectives", "CampaignNormalisation", "campaign_normalisation",
    "compare", "magnitude", "mann_whitney_u", "vargha_delaney_a12",
]
