"""Reading the files a user names: one sentence for every way that goes wrong.

``check_user_file``, ``read_user_file`` and ``read_user_head`` say "no such ...",
"is a folder, not a ...", "is N MB, far too large to be a ...", "cannot be read (...)" and
"the ... is empty", each naming the file. ``parse_json``, ``check_version`` and
``read_versioned_json`` read the versioned JSON documents celviewer writes (ramps, sessions):
JSON errors, the ``"format"`` key, the ``"version"`` and the refusal of a version newer than
this release reads.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from celviewer.core.errors import CelviewerError


def file_name(path: str | os.PathLike[str]) -> str:
    """The name messages use for a file: its last component (the whole path when it has none)."""
    path = Path(path)
    return path.name or str(path)


def check_user_file(path: str | os.PathLike[str], error: type[CelviewerError], kind: str, *,
                    missing: str | None = None) -> Path:
    """``path`` as a Path when it names an existing file that is not a folder; otherwise
    raises ``error(name, "no such <kind>")`` (or ``missing``) or
    ``error(name, "is a folder, not a <kind>")``. ``kind`` is e.g. "ramp file"."""
    source = Path(path)
    name = file_name(source)
    if not source.exists():
        raise error(name, missing or f"no such {kind}")
    if source.is_dir():
        raise error(name, f"is a folder, not a {kind}")
    return source


def read_user_file(path: str | os.PathLike[str], error: type[CelviewerError], kind: str, *,
                   max_bytes: int | None = None, missing: str | None = None,
                   empty: str | None = None) -> bytes:
    """The bytes of a user's file, or ``error`` with one sentence naming it: not found, a
    folder, larger than ``max_bytes``, unreadable, or empty (only whitespace counts as empty
    too; ``empty`` replaces "the <kind> is empty")."""
    source = Path(path)
    name = file_name(source)
    try:
        check_user_file(source, error, kind, missing=missing)
        size = source.stat().st_size
        if max_bytes is not None and size > max_bytes:
            raise error(name, f"is {size // (1024 * 1024)} MB, far too large to be a {kind}")
        data = source.read_bytes()
    except FileNotFoundError:  # gone between the check and the read
        raise error(name, missing or f"no such {kind}") from None
    except OSError as problem:
        raise error(name, f"cannot be read ({problem.strerror or problem})") from None
    if not data.strip():
        raise error(name, empty or f"the {kind} is empty")
    return data


def read_user_head(path: str | os.PathLike[str], error: type[CelviewerError], *,
                   head_bytes: int = 1 << 16, empty: str = "the file is empty"
                   ) -> tuple[bytes, int]:
    """The first ``head_bytes`` of an existing file the user named, and its size, for files too
    large to read whole before checking them; ``error(name, empty)`` when it is empty or holds
    only whitespace, ``error(name, "cannot be read (...)")`` when it cannot be read."""
    name = file_name(path)
    try:
        size = Path(path).stat().st_size
        if size == 0:
            raise error(name, empty)
        with Path(path).open("rb") as handle:
            head = handle.read(head_bytes)
            # only whitespace? Stop at the first chunk with content (the first, for real files)
            chunk = head
            while not chunk.strip():
                chunk = handle.read(head_bytes)
                if not chunk:
                    raise error(name, f"{empty} (it holds only whitespace)")
    except OSError as problem:
        raise error(name, f"cannot be read ({problem.strerror or problem})") from None
    return head, size


def parse_json(name: str, data: bytes, error: type[CelviewerError], *, not_text: str) -> Any:
    """``data`` (UTF-8, a BOM allowed) parsed as JSON, or ``error(name, ...)`` saying why not:
    ``not_text`` when it is not text, else the line and message of a syntax error, or that it is
    nested too deeply or holds a number too long."""
    try:
        return json.loads(data.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise error(name, not_text) from None
    except json.JSONDecodeError as problem:
        raise error(name, f"is not valid JSON (line {problem.lineno}: {problem.msg})") from None
    except RecursionError:
        raise error(name, "is not valid JSON (nested too deeply)") from None
    except ValueError:  # Python refuses integers of more than 4300 digits
        raise error(name, "is not valid JSON (a number is too long)") from None


def check_version(name: str, document: Any, error: type[CelviewerError], *, format_key: str,
                  kind: str, current: int, show_current: bool = False) -> int:
    """The version of a celviewer document of ``kind`` ("ramp", "session"), checked: it must be
    an object with ``"format": format_key`` and an integer ``"version"`` from 1 to ``current``.
    ``show_current`` adds the expected ``"version"`` to the message when it is missing."""
    if not isinstance(document, dict) or document.get("format") != format_key:
        raise error(name, f"is not a celviewer {kind} (no \"format\": \"{format_key}\")")
    version = document.get("version")
    if isinstance(version, bool) or not isinstance(version, int):
        hint = f" (\"version\": {current})" if show_current else ""
        raise error(name, f"has no {kind} version{hint}")
    if version > current:
        raise error(name, f"was written by a newer celviewer ({kind} version {version}, "
                    f"this one reads up to {current})")
    if version < 1:
        raise error(name, f"has an unknown {kind} version {version}")
    return version


def read_versioned_json(path: str | os.PathLike[str], error: type[CelviewerError], *,
                        format_key: str, kind: str, current: int,
                        max_bytes: int | None = None) -> tuple[dict[str, Any], int]:
    """A celviewer document of ``kind`` read from ``path``: the object and its version, or
    ``error`` naming the file (see ``read_user_file``, ``parse_json`` and ``check_version``)."""
    name = file_name(path)
    data = read_user_file(path, error, f"{kind} file", max_bytes=max_bytes)
    document = parse_json(name, data, error,
                          not_text=f"is not a text file, so not a celviewer {kind}")
    version = check_version(name, document, error, format_key=format_key, kind=kind,
                            current=current)
    return document, version
