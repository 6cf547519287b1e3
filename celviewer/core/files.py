"""File writing that never loses what the user made.

Saves go to a temporary file in the target folder and are renamed over the
target only once complete, so a crash mid-save leaves the old file intact.
Exports pick a fresh numbered name instead of overwriting.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path


def _current_umask() -> int:
    # Read once at import: os.umask can only be read by setting it, which is not
    # safe while other threads create files.
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: mkstemp creates 0600 files; saved files get the usual permissions instead.
_UMASK = _current_umask()


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file, fsync, rename)."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        os.chmod(tmp_name, 0o666 & ~_UMASK)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp_name)
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def next_free_path(folder: str | os.PathLike[str], stem: str, suffix: str) -> Path:
    """The first ``folder/stem-NNNN.suffix`` that does not exist yet."""
    base = Path(folder)
    number = 1
    while True:
        candidate = base / f"{stem}-{number:04d}{suffix}"
        if not candidate.exists():
            return candidate
        number += 1
