"""Fixtures a navigation team would write for its own monitors."""

import pytest

from monitors import YawOscillationMonitor


@pytest.fixture
def yaw_monitor():
    return YawOscillationMonitor()
