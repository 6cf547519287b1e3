"""The files a read depended on besides the mesh file: what the prepared-mesh cache checks.

A mesh file may bring others (an OBJ's MTL and textures, a glTF's buffers and images), all
read through the folder resolver of ``scene.py``, which notes here each file it read (with its
content's hash) and each one it looked for and did not find. A cached mesh is used only while
every file it read still holds the same bytes and every file it missed is still missing
(``core/io/prepared.py``).
"""

from __future__ import annotations

import contextlib
import contextvars
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field

import xxhash

_CHUNK = 1 << 20


def content_hash(data: bytes | memoryview) -> str:
    """The hash that names a file's content in the cache's keys: xxHash's XXH3-128, ten times
    SHA-256's speed here (a 53 MB OBJ in 3 ms against 34), for a key that only has to tell
    the user's own files apart, not to withstand files made to collide."""
    return xxhash.xxh3_128_hexdigest(data)


def file_hash(path: str | os.PathLike[str]) -> str | None:
    """``content_hash`` of a regular file's bytes, or None when it cannot be read as one.
    Read, not mapped: a file another program shortens while it is hashed must not fault."""
    digest = xxhash.xxh3_128()
    chunk = bytearray(_CHUNK)
    view = memoryview(chunk)
    try:
        with open(path, "rb", buffering=0) as handle:
            if not os.path.isfile(path):
                return None
            while count := handle.readinto(chunk):
                digest.update(view[:count])
    except (OSError, ValueError):
        return None
    return digest.hexdigest()


@dataclass
class ReadInputs:
    """Files read (absolute path -> ``content_hash``) and files looked for and missing."""

    read: dict[str, str] = field(default_factory=dict)
    missing: set[str] = field(default_factory=set)

    def as_list(self) -> list[list[str | None]]:
        """``[[path, hash or None], ...]``: None for a file that was missing."""
        rows: list[list[str | None]] = [[path, digest]
                                        for path, digest in sorted(self.read.items())]
        rows += [[path, None] for path in sorted(self.missing - set(self.read))]
        return rows


_CURRENT: contextvars.ContextVar[ReadInputs | None] = contextvars.ContextVar(
    "celviewer_read_inputs", default=None)


@contextlib.contextmanager
def recording_inputs() -> Iterator[ReadInputs]:
    """Within the block, the reads of this thread note their files in the record yielded."""
    inputs = ReadInputs()
    token = _CURRENT.set(inputs)
    try:
        yield inputs
    finally:
        _CURRENT.reset(token)


def note_read(path: str | os.PathLike[str], data: bytes) -> None:
    inputs = _CURRENT.get()
    if inputs is not None:
        inputs.read[os.path.abspath(path)] = content_hash(data)


def note_missing(paths: Iterable[str | os.PathLike[str]]) -> None:
    inputs = _CURRENT.get()
    if inputs is not None:
        inputs.missing.update(os.path.abspath(p) for p in paths)


def inputs_hold(rows: object) -> bool:
    """Whether every file of ``ReadInputs.as_list`` rows still holds what it held then."""
    if not isinstance(rows, list):
        return False
    for row in rows:
        if not (isinstance(row, list) and len(row) == 2 and isinstance(row[0], str)):
            return False
        path, digest = row
        if digest is None:
            if os.path.lexists(path):
                return False
        elif file_hash(path) != digest:
            return False
    return True
