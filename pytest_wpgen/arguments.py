"""argparse pieces shared by ``wpgen`` and the commands other packages add to it (``wpgen-experiments``).

Each argument type turns a bad value into :class:`argparse.ArgumentTypeError`, which
:class:`Parser` reports as one line (``wpgen search: error: argument --budget: ...``) with exit
status 2; the values are read by the same functions as the Python API reads them
(:func:`~pytest_wpgen.validation.integer`, :func:`~pytest_wpgen.engine.workers.parse_workers`).
Imports nothing heavy.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence

from .engine.workers import parse_workers
from .validation import integer

__all__ = ["Parser", "integer_at_least", "name_list", "workers"]


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (no usage dump); exits with status 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def integer_at_least(name: str, minimum: int) -> Callable[[str], int]:
    """The argument type of an integer ``name`` >= ``minimum``."""
    def parse(text: str) -> int:
        try:
            return integer(name, text, minimum, text=True)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    parse.__name__ = name
    return parse


def name_list(kind: str, known_names: Callable[[], Sequence[str]]) -> Callable[[str], tuple[str, ...]]:
    """The argument type of a comma-separated list of distinct names among ``known_names()``."""
    def parse(text: str) -> tuple[str, ...]:
        names = tuple(n.strip() for n in text.split(",") if n.strip())
        known = tuple(known_names())
        if not names:
            raise argparse.ArgumentTypeError(f"no {kind} given; known: {','.join(known)}")
        bad = [n for n in names if n not in known]
        if bad:
            raise argparse.ArgumentTypeError(f"unknown {kind} {','.join(bad)}; known: {','.join(known)}")
        if len(set(names)) != len(names):
            raise argparse.ArgumentTypeError(f"a {kind} is listed twice in {text!r}")
        return names
    parse.__name__ = kind
    return parse


def workers(text: str) -> int | str:
    """``--workers``: a number of processes, ``auto`` (one per core this process may use) or a Dask
    scheduler address -- the one reading of :func:`~pytest_wpgen.engine.workers.parse_workers`."""
    try:
        return parse_workers(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
