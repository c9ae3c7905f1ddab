"""Atomic file writes (results, campaign files, the example database, statistics): a reader sees the old file or the complete new one, never a part.

The text goes to a temporary file in the same directory, is flushed to disk
(``fsync``) and renamed over the target (``os.replace`` is atomic on POSIX and
Windows).  An interrupted write leaves at most a ``*.tmp`` file behind, which
campaign reports list as a partial file.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["atomic_write_text", "atomic_write_json", "create_once", "check_writable_folder", "parse_json", "read_json", "TMP_SUFFIX"]

#: Suffix of the temporary files of an unfinished write.
TMP_SUFFIX = ".tmp"
#: Permissions of the written files (rw-r--r--).
FILE_MODE = 0o644


def _temporary_copy(path: Path, text: str) -> str:
    """A complete, flushed, shareable (rw-r--r--) temporary file of ``text`` beside ``path``; its name."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=TMP_SUFFIX, dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, FILE_MODE)             # mkstemp makes 0600; results are meant to be shared
    except BaseException:
        os.unlink(tmp)
        raise
    return tmp


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; creates parent directories; returns the path."""
    path = Path(path)
    tmp = _temporary_copy(path, text)
    try:
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def create_once(path: str | os.PathLike, text: str) -> bool:
    """Write ``text`` to ``path`` unless the file exists: create-only, never a rewrite.

    The text is written to a temporary file and hard-linked to ``path`` (``os.link`` fails
    if it exists), so a reader sees no file or the complete one, and of two writers at
    once exactly one creates it.  Returns True when this call created the file.
    """
    path = Path(path)
    tmp = _temporary_copy(path, text)
    try:
        os.link(tmp, path)
    except FileExistsError:
        return False
    finally:
        os.unlink(tmp)
    return True


def atomic_write_json(path: str | os.PathLike, data: Any, indent: int | None = 1) -> Path:
    """:func:`atomic_write_text` of ``json.dumps(data, indent=indent)`` (NaN refused)."""
    return atomic_write_text(path, json.dumps(data, indent=indent, allow_nan=False) + "\n")


def parse_json(text: str) -> Any:
    """``json.loads(text)``, where a crafted text is malformed JSON like any other.

    Nesting too deep for the decoder (``'[' * 100000``) raises ``RecursionError`` from
    :mod:`json`; here it is a :class:`json.JSONDecodeError` (a ``ValueError``), which every
    reader of untrusted files reports and sets aside.
    """
    try:
        return json.loads(text)
    except RecursionError:
        raise json.JSONDecodeError("nested too deeply to be read", text[:0], 0) from None


def read_json(path: str | os.PathLike) -> Any:
    """:func:`parse_json` of the UTF-8 file ``path`` (``OSError``, ``ValueError`` if malformed)."""
    return parse_json(Path(path).read_text(encoding="utf-8"))


def check_writable_folder(path: str | os.PathLike) -> Path:
    """``path`` if files can be written into it (it may not exist yet); ``ValueError`` saying why not.

    Checked before long work (a search, a session) so that its results are never
    computed only to be lost: the folder, or its nearest existing parent, must be a
    folder this process may write to.
    """
    path = Path(path)
    probe = path
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        what = "is not a folder" if not probe.is_dir() else "is not writable"
        raise ValueError(f"cannot write to {str(path)!r}: {str(probe)!r} {what}")
    return path
