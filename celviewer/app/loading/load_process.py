"""Large meshes load in a child process, so the window's thread never waits for the GIL.

A loading thread in the window's process holds the GIL through long numpy and Python steps
(the weld's sorts, the crease split, the adjacency pairing, the simplifier's wrappers): the
UI thread then waited up to 15 s for a frame while a 4M-triangle mesh built. Here the
read, the build and the simplified copy run in a child started with ``python -m`` (a fresh
interpreter: the window's process has a GL context and threads, which a fork would copy),
and each result travels back without the parent touching its bytes:

* pickle protocol 5 hands every numpy array out of band; the child writes those buffers into
  one file in shared memory (``/dev/shm`` where it exists) and sends the small pickle and
  the buffers' offsets through a pipe;
* the parent maps the file copy-on-write, unlinks it and unpickles over the mapping: the
  arrays are views of the child's pages (no copy, no long GIL hold), writable, and the
  memory goes when the arrays do.

Killing the child (Cancel, or a newer request) ends the job at once; the parent removes any
file the child left half written (all carry the job's prefix). If the window's process dies
instead, the child sees its request pipe close, removes the files nobody read and exits.
"""

from __future__ import annotations

import contextlib
import glob
import mmap
import os
import pickle
import struct
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from typing import Any

import numpy as np

#: Shared memory where the system has it (Linux); elsewhere the temporary folder, whose
#: pages the kernel caches all the same.
SHARED_DIR = "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) \
    else tempfile.gettempdir()
_HEADER = struct.Struct("<Q")
_ALIGN = 64  # numpy's own alignment for large arrays; SIMD loops like it


def dump(obj: Any, prefix: str) -> bytes:
    """``obj`` as a message: a pickle whose arrays wait in a shared file named ``prefix...``."""
    buffers: list[pickle.PickleBuffer] = []
    data = pickle.dumps(obj, protocol=5, buffer_callback=buffers.append)
    if not buffers:
        return pickle.dumps(("inline", data))
    handle, name = tempfile.mkstemp(prefix=prefix, dir=SHARED_DIR)
    spans = []
    with os.fdopen(handle, "wb") as file:
        offset = 0
        for buffer in buffers:
            raw = buffer.raw()
            padding = -offset % _ALIGN
            file.write(b"\0" * padding)
            offset += padding
            file.write(raw)
            spans.append((offset, raw.nbytes))
            offset += raw.nbytes
    return pickle.dumps(("shared", data, name, spans))


def load(message: bytes) -> Any:
    """The object of a :func:`dump` message; its shared file is mapped and removed."""
    envelope = pickle.loads(message)
    if envelope[0] == "inline":
        return pickle.loads(envelope[1])
    _kind, data, name, spans = envelope
    try:
        with open(name, "rb") as file:
            size = os.fstat(file.fileno()).st_size
            mapped = _map(file.fileno(), size) if size else None
    finally:
        with contextlib.suppress(OSError):
            os.unlink(name)
    view = memoryview(mapped) if mapped is not None else memoryview(bytearray())
    return pickle.loads(data, buffers=[view[offset:offset + length] for offset, length in spans])


def _map(fd: int, size: int) -> mmap.mmap:
    """A private (copy-on-write) mapping: the arrays are writable and the file's pages stay
    as the child wrote them. Its pages are then touched once here, on the loading thread
    (numpy lets go of the GIL for the pass), so the GL thread's upload does not take a
    page fault per 4 KB; ``MAP_POPULATE`` would do it inside ``mmap``, which holds the GIL."""
    mapped = mmap.mmap(fd, size, access=mmap.ACCESS_COPY)
    np.frombuffer(mapped, dtype=np.uint8)[::mmap.PAGESIZE].max()
    return mapped


def write_message(fd: int, message: bytes) -> None:
    view = memoryview(_HEADER.pack(len(message)) + message)
    while view:
        view = view[os.write(fd, view):]


def read_message(fd: int) -> bytes | None:
    """One message, or None at the end of the pipe (the other side exited or was killed)."""
    header = _read_exactly(fd, _HEADER.size)
    if header is None:
        return None
    return _read_exactly(fd, _HEADER.unpack(header)[0])


def _read_exactly(fd: int, count: int) -> bytes | None:
    parts, left = [], count
    while left:
        part = os.read(fd, min(left, 1 << 20))  # the GIL is free while read(2) waits
        if not part:
            return None
        parts.append(part)
        left -= len(part)
    return b"".join(parts)


class ChildLoad:
    """One job in a child process: started ahead of its request (it imports meanwhile),
    :meth:`messages` sends the request and yields what comes back until the child exits;
    :meth:`kill` ends it from any thread."""

    def __init__(self, prefix: str) -> None:
        self.prefix = prefix
        self.killed = False
        child_reads, parent_writes = os.pipe()
        parent_reads, child_writes = os.pipe()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "celviewer.app.loading.load_child", str(child_reads),
             str(child_writes), prefix],
            pass_fds=(child_reads, child_writes), stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL)
        os.close(child_reads)
        os.close(child_writes)
        self._read, self._write = parent_reads, parent_writes

    def messages(self, request: tuple) -> Iterator[Any]:
        """Send ``request``, then yield each object the child sends; ends when it exits.
        The child may have been started long before (a spare, its imports done)."""
        try:
            with contextlib.suppress(OSError):  # a child gone already: its exit code says why
                write_message(self._write, dump(request, self.prefix))
            # the pipe to the child stays open while this side reads: its end (here, or this
            # process dying) tells the child to remove what nobody will read, and to stop
            while (message := read_message(self._read)) is not None:
                yield load(message)
        finally:
            self.close()

    def close(self) -> None:
        """Close the pipes, wait for the child and remove what it left (after :meth:`kill`,
        or when it is done)."""
        self._close("_write")
        self._close("_read")
        self.process.wait()
        for left in glob.glob(os.path.join(SHARED_DIR, glob.escape(self.prefix) + "*")):
            with contextlib.suppress(OSError):
                os.unlink(left)

    @property
    def exit_code(self) -> int | None:
        return self.process.poll()

    def _close(self, name: str) -> None:
        fd = getattr(self, name)
        if fd >= 0:
            setattr(self, name, -1)
            os.close(fd)

    def kill(self) -> None:
        self.killed = True
        if self.process.poll() is None:
            self.process.kill()
