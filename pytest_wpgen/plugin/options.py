"""The plugin's options, written once: each :class:`Settings` field carries its option.

A field of :class:`Settings` with an :func:`option` default *is* the option: its
command-line flag, ini name, help text, metavar and parser.  The plugin registers
every such field with pytest (``--wpgen-budget`` and ini ``wpgen_budget``) and
builds a ``Settings`` from them; adding an option is adding one field here.

Parsing is pytest-free: :func:`parse_settings` reads raw values through a
``lookup(flag) -> (value, given on the command line)`` function and raises
``ValueError`` with a one-line message naming the option (the plugin turns it into
a ``pytest.UsageError``).  Nothing heavy is imported here.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..engine import approaches
from ..engine.approaches import check_budget
from ..validation import integer
from ..engine.workers import AUTO, parse_workers

__all__ = ["Option", "Settings", "option", "options", "flag", "parse_settings", "EffectiveSearch", "effective_search",
           "DEFAULT_BUDGET", "DEFAULT_SEED", "DEFAULT_STRATEGY", "DEFAULT_POP_SIZE", "DEFAULT_SHRINK_BUDGET",
           "RECORD_CHOICES", "EMPTY_CHOICES"]

DEFAULT_BUDGET = 200
DEFAULT_SEED = 0
DEFAULT_STRATEGY = approaches.DEFAULT
DEFAULT_POP_SIZE = approaches.POP_SIZE
DEFAULT_SHRINK_BUDGET = 30
#: ``--wpgen-record``: the closest failing case and its minimal failing change (default), every
#: failing case, every checked case, or nothing.
RECORD_CHOICES = ("closest", "failures", "all", "none")
#: ``--wpgen-empty``: what a marked test that checked no case is (pytest's ``empty_parameter_set_mark``
#: in spirit): it fails (default) or is skipped, never passed.
EMPTY_CHOICES = ("fail", "skip")

#: ``parse(flag, raw value, rootdir) -> value``; raw is None when the option was not given.
Parser = Callable[[str, Any, Path], Any]


@dataclass(frozen=True)
class Option:
    """A command-line option and ini setting of the plugin.

    flag : ``"--wpgen-budget"``; the ini name is the flag without dashes (``wpgen_budget``).
    help : one line for ``pytest --help``.
    metavar : what the value looks like (``"N"``); None for a flag (a boolean).
    parse : raw text (or None) to the value (raises ``ValueError`` naming the flag).
    """

    flag: str
    help: str
    metavar: str | None
    parse: Parser

    @property
    def ini(self) -> str:
        return self.flag.lstrip("-").replace("-", "_")

    @property
    def is_flag(self) -> bool:
        return self.metavar is None


def option(flag: str, help: str, metavar: str | None, parse: Parser | None = None) -> Any:
    """A :class:`Settings` field that is the option ``flag`` (``metavar=None``: a boolean flag)."""
    parse = parse or (lambda flag_, value, rootdir: bool(value))
    return field(metadata={"option": Option(flag, help, metavar, parse)})


def options() -> tuple[Option, ...]:
    """Every option, in the order of :class:`Settings`."""
    return tuple(f.metadata["option"] for f in dataclasses.fields(Settings) if "option" in f.metadata)


# ---- the parsers, each small ----------------------------------------------------------
def _int_at_least(minimum: int) -> Parser:
    def parse(flag: str, value: Any, rootdir: Path) -> int | None:
        if value in (None, ""):
            return None
        return integer(flag, value, minimum, text=True)
    return parse


def _choice(choices: Callable[[], tuple[str, ...]], default: str | None = None) -> Parser:
    def parse(flag: str, value: Any, rootdir: Path) -> str | None:
        if value in (None, ""):
            return default
        if value not in choices():
            raise ValueError(f"{flag} must be one of {', '.join(choices())}; got {value!r}")
        return str(value)
    return parse


def _workers(flag: str, value: Any, rootdir: Path) -> int | str:
    """``"auto"`` (the cores this session may use) when not given."""
    if value in (None, ""):
        return AUTO
    return parse_workers(value, name=flag)


def _folder(default: str, none_disables: bool = False) -> Parser:
    """A folder relative to the rootdir.  Whether it is writable is checked when a marked test
    first writes there (:func:`pytest_wpgen.plugin.hooks.run_marked_test`), never at configuration:
    a session without marked tests must run in a read-only project."""
    def parse(flag: str, value: Any, rootdir: Path) -> Path | None:
        if none_disables and value == "none":
            return None
        path = Path(value or default)
        return path if path.is_absolute() else rootdir / path
    return parse


def _seconds(flag: str, value: Any, rootdir: Path) -> float | None:
    if value in (None, ""):
        return None
    try:
        seconds = float(value)
    except ValueError:
        raise ValueError(f"{flag} must be a number of seconds; got {value!r}") from None
    if not math.isfinite(seconds) or seconds <= 0:
        raise ValueError(f"{flag} must be a positive number of seconds; got {value!r}")
    from ..engine.timelimit import supported

    if not supported():
        raise ValueError(f"{flag} needs SIGALRM (a Unix main thread), which this platform does not have")
    return seconds


def _name(flag: str, value: Any, rootdir: Path) -> str | None:
    if not value:
        return None
    if not all(ch.isalnum() or ch in "._-" for ch in value):
        raise ValueError(f"{flag}: the name {value!r} may only contain letters, digits, '.', '_' and '-'")
    return str(value)


def _gates(flag: str, value: Any, rootdir: Path) -> tuple:
    if not value:
        return ()
    from ..testing.gating import parse_fail_criteria

    try:
        return parse_fail_criteria(value)
    except ValueError as exc:
        raise ValueError(f"{flag}: {exc}") from None


# ---- the table ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Settings:
    """The plugin's options after parsing (None: not given on the command line or in the ini file).

    ``from_cli`` names the fields given on the command line (they override the marker).
    """

    budget: int | None = option(
        "--wpgen-budget", f"evaluations per search (overrides the marker's budget); default {DEFAULT_BUDGET}",
        "N", _int_at_least(1))
    seed: int | None = option(
        "--wpgen-seed", f"base seed of every search (overrides the marker's seed); default {DEFAULT_SEED}",
        "N", _int_at_least(0))
    strategy: str | None = option(
        "--wpgen-strategy", f"search strategy ({', '.join(approaches.names())}; overrides the marker)",
        "NAME", _choice(approaches.names))
    workers: int | str = option(
        "--wpgen-workers", "simulation processes of the session's searches: 'auto' (default: the cores // "
        "xdist workers), an integer (1: serial, in this process), or a Dask scheduler address "
        "(tcp://host:8786) that runs every search of the session",
        "N|auto|ADDRESS", _workers)
    record: str = option(
        "--wpgen-record", "write Rerun .rrd recordings of the 'closest' failing case and its shrunk version "
        "(default; the previous run's recordings of the test are replaced), all 'failures', 'all' checked cases, "
        "or 'none'", "WHICH", _choice(lambda: RECORD_CHOICES, "closest"))
    record_dir: Path = option(
        "--wpgen-record-dir", "folder for recordings (default .wpgen/recordings)",
        "DIR", _folder(".wpgen/recordings"))
    db_dir: Path | None = option(
        "--wpgen-db", "folder of the failing-example database (default .wpgen/examples); 'none' disables it",
        "DIR|none", _folder(".wpgen/examples", none_disables=True))
    show_statistics: bool = option(
        "--wpgen-show-statistics", "show per-test search statistics in the terminal summary", None)
    save: str | None = option(
        "--wpgen-save", "save per-test search statistics as .wpgen/stats/NAME.json", "NAME", _name)
    compare: str | None = option(
        "--wpgen-compare", "compare per-test search statistics with the saved NAME", "NAME", _name)
    compare_fail: tuple = option(
        "--wpgen-compare-fail", "fail the session when navigation got worse, e.g. hv:5%,failures:0",
        "GATES", _gates)
    no_shrink: bool = option(
        "--wpgen-no-shrink", "do not shrink the closest failing case toward the plan", None)
    no_progress: bool = option(
        "--wpgen-no-progress", "no progress lines (search, checking, shrinking, recording) while a marked test runs",
        None)
    shrink_budget: int = option(
        "--wpgen-shrink-budget", f"simulations spent shrinking a failing case (default {DEFAULT_SHRINK_BUDGET})",
        "N", _int_at_least(0))
    case_timeout: float | None = option(
        "--wpgen-case-timeout", "fail a case whose simulation or oracle runs longer than S seconds, each "
        "(in worker processes too; default: no limit)",
        "S", _seconds)
    empty: str = option(
        "--wpgen-empty", "a marked test whose search gave no case to check: 'fail' (default) or 'skip'; never a pass",
        "fail|skip", _choice(lambda: EMPTY_CHOICES, "fail"))
    profile: str = option(
        "--wpgen-profile", "the reading of the method: 'paper' (default), 'authors-code' or 'authors-objectives' "
        "(pytest_wpgen.profiles)",
        # profiles.DEFAULT, written out: this module is read at every session's start and stays light
        # (pytest_wpgen.profiles imports the classifier); tests/test_profiles.py holds the two equal
        "NAME", _choice(lambda: _profiles().names(), "paper"))
    rootdir: Path = Path(".")
    from_cli: frozenset = frozenset()

    @property
    def shrinking_budget(self) -> int:
        """Simulations spent shrinking (0 with ``--wpgen-no-shrink``)."""
        if self.no_shrink:
            return 0
        return DEFAULT_SHRINK_BUDGET if self.shrink_budget is None else self.shrink_budget


def _profiles():
    from .. import profiles

    return profiles


def flag(name: str) -> str:
    """The command-line flag of the Settings field ``name`` (``"budget"`` -> ``"--wpgen-budget"``)."""
    return next(f.metadata["option"].flag for f in dataclasses.fields(Settings) if f.name == name)


def parse_settings(lookup: Callable[[str], tuple[Any, bool]], rootdir: str | os.PathLike) -> Settings:
    """Settings from ``lookup(flag) -> (raw value or None, given on the command line)``.

    Raises ``ValueError`` with a one-line message naming the option.
    """
    rootdir = Path(rootdir)
    values: dict[str, Any] = {}
    from_cli = set()
    for f in dataclasses.fields(Settings):
        if "option" not in f.metadata:
            continue
        opt: Option = f.metadata["option"]
        raw, given_on_cli = lookup(opt.flag)
        try:
            values[f.name] = opt.parse(opt.flag, raw, rootdir)
        except ValueError as exc:
            if given_on_cli:
                raise
            raise ValueError(str(exc).replace(opt.flag, f"ini setting {opt.ini}", 1)) from None
        if given_on_cli:
            from_cli.add(f.name)
    settings = Settings(**values, rootdir=rootdir, from_cli=frozenset(from_cli))
    if settings.compare_fail and not settings.compare:
        raise ValueError(f"{flag('compare_fail')} needs {flag('compare')}=NAME "
                         f"(the saved statistics to compare with)")
    return settings


# ---- a marked test's search -------------------------------------------------------------
@dataclass(frozen=True)
class EffectiveSearch:
    """A marked test's search after options, marker, ini and defaults are combined."""

    vessel: str
    strategy: str
    budget: int
    pop_size: int
    seed: int

    def describe(self) -> str:
        return f"vessel {self.vessel}, strategy {self.strategy}, budget {self.budget}, seed {self.seed}"


def effective_search(spec: Any, settings: Settings) -> EffectiveSearch:
    """Command-line options override the marker (a ``SearchSpec``), which overrides ini settings and defaults.

    Raises ``ValueError`` when the budget is smaller than the population size.
    """

    def pick(name: str, marker_value: Any, default: Any) -> Any:
        value = getattr(settings, name)
        if name in settings.from_cli and value is not None:
            return value
        if marker_value is not None:
            return marker_value
        return value if value is not None else default

    budget = pick("budget", spec.budget, DEFAULT_BUDGET)
    pop_size = spec.pop_size or DEFAULT_POP_SIZE
    check_budget(budget, pop_size)
    return EffectiveSearch(
        vessel=spec.vessel_name,
        strategy=pick("strategy", spec.strategy, DEFAULT_STRATEGY),
        budget=budget,
        pop_size=pop_size,
        seed=pick("seed", spec.seed, DEFAULT_SEED),
    )
