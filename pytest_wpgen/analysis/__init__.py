"""Analysis of search results: hypervolume, statistics, RQ tables, plots, and evaluation campaigns.

Modules, one job each:

* :mod:`.hypervolume` — exact 2-D hypervolume; the CI-gating and the campaign normalisations;
* :mod:`.statistics` — Mann–Whitney U, Vargha–Delaney Â12, the paper's magnitude classes;
* :mod:`.pathtypes` — RQ3 sub-path shares and unique path types;
* :mod:`.campaign` — campaign spec, tasks and seeds, the resumable runner, process and Dask backends;
* :mod:`.results` — reading a campaign folder, with what was skipped and why;
* :mod:`.rq` — the RQ1–RQ3 numbers per vessel;
* :mod:`.tables`, :mod:`.plots`, :mod:`.report` — Markdown/CSV tables, PNG plots, ``wpgen report``;
* :mod:`.commands` — the ``experiment`` and ``report`` subcommands (``python -m pytest_wpgen.analysis``).

Only the light names are imported here; the rest load on first use.
"""

from .hypervolume import CampaignNormalisation, campaign_normalisation, hypervolume_2d, normalised_objectives
from .statistics import compare, magnitude, mann_whitney_u, vargha_delaney_a12

__all__ = [
    "hypervolume_2d", "normalised_objectives", "CampaignNormalisation", "campaign_normalisation",
    "compare", "magnitude", "mann_whitney_u", "vargha_delaney_a12",
]
