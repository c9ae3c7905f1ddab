"""The evaluation's plots speak the plugin's colours."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

from pytest_wpgen.evidence.colours import LEG_CLASS_COLOURS, hex_colour  # noqa: E402
from wpgen_experiments.plots import CLASS_COLOURS  # noqa: E402


def test_the_evaluation_plots_and_the_recordings_share_the_class_colours():
    assert CLASS_COLOURS == {k: hex_colour(v) for k, v in LEG_CLASS_COLOURS.items()}
    assert len(set(CLASS_COLOURS.values())) == 3
