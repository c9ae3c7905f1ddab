"""Test configuration shared by the project's own tests."""

from __future__ import annotations

import os

from hypothesis import settings

# Compiled kernels pay their (cached) compile cost on first call: no per-example
# deadline.  On CI (CI=true) start from Hypothesis's own "ci" profile.
settings.register_profile(
    "wpgen",
    parent=settings.get_profile("ci") if os.environ.get("CI") else settings.get_profile("default"),
    deadline=None,
)
settings.load_profile("wpgen")

pytest_plugins = ["pytester"]
