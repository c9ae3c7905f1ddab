"""The README's code blocks and stated outcomes, read from the file (for tests/test_readme.py and
tests/test_examples_slow.py)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

_FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)
_OUTCOMES = re.compile(r"<!-- example-outcomes: start -->(.*?)<!-- example-outcomes: end -->", re.S)
_FAILING_ROW = re.compile(r"^\| `([^`]+::[^`]+)` \|", re.M)
_COUNTS = re.compile(r"(\d+) fail and the other (\d+) pass")


@dataclass(frozen=True)
class Block:
    """One fenced code block of the README: its language tag, its text and its first line's number."""

    language: str
    code: str
    line: int

    @property
    def first_line(self) -> str:
        return self.code.splitlines()[0] if self.code else ""


def readme_text() -> str:
    return README.read_text(encoding="utf-8")


def code_blocks(text: str | None = None) -> tuple[Block, ...]:
    """Every fenced block of the README, in order."""
    text = readme_text() if text is None else text
    return tuple(Block(m.group(1), m.group(2), text.count("\n", 0, m.start()) + 2) for m in _FENCE.finditer(text))


def block_starting(prefix: str, language: str | None = None) -> Block:
    """The one block whose first line starts with ``prefix`` (and of ``language``, when given)."""
    found = [b for b in code_blocks() if b.first_line.startswith(prefix) and language in (None, b.language)]
    assert len(found) == 1, f"the README has {len(found)} blocks starting {prefix!r}, expected 1"
    return found[0]


def stated_example_outcomes(text: str | None = None) -> tuple[frozenset[str], int, int]:
    """What the README says ``pytest example_tests --wpgen-budget=200`` gives: the failing tests
    (node ids under ``example_tests/``), and the numbers failing and passing it states."""
    text = readme_text() if text is None else text
    table = _OUTCOMES.search(text)
    assert table, "the README has no example-outcomes table"
    counts = _COUNTS.search(text)
    assert counts, "the README does not say how many example tests fail and pass"
    return frozenset(_FAILING_ROW.findall(table.group(1))), int(counts.group(1)), int(counts.group(2))
