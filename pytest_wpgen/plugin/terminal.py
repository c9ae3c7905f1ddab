"""What a marked test shows in pytest's terminal: its failure report and its progress.

* :func:`failure_representation`: wpgen's report first (counts, the minimal failing change,
  recordings, how to replay), then the oracle's traceback, with pytest's introspection lines
  that print numpy arrays of a trajectory left out.
* :class:`ProgressWriter`: the phases of a marked test (:mod:`pytest_wpgen.testing.progress`) on the
  terminal - one line redrawn on a terminal, plain periodic lines in a pipe (CI logs) - and,
  in an xdist worker, sent to the controller, which prints them prefixed with the worker.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import pytest
from _pytest._code.code import ExceptionChainRepr, ReprEntry, ReprEntryNative, ReprTraceback

from ..testing.progress import Throttle, TestProgress

__all__ = ["failure_representation", "crash_message", "MESSAGE_BUDGET", "ProgressWriter", "PROGRESS_WHEN", "ARRAYS_LEFT_OUT"]

#: ``TestReport.when`` of the progress reports an xdist worker sends to the controller.
PROGRESS_WHEN = "wpgen-progress"
#: What replaces pytest's introspection lines that print numpy arrays.
ARRAYS_LEFT_OUT = "(pytest's introspection of numpy arrays left out: the recording shows every signal)"


def _is_array_introspection(line: str) -> bool:
    """Whether ``line`` is one of pytest's ``where ... = array(...)`` explanation lines."""
    return "array(" in line and ("where" in line or "and" in line)


def _without_arrays(entry: Any) -> Any:
    """A traceback entry whose ``E ... where ... array(...)`` lines are replaced by one note."""
    if not isinstance(entry, ReprEntry):
        return entry
    lines, dropped = [], False
    for line in entry.lines:
        if line.startswith("E") and _is_array_introspection(line):
            if not dropped:
                lines.append(f"E       {ARRAYS_LEFT_OUT}")
            dropped = True
            continue
        lines.append(line)
    return dataclasses.replace(entry, lines=lines) if dropped else entry


def _message_without_arrays(message: str) -> str:
    """The crash message (the assertion and its explanation) with the array lines replaced.

    pytest prints this message whole in its short summary when it runs on CI (``$CI`` set)
    and JUnit XML carries it as the failure ``message``: both are read by people.
    """
    lines, dropped = [], False
    for line in message.splitlines():
        if line.lstrip().startswith("+") and _is_array_introspection(line):
            if not dropped:
                lines.append(ARRAYS_LEFT_OUT)
            dropped = True
            continue
        lines.append(line)
    return "\n".join(lines) if dropped else message


#: Characters of a failure's ``message`` attribute that pytest >= 9.2 writes to JUnit XML.
MESSAGE_BUDGET = 500


def crash_message(headline: str, oracle_message: str, budget: int = MESSAGE_BUDGET) -> str:
    """wpgen's ``headline`` then the oracle's message, within ``budget`` characters.

    The headline comes whole; the oracle's message (numpy array lines left out) follows,
    line by line while it fits, its first line cut with "..." if it alone does not.
    """
    lines = [*headline.splitlines(), "The oracle's failure:"]
    size = sum(len(line) + 1 for line in lines)
    for line in _message_without_arrays(oracle_message).splitlines() or [""]:
        room = budget - size - 1
        if len(line) <= room:
            lines.append(line)
            size += len(line) + 1
            continue
        if room > 20:
            lines.append(line[:room - 3] + "...")
        break
    return "\n".join(lines)


