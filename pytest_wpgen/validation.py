"""The one integer check of every entry point (options, CLI arguments, marker, run_search), and the
one check of a name read from a file before it becomes part of a path.

Imports nothing heavy: the pytest plugin uses it while parsing options.
"""

from __future__ import annotations

from numbers import Integral
from typing import Any

__all__ = ["integer", "file_name_part"]


def integer(name: str, value: Any, minimum: int | None = None, *, text: bool = False) -> int:
    """``value`` as an ``int`` of at least ``minimum``; ``ValueError`` naming ``name`` otherwise.

    ``text=True`` also accepts the decimal text of an integer (a command-line or ini
    value).  Booleans and floats are never integers here (``budget=10.5`` is an error,
    not 10).
    """
    if text and isinstance(value, str):
        try:
            number = int(value.strip())
        except ValueError:
            raise ValueError(f"{name} must be an integer; got {value!r}") from None
    elif isinstance(value, Integral) and not isinstance(value, bool):
        number = int(value)
    else:
        raise ValueError(f"{name} must be an integer; got {value!r}")
    if minimum is not None and number < minimum:
        raise ValueError(f"{name} must be >= {minimum}; got {number}")
    return number


def file_name_part(name: str, value: Any) -> str:
    """``value`` if it may be part of a file name (letters, digits, ``.``, ``_``, ``-``; not
    starting with ``.``); ``ValueError`` naming ``name`` otherwise.

    Names read from result, manifest, example or statistics files (a vessel, a strategy)
    become file names of reports: ``"x/../../elsewhere/PWNED"`` must never leave its folder.
    """
    text = value if isinstance(value, str) else None
    if not text or text.startswith(".") or len(text) > 100 or not all(ch.isalnum() or ch in "._-" for ch in text):
        raise ValueError(f"{name} {value!r} is not a plain name (letters, digits, '.', '_', '-')")
    return text
