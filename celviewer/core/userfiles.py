"""Reading the files a user names: one sentence for every way that goes wrong.

``check_user_file``, ``read_user_file`` and ``read_user_head`` say "no such ...",
"is a folder, not a ...", "is N MB, far too large to be a ...", "cannot be read (...)" and
"the ... is empty", each naming the file. ``parse_json``, ``check_version`` and
``read_versioned_json`` read the versioned JSON documents celviewer writes (ramps, sessions):
JSON errors, the ``"format"`` key, the ``"version"`` and the refusal of a version newer than
this release reads.
"""

from __future__ import annotations

import errno
import json
import os
import stat
from pathlib import Path
from typing import Any, BinaryIO

from celviewer.core.errors import CelviewerError


def file_name(path: str | os.PathLike[str]) -> str:
    """The name messages use for a file: its last component (the whole path when it has none)."""
    path = Path(path)
    return path.name or str(path)


_KINDS = ((stat.S_ISFIFO, "a named pipe (FIFO)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def os_problem(error: OSError | ValueError) -> str:
    """What the OS said, for a parenthesis: ``strerror`` ("File name too long"), or the text
    of a ValueError (a NUL byte in a path)."""
    if isinstance(error, OSError):
        return error.strerror or type(error).__name__
    return str(error) or type(error).__name__


#: How many links of a chain a loop's description shows before "...".
_CHAIN_SHOWN = 6


def link_loop(path: str | os.PathLike[str]) -> Path | None:
    """The symbolic link on the way to ``path`` (one of its folders, or the file itself) that
    leads round in a loop (or along a chain longer than the system follows), if there is one.
    Nothing is resolved past it, so a loop costs one ``stat`` per path component."""
    absolute = Path(os.path.abspath(path))
    for prefix in (*reversed(absolute.parents), absolute):
        try:
            os.stat(prefix)
        except OSError as error:
            return prefix if error.errno == errno.ELOOP else None
        except ValueError:  # a NUL byte: not a loop
            return None
    return None


def loop_chain(link: Path) -> str:
    """The links of a loop as they are written, from ``link`` on: ``"a -> b -> a"``."""
    shown, current, seen = [link.name or str(link)], link, {os.path.normpath(link)}
    while len(shown) <= _CHAIN_SHOWN:
        try:
            target = os.readlink(current)
        except (OSError, ValueError):
            break
        shown.append(target)
        current = Path(os.path.normpath(current.parent / target))
        if str(current) in seen:
            return " -> ".join(shown)
        seen.add(str(current))
    return " -> ".join([*shown, "..."])


def loop_problem(path: str | os.PathLike[str], action: str = "be read") -> str | None:
    """Why ``path`` cannot ``action`` when a symbolic link on its way loops, in words for a
    message naming it: "is a loop of symbolic links (a -> b -> a)", or "cannot be read,
    because its folder f is a loop of symbolic links (...)"; None when no link loops."""
    link = link_loop(path)
    if link is None:
        return None
    what = f"a loop of symbolic links ({loop_chain(link)})"
    if link == Path(os.path.abspath(path)):
        return f"is {what}"
    return f"cannot {action}, because its folder {link.name} is {what}"


def resolved(path: str | os.PathLike[str]) -> Path:
    """``path`` made absolute with its links resolved, or only made absolute where a link on
    its way loops (``Path.resolve`` raises then): reading the file says so in one sentence."""
    try:
        return Path(path).resolve()
    except (RuntimeError, OSError):
        return Path(os.path.abspath(path))


def _not_regular(mode: int, kind: str) -> str | None:
    """Why a file of this ``st_mode`` is not read: only regular files are (a FIFO would block
    forever, a device would never end)."""
    if stat.S_ISDIR(mode):
        return f"is a folder, not a {kind}"
    if stat.S_ISREG(mode):
        return None
    what = next((text for test, text in _KINDS if test(mode)), "not a regular file")
    return f"is {what}, not a {kind}; celviewer reads only regular files"


def check_user_file(path: str | os.PathLike[str], error: type[CelviewerError], kind: str, *,
                    missing: str | None = None) -> Path:
    """``path`` as a Path when it names an existing regular file (symbolic links followed);
    otherwise raises ``error(name, "no such <kind>")`` (or ``missing``),
    ``error(name, "is a folder, not a <kind>")``, ``error(name, "is a named pipe (FIFO), not a
    <kind>; ...")`` or ``error(name, "cannot be read (<what the OS said>)")``. ``kind`` is
    e.g. "ramp file"."""
    source = Path(path)
    name = file_name(source)
    try:
        mode = os.stat(source).st_mode
    except FileNotFoundError:
        raise error(name, missing or f"no such {kind}") from None
    except (OSError, ValueError) as problem:  # too long a name, a loop of links, a NUL
        loop = loop_problem(source) if getattr(problem, "errno", None) == errno.ELOOP else None
        raise error(name, loop or f"cannot be read ({os_problem(problem)})") from None
    refusal = _not_regular(mode, kind)
    if refusal:
        raise error(name, refusal)
    return source


def open_user_file(path: str | os.PathLike[str], error: type[CelviewerError], kind: str, *,
                   missing: str | None = None) -> tuple[BinaryIO, int]:
    """An open binary handle on a regular file the user named, and its size. Opened without
    blocking and checked on the handle itself, so a FIFO (or a file swapped for one after a
    check) is refused instead of waiting forever for a writer."""
    check_user_file(path, error, kind, missing=missing)
    name = file_name(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:  # gone between the check and the open
        raise error(name, missing or f"no such {kind}") from None
    except (OSError, ValueError) as problem:
        raise error(name, f"cannot be read ({os_problem(problem)})") from None
    try:
        info = os.fstat(fd)
        refusal = _not_regular(info.st_mode, kind)
        if refusal:
            raise error(name, refusal)
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        return os.fdopen(fd, "rb"), info.st_size
    except BaseException:
        os.close(fd)
        raise


def read_user_file(path: str | os.PathLike[str], error: type[CelviewerError], kind: str, *,
                   max_bytes: int | None = None, missing: str | None = None,
                   empty: str | None = None) -> bytes:
    """The bytes of a user's regular file, or ``error`` with one sentence naming it: not found,
    a folder or a FIFO or device, larger than ``max_bytes``, unreadable, or empty (only
    whitespace counts as empty too; ``empty`` replaces "the <kind> is empty"). Never reads
    more than ``max_bytes`` + 1 bytes, whatever the file claims its size is."""
    name = file_name(path)
    handle, size = open_user_file(path, error, kind, missing=missing)
    with handle:
        if max_bytes is not None and size > max_bytes:
            raise error(name, f"is {_size_text(size)}, far too large to be a {kind}")
        try:
            data = handle.read() if max_bytes is None else handle.read(max_bytes + 1)
        except OSError as problem:
            raise error(name, f"cannot be read ({os_problem(problem)})") from None
        except MemoryError:
            raise error(name, f"is too large to read into memory as a {kind}") from None
    if max_bytes is not None and len(data) > max_bytes:  # it grew since it was measured
        raise error(name, f"is more than {_size_text(max_bytes)}, far too large to be a {kind}")
    if not data.strip():
        raise error(name, empty or f"the {kind} is empty")
    return data


def _size_text(count: float) -> str:
    """A size for messages: "3 MB", "8.6 GB", "412 bytes"."""
    for unit, scale in (("TB", 1 << 40), ("GB", 1 << 30), ("MB", 1 << 20), ("kB", 1 << 10)):
        if count >= scale:
            value = count / scale
            return f"{value:.0f} {unit}" if value >= 10 or value == int(value) else \
                f"{value:.1f} {unit}"
    return f"{int(count)} bytes"


def read_user_head(path: str | os.PathLike[str], error: type[CelviewerError], *,
                   head_bytes: int = 1 << 16, empty: str = "the file is empty",
                   kind: str = "mesh file", missing: str | None = None) -> tuple[bytes, int]:
    """The first ``head_bytes`` of a regular file the user named, and its size, for files too
    large to read whole before checking them; ``error(name, empty)`` when it is empty or holds
    only whitespace, ``error(name, "cannot be read (...)")`` when it cannot be read. The
    whitespace scan stops at the first non-blank chunk and reads at most 64 MB."""
    name = file_name(path)
    handle, size = open_user_file(path, error, kind, missing=missing)
    try:
        with handle:
            if size == 0:
                raise error(name, empty)
            head = handle.read(head_bytes)
            # only whitespace? Stop at the first chunk with content (the first, for real files)
            chunk, scanned = head, len(head)
            while not chunk.strip():
                if scanned > 64 << 20:
                    raise error(name, f"starts with more than {_size_text(scanned)} of "
                                "whitespace, so it is not a mesh file")
                chunk = handle.read(1 << 20)
                scanned += len(chunk)
                if not chunk:
                    raise error(name, f"{empty} (it holds only whitespace)")
    except OSError as problem:
        raise error(name, f"cannot be read ({os_problem(problem)})") from None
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