def failure_representation(report_text: str, longrepr: Any, headline: str | None = None) -> Any:
    """pytest's ``longrepr`` of a failed marked test with wpgen's report first.

    The result is an :class:`ExceptionChainRepr` (it travels from xdist workers as is): a
    first element holding the report, then the original chain, its entries cleaned of
    numpy array reprs.  The crash message (JUnit's failure ``message``, cut to 500
    characters by pytest >= 9.2; the line of pytest's short summary) is :func:`crash_message`:
    ``headline`` (default: the report's first line) before the oracle's message.  A
    ``longrepr`` of another kind is returned with the report prepended as text.
    """
    headline = report_text.splitlines()[0] if headline is None else headline
    lines = [line + "\n" for line in report_text.splitlines()]
    header = (ReprTraceback([ReprEntryNative(lines)], None, "native"), None,
              "The oracle's failure on that case:")
    if isinstance(longrepr, ExceptionChainRepr):
        chain = [(dataclasses.replace(tb, reprentries=[_without_arrays(e) for e in tb.reprentries]), crash, descr)
                 for tb, crash, descr in longrepr.chain]
        tb, crash, descr = chain[-1]
        if crash is not None:            # what JUnit XML and CI systems show as the failure message
            chain[-1] = (tb, dataclasses.replace(crash, message=crash_message(headline, crash.message)), descr)
        rebuilt = ExceptionChainRepr([header, *chain])
        for title, content, sep in longrepr.sections:
            rebuilt.addsection(title, content, sep)
        return rebuilt
    return f"{report_text}\n\n{longrepr}"


class ProgressWriter:
    """Shows :class:`~pytest_wpgen.testing.progress.TestProgress` events (see the module docstring).

    In the controller (or without xdist) events go to pytest's terminal reporter, around
    pytest's output capture (as live logging does); in an xdist worker they are sent to
    the controller as reports with ``when == PROGRESS_WHEN``.
    """

    def __init__(self, config: pytest.Config, item: pytest.Item | None = None, *, enabled: bool = True):
        self.config = config
        self.item = item
        self.enabled = enabled
        self.worker = config.workerinput.get("workerid", "gw") if hasattr(config, "workerinput") else ""
        self._throttle: Throttle | None = None
        self._redrawing = False

    # looked up when first needed: the terminal reporter registers after this plugin's pytest_configure
    @property
    def reporter(self) -> Any:
        return None if self.worker else self.config.pluginmanager.get_plugin("terminalreporter")

    @property
    def capture(self) -> Any:
        return self.config.pluginmanager.get_plugin("capturemanager")

    @property
    def tty(self) -> bool:
        reporter = self.reporter
        return bool(reporter is not None and reporter.isatty)

    @property
    def throttle(self) -> Throttle:
        if self._throttle is None:
            self._throttle = Throttle(self.tty)
        return self._throttle

    def __call__(self, progress: TestProgress) -> None:
        if not self.enabled or not self.throttle(progress):
            return
        if self.worker:
            self._send(dataclasses.replace(progress, worker=self.worker))
        elif self.reporter is not None:
            self.show(progress)

    def _send(self, progress: TestProgress) -> None:
        item = self.item
        if item is None:
            return
        report = pytest.TestReport(item.nodeid, item.location, {}, "passed", None, PROGRESS_WHEN,
                                   user_properties=[(PROGRESS_WHEN, progress.to_dict())])
        item.ihook.pytest_runtest_logreport(report=report)

    def _write(self, write: Any, *args: Any, **kwargs: Any) -> None:
        if self.capture is None:
            write(*args, **kwargs)
            return
        with self.capture.global_and_fixture_disabled():
            write(*args, **kwargs)

    def show(self, progress: TestProgress) -> None:
        """Write one event: redraw the line on a terminal (not under xdist), else a plain line."""
        reporter = self.reporter
        if reporter is None:
            return
        if reporter.isatty and not progress.worker:
            if not self._redrawing:
                self._write(reporter.write_line, "")
                self._redrawing = True
            self._write(reporter.rewrite, progress.line(), erase=True)
        else:
            writer = getattr(reporter, "_tw", None)          # end a line of progress dots first
            if writer is not None and writer.width_of_current_line:
                self._write(reporter.write_line, "")
            self._write(reporter.write_line, progress.line())

    def close(self) -> None:
        """End a redrawn line (before pytest writes its own output)."""
        if self._redrawing:
            self._write(self.reporter.write_line, "")
            self._redrawing = False
