"""Settings shared by the project's two test folders (``tests/`` and ``experiments/tests/``)."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

# Compiled kernels pay their (cached) compile cost on first call: no per-example
# deadline.  On CI (CI set) the examples are also derandomized, kept out of the example
# database and printed as reproduction blobs -- what Hypothesis' own "ci" profile does, written
# out here because that profile only exists from Hypothesis 6.131 on and we support 6.100.2.
settings.register_profile("wpgen", deadline=None)
settings.register_profile(
    "wpgen-ci",
    deadline=None,
    derandomize=True,
    database=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("wpgen-ci" if os.environ.get("CI") else "wpgen")

# pytest's own tester, for the plugin's end-to-end tests (declared in the top-level conftest, as
# pytest requires)
pytest_plugins = ["pytester"]
