"""File writing that never loses what the user made.

Saves go to a temporary file in the target folder and are renamed over the
target only once complete, so a crash mid-save leaves the old file intact.
Exports pick a fresh numbered name instead of overwriting.

A temporary file is hidden and named ``.<target>.<random>.<pid>.celviewer-tmp``, so it
cannot be taken for the file itself (nor match ``*.json`` or ``*.png``). A process killed
mid-save leaves one behind; the next save into that folder removes those whose process is
gone.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import tempfile
from pathlib import Path

TEMP_SUFFIX = ".celviewer-tmp"
_TEMP_NAME = re.compile(r"^\..+\.(\d+)" + re.escape(TEMP_SUFFIX) + "$")


def _current_umask() -> int:
    # Read once at import: os.umask can only be read by setting it, which is not
    # safe while other threads create files.
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: mkstemp creates 0600 files; saved files get the usual permissions instead.
_UMASK = _current_umask()


def _process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # someone else's process, or we cannot tell: leave its file alone
    return True


def remove_stale_temporaries(folder: str | os.PathLike[str]) -> list[Path]:
    """Delete the temporary files of saves in ``folder`` whose process no longer runs
    (killed mid-save); returns what was removed. Another running save is never touched."""
    removed: list[Path] = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        match = _TEMP_NAME.match(entry.name)
        if match is None:
            continue
        pid = int(match.group(1))
        if pid == os.getpid() or _process_alive(pid):
            continue
        with contextlib.suppress(OSError):
            os.unlink(entry.path)
            removed.append(Path(entry.path))
    return removed


#: Temporary files of saves under way in this process, so an interrupted process (Ctrl-C)
#: can remove them before it exits (see ``remove_pending_temporaries``).
_PENDING: set[str] = set()

#: How much of the target's name a temporary file's name keeps: the whole temporary name must
#: stay under the 255 bytes most filesystems allow, even when the target's own name is long.
_TEMP_NAME_KEEP = 120


def remove_pending_temporaries() -> None:
    """Delete the temporary files of this process's saves still under way. Called by a process
    that stops in the middle of a save (Ctrl-C), so it leaves no partial file behind."""
    for name in list(_PENDING):
        with contextlib.suppress(OSError):
            os.unlink(name)
        _PENDING.discard(name)


def _write_temporary(target: Path, data: bytes) -> str:
    """``data`` in a complete, flushed temporary file next to ``target``; returns its name."""
    if not target.parent.is_dir():
        # mkdir would take a file in the way for an existing folder and say "File exists"
        for parent in (target.parent, *target.parent.parents):
            if parent.exists() and not parent.is_dir():
                raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(parent))
    target.parent.mkdir(parents=True, exist_ok=True)
    stem = target.name.encode("utf-8", "surrogateescape")[:_TEMP_NAME_KEEP]
    fd, tmp_name = tempfile.mkstemp(prefix=f".{stem.decode('utf-8', 'ignore')}.",
                                    suffix=f".{os.getpid()}{TEMP_SUFFIX}", dir=target.parent)
    _PENDING.add(tmp_name)
    try:
        os.chmod(tmp_name, 0o666 & ~_UMASK)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp_name)
        _PENDING.discard(tmp_name)
        raise
    return tmp_name


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes, *,
                       overwrite: bool = True) -> None:
    """Write ``data`` to ``path`` atomically (temporary file, fsync, rename).

    Without ``overwrite`` an existing file is never replaced, even one that appears while
    writing: the finished file is linked into place, which fails with ``FileExistsError``
    if the name is taken.
    """
    target = Path(path)
    tmp_name = _write_temporary(target, data)
    try:
        _place(tmp_name, target, overwrite)
    except OSError as error:  # named after the target, not the temporary file
        if isinstance(error, FileExistsError) or error.errno is None:
            raise
        raise type(error)(error.errno, error.strerror, str(target)) from None
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp_name)
        _PENDING.discard(tmp_name)
    remove_stale_temporaries(target.parent)


def _place(tmp_name: str, target: Path, overwrite: bool) -> None:
    """The finished temporary file renamed (or, without ``overwrite``, linked) into place."""
    if overwrite:
        os.replace(tmp_name, target)
        return
    try:
        os.link(tmp_name, target)
    except FileExistsError:
        raise
    except OSError:
        # filesystems without hard links: a checked rename
        if target.exists():
            raise FileExistsError(str(target)) from None
        os.replace(tmp_name, target)


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def write_problem(error: OSError) -> str:
    """The sentence's problem for an OS error while writing a file: "is a folder", "cannot be
    written (No space left on device)", ... (the caller names the file)."""
    if isinstance(error, IsADirectoryError):
        return "is a folder; name a file to write"
    if isinstance(error, NotADirectoryError) and error.filename:
        where = Path(error.filename).name or str(error.filename)
        return f"cannot be written, because {where} is a file, not a folder"
    return f"cannot be written ({error.strerror or type(error).__name__})"


def next_free_path(folder: str | os.PathLike[str], stem: str, suffix: str) -> Path:
    """The first ``folder/stem-NNNN.suffix`` that does not exist yet."""
    base = Path(folder)
    number = 1
    while True:
        candidate = base / f"{stem}-{number:04d}{suffix}"
        if not candidate.exists():
            return candidate
        number += 1
