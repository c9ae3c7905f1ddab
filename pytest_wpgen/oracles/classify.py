"""Deprecated alias of :mod:`pytest_wpgen.engine.classify` (moved in 0.2; removed in 0.3).

Import the classifier from :mod:`pytest_wpgen.oracles` (``from pytest_wpgen.oracles import
classify_trajectory``) or from :mod:`pytest_wpgen.engine.classify`.
"""

from __future__ import annotations

import warnings
from typing import Any

from ..engine import classify as _classify


def __getattr__(name: str) -> Any:
    value = getattr(_classify, name)       # AttributeError names the module and the attribute
    warnings.warn(f"pytest_wpgen.oracles.classify is deprecated: import {name} from pytest_wpgen.oracles "
                  f"or pytest_wpgen.engine.classify", DeprecationWarning, stacklevel=2)
    return value


def __dir__() -> list[str]:
    return list(_classify.__all__)
