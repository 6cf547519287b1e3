"""File writing that never loses what the user made.

Saves go to a temporary file in the target folder and are renamed over the
target only once complete, so a crash mid-save leaves the old file intact.
Exports pick a fresh numbered name instead of overwriting.

A temporary file is hidden and named ``.<target>.<random>.<pid>.celviewer-tmp``, so it
cannot be taken for the file itself (nor match ``*.json`` or ``*.png``). A process killed
mid-save leaves one behind; the next save into that folder removes those whose process is
gone. Ctrl-C shuts the write gate (``stop_writes``): from then on no save creates or completes
a file, in this process or in the worker processes that share its gate.
"""

from __future__ import annotations

import contextlib
import errno
import multiprocessing.context
import os
import re
import tempfile
import threading
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from celviewer.core.userfiles import link_loop, loop_problem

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
#: can remove them before it exits (see ``stop_writes``).
_PENDING: set[str] = set()

#: How much of the target's name a temporary file's name keeps: the whole temporary name must
#: stay under the 255 bytes most filesystems allow, even when the target's own name is long.
_TEMP_NAME_KEEP = 120


class WritesStopped(BaseException):
    """A save begun, or about to be put in place, after ``stop_writes``: the process is being
    interrupted. A BaseException, as KeyboardInterrupt is, so that no handler of ordinary
    errors reports it as a failed save."""


class _Flag:
    """The gate's "shut" flag inside one process; ``multiprocessing.Value`` across several."""

    value = 0


class WriteGate:
    """What every save passes twice: when its temporary file is created and when the finished
    file is put in place. ``shut()`` waits for a save at either step (both are quick) and then
    lets no other through, so once it returns no file is created or completed any more.

    One process uses its own gate (a thread lock). A batch shares one gate between the process
    that handles Ctrl-C and its worker processes (``shared_write_gate``), so workers stop
    writing the moment the process that runs them is interrupted."""

    def __init__(self, lock: Any = None, flag: Any = None) -> None:
        self._lock = lock if lock is not None else threading.Lock()
        self._flag = flag if flag is not None else _Flag()

    @contextlib.contextmanager
    def passing(self) -> Iterator[None]:
        """Held while a save creates its temporary file or puts it in place."""
        with self._lock:
            if self._flag.value:
                raise WritesStopped()
            yield

    def shut(self, timeout: float = 1.0) -> None:
        """No save gets through any more. Waits up to ``timeout`` seconds for one passing now;
        a process holding the lock for longer is stuck, and the flag is set anyway."""
        acquired = self._lock.acquire(timeout=timeout)
        try:
            self._flag.value = 1
        finally:
            if acquired:
                self._lock.release()

    @property
    def is_shut(self) -> bool:
        return bool(self._flag.value)


def shared_write_gate(context: multiprocessing.context.BaseContext) -> WriteGate:
    """A gate for this process and the worker processes it starts from ``context``."""
    return WriteGate(context.Lock(), context.Value("b", 0, lock=False))


_GATE = WriteGate()
#: Held while the gate is replaced or shut, so a gate put in place just as Ctrl-C comes is
#: shut too.
_GATE_SWITCH = threading.Lock()


def use_write_gate(gate: WriteGate) -> WriteGate:
    """Make ``gate`` the one every save in this process passes; returns the one it replaces.
    After ``stop_writes`` the new gate is shut as well."""
    global _GATE
    with _GATE_SWITCH:
        if _GATE.is_shut:
            gate.shut()
        previous, _GATE = _GATE, gate
    return previous


def writes_stopped() -> bool:
    """Whether ``stop_writes`` has been called (here, or in the process a worker works for)."""
    return _GATE.is_shut


def stop_writes(timeout: float = 1.0) -> None:
    """Ctrl-C: let no save create or complete a file any more (in worker processes sharing the
    gate too), and delete the temporary files of this process's saves still under way, so an
    interrupted process leaves no partial file behind and writes nothing after the interrupt."""
    with _GATE_SWITCH:
        _GATE.shut(timeout)
    remove_pending_temporaries()


def remove_pending_temporaries() -> None:
    """Delete the temporary files of this process's saves still under way."""
    for name in list(_PENDING):
        with contextlib.suppress(OSError):
            os.unlink(name)
        _PENDING.discard(name)


def make_folder(folder: str | os.PathLike[str]) -> Path:
    """``folder`` (and its parents) created where missing. A file in the way raises
    ``NotADirectoryError`` naming that file, which ``write_problem`` words; mkdir would take
    it for an existing folder and say only "File exists". A loop of symbolic links on the way
    raises ``OSError(ELOOP)`` naming the looping link (mkdir would say "File exists" too)."""
    path = Path(folder)
    if not path.is_dir():
        loop = link_loop(path)
        if loop is not None:
            raise OSError(errno.ELOOP, os.strerror(errno.ELOOP), str(loop))
        for parent in (path, *path.parents):
            if parent.exists() and not parent.is_dir():
                raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(parent))
    path.mkdir(parents=True, exist_ok=True)
    return path


def _write_temporary(target: Path, chunks: Iterable[bytes | memoryview],
                     durable: bool = True) -> str:
    """``chunks`` in a complete, flushed temporary file next to ``target`` (fsynced when
    ``durable``); returns its name."""
    stem = target.name.encode("utf-8", "surrogateescape")[:_TEMP_NAME_KEEP]
    with _GATE.passing():  # created and recorded in one step, so stop_writes sees every one
        make_folder(target.parent)
        fd, tmp_name = tempfile.mkstemp(prefix=f".{stem.decode('utf-8', 'ignore')}.",
                                        suffix=f".{os.getpid()}{TEMP_SUFFIX}", dir=target.parent)
        _PENDING.add(tmp_name)
    try:
        os.chmod(tmp_name, 0o666 & ~_UMASK)
        with os.fdopen(fd, "wb") as handle:
            for chunk in chunks:
                handle.write(chunk)
            handle.flush()
            if durable:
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
    atomic_write_chunks(path, [data], overwrite=overwrite)


def atomic_write_chunks(path: str | os.PathLike[str], chunks: Iterable[bytes | memoryview], *,
                        overwrite: bool = True, durable: bool = True) -> None:
    """``atomic_write_bytes`` of the chunks one after another, without joining them first
    (a cache entry's arrays). Without ``durable`` nothing is fsynced: a file that may be lost
    or damaged by a crash of the machine, for files that are checked when read (the cache)."""
    target = Path(path)
    tmp_name = _write_temporary(target, chunks, durable)
    try:
        with _GATE.passing():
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
    if error.errno == errno.ELOOP and error.filename:
        loop = loop_problem(error.filename, "be written")
        if loop and loop.startswith("is "):  # the link named is the loop
            return f"cannot be written, because {Path(error.filename).name} {loop}"
        if loop:
            return loop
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
