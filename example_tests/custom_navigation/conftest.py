"""A team's own navigation parameters: here, a re-tuned Mariner course autopilot."""

import pytest

from pytest_wpgen.vessels.mariner import MarinerNavigation


@pytest.fixture
def wpgen_navigation():
    # longer look-ahead and a faster course loop than MSS's defaults
    return MarinerNavigation(delta_h=800.0, wn=0.07)
