"""The cache of derived arrays: what was made from a mesh once is read back, never made again.

One cache serves every array made from a mesh's content: the prepared mesh itself (read,
turned and built: ``core/io/prepared.py``), its simplified copies, and whatever a line type
derives and wants to keep (intersection lines: ``cached_arrays``). An entry is a set of named
numpy arrays and a little JSON, under a key that says everything they were made from; the
key's text is stored in the entry and compared on reading, so a file name is only a hash of it.

Entries live in ``$XDG_CACHE_HOME/celviewer/prepared/`` (``core/userdirs.py``), one file each:

    b"CVCACHE2\\n", header length (u64 LE), head checksum (u64 LE: the xxh3-64 of the magic,
    the length, the header and its padding), header (JSON: the key, the meta, each array's
    name, dtype, shape, offset and size, the payload's size and xxh3-128), zero padding to 64
    bytes, payload (each array's bytes at a 64-byte aligned offset, the gaps zero)

Every byte of an entry is under one of its two checksums. An entry is trusted only whole: a
wrong magic (an entry of an earlier format among them), header, key, size, dtype or checksum
is a miss (the entry is removed and made again), never an error. The checksums are xxHash's
XXH3 (the ``xxhash`` package): like the CRC-32 before it, it guards against damage, not
against someone who can write the user's cache folder, at 16 GB/s against CRC-32's 3.7 here
(a 1.3M-triangle entry is 99 MB). The payload is mapped, not read (copy on write: the arrays
are writable, the file never changes): reading it into fresh memory cost more than the rest
of a reopen (docs/benchmarks.md, issue 29). A mapped file cut short under its reader would end
the process (SIGBUS); no writer of ours changes an entry in place (they rename whole files
over it), and an entry removed while mapped stays readable until its arrays are gone.

Writes are atomic (a temporary file renamed into place, ``core/files.py``), so processes
reading and writing at once (``--jobs``) see an old entry or a new one, never part of one; two
writers of one key both write a whole entry and the last rename wins. Nothing is fsynced: a
crash of the machine may damage an entry, which the checksum then refuses. The folder is kept
under a size limit (``CELVIEWER_CACHE_MB``, default 2048): the least recently used entries go
first (a hit renews an entry's time).

``CELVIEWER_CACHE=off`` turns the cache off; ``CELVIEWER_CACHE_DIR`` puts it elsewhere.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import mmap
import os
import struct
import threading
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xxhash

from celviewer.core.files import TEMP_SUFFIX, WritesStopped, atomic_write_chunks
from celviewer.core.userdirs import cache_dir

MAGIC = b"CVCACHE2\n"
_LENGTH = struct.Struct("<Q")  # the header's length
_CHECKSUM = struct.Struct("<Q")  # the head's xxh3-64
_ALIGN = 64
#: A header larger than this is not one of ours (a few hundred bytes per array).
MAX_HEADER_BYTES = 16 << 20
ENTRY_SUFFIX = ".cvc"
DEFAULT_LIMIT_MB = 2048
#: Dtypes an entry may hold: plain numbers only (no objects, which could not be trusted).
_DTYPES = frozenset(np.dtype(t).str for t in (
    np.bool_, np.int8, np.uint8, np.int16, np.uint16, np.int32, np.uint32, np.int64, np.uint64,
    np.float16, np.float32, np.float64))

Arrays = dict[str, np.ndarray]


@dataclass
class CacheEntry:
    """What an entry holds: named arrays (writable, in one buffer) and its JSON meta."""

    arrays: Arrays
    meta: dict[str, Any]


@dataclass
class CacheStats:
    """What a cache did in this process: for the tests and the bench."""

    hits: int = 0
    misses: int = 0
    #: Entries found damaged or not matching their key, removed and counted as misses too.
    refused: int = 0
    stored: int = 0
    evicted: int = 0


class _Damaged(Exception):
    """An entry that cannot be trusted."""


@dataclass
class ArrayCache:
    """A folder of entries (module docstring) kept under ``limit_bytes``."""

    folder: Path
    limit_bytes: int = DEFAULT_LIMIT_MB << 20
    stats: CacheStats = field(default_factory=CacheStats)

    def path_for(self, key: str) -> Path:
        digest = hashlib.sha256(key.encode("utf-8", "surrogateescape")).hexdigest()[:40]
        return self.folder / f"{digest}{ENTRY_SUFFIX}"

    def load(self, key: str,
             accept: Callable[[CacheEntry], bool] | None = None) -> CacheEntry | None:
        """The entry stored under ``key``, or None (missing, or refused and removed): damaged,
        or not what ``accept`` takes (an entry made from files that changed since)."""
        path = self.path_for(key)
        try:
            handle = open(path, "rb")  # noqa: SIM115 (closed below; FileNotFoundError first)
        except OSError:
            self.stats.misses += 1
            return None
        try:
            with handle:
                entry = _read_entry(handle, key)
            if accept is not None and not accept(entry):
                raise _Damaged("stale")
        except (_Damaged, OSError, ValueError, KeyError, TypeError, MemoryError):
            self.stats.refused += 1
            self.stats.misses += 1
            with contextlib.suppress(OSError):
                os.unlink(path)
            return None
        self.stats.hits += 1
        with contextlib.suppress(OSError):
            os.utime(path)  # recently used: the last to go
        return entry

    def store(self, key: str, arrays: Mapping[str, np.ndarray],
              meta: Mapping[str, Any] | None = None) -> bool:
        """Write the entry (replacing one of the same key); False when it was not written
        (too large for the limit, a folder that cannot be written, writes stopped by
        Ctrl-C): the cache never stops what it caches."""
        try:
            chunks, size = _entry_chunks(key, arrays, dict(meta or {}))
            if size > self.limit_bytes:
                return False
            atomic_write_chunks(self.path_for(key), chunks, durable=False)
        except (OSError, ValueError, TypeError, WritesStopped):
            return False
        self.stats.stored += 1
        self.trim()
        return True

    def entries(self) -> list[os.DirEntry[str]]:
        try:
            return [e for e in os.scandir(self.folder) if e.name.endswith(ENTRY_SUFFIX)]
        except OSError:
            return []

    def size(self) -> int:
        return sum(_size(e) for e in self.entries())

    def trim(self) -> None:
        """Remove the least recently used entries until the folder is within the limit."""
        aged = sorted(((_mtime(e), _size(e), e.path) for e in self.entries()), reverse=True)
        total = sum(size for _, size, _ in aged)
        while aged and total > self.limit_bytes:
            _, size, path = aged.pop()
            with contextlib.suppress(OSError):
                os.unlink(path)
                self.stats.evicted += 1
            total -= size

    def clear(self) -> None:
        for entry in self.entries():
            with contextlib.suppress(OSError):
                os.unlink(entry.path)


def _size(entry: os.DirEntry[str]) -> int:
    try:
        return entry.stat().st_size
    except OSError:
        return 0


def _mtime(entry: os.DirEntry[str]) -> float:
    try:
        return entry.stat().st_mtime
    except OSError:
        return 0.0


def _entry_chunks(key: str, arrays: Mapping[str, np.ndarray],
                  meta: dict[str, Any]) -> tuple[list[bytes | memoryview], int]:
    """The entry's bytes as chunks (the arrays' own memory, not copies) and its size."""
    described = []
    payload: list[bytes | memoryview] = []
    offset = 0
    checksum = xxhash.xxh3_128()
    for name, array in arrays.items():
        data = np.asarray(array)
        if not data.flags.c_contiguous:  # (ascontiguousarray would make a 0-d array 1-d)
            data = data.copy(order="C")
        if data.dtype.str not in _DTYPES:
            raise TypeError(f"{name}: a cache entry holds numbers, not {data.dtype}")
        view = data.data.cast("B") if data.size else memoryview(b"")
        pad = -offset % _ALIGN
        if pad:
            payload.append(bytes(pad))
            checksum.update(bytes(pad))
            offset += pad
        described.append({"name": name, "dtype": data.dtype.str, "shape": list(data.shape),
                          "offset": offset, "nbytes": data.nbytes})
        payload.append(view)
        checksum.update(view)
        offset += data.nbytes
    header = json.dumps({"key": key, "meta": meta, "arrays": described, "payload": offset,
                         "checksum": checksum.hexdigest()},
                        separators=(",", ":")).encode("utf-8", "surrogateescape")
    length = _LENGTH.pack(len(header))
    padding = bytes(-(len(MAGIC) + _LENGTH.size + _CHECKSUM.size + len(header)) % _ALIGN)
    head = MAGIC + length + _CHECKSUM.pack(_head_checksum(length, header + padding)) \
        + header + padding
    return [head, *payload], len(head) + offset


def _head_checksum(length: bytes, header_and_padding: bytes) -> int:
    return xxhash.xxh3_64_intdigest(MAGIC + length + header_and_padding)


def _read_entry(handle: Any, key: str) -> CacheEntry:
    fixed = handle.read(len(MAGIC) + _LENGTH.size + _CHECKSUM.size)
    if fixed[:len(MAGIC)] != MAGIC:
        raise _Damaged("magic")
    if len(fixed) != len(MAGIC) + _LENGTH.size + _CHECKSUM.size:
        raise _Damaged("short")
    length_bytes = fixed[len(MAGIC):len(MAGIC) + _LENGTH.size]
    (length,) = _LENGTH.unpack(length_bytes)
    (head_checksum,) = _CHECKSUM.unpack_from(fixed, len(MAGIC) + _LENGTH.size)
    if length > MAX_HEADER_BYTES:
        raise _Damaged("header size")
    start = len(fixed) + length
    start += -start % _ALIGN
    rest = handle.read(start - len(fixed))
    if len(rest) != start - len(fixed) or _head_checksum(length_bytes, rest) != head_checksum:
        raise _Damaged("header")
    header = json.loads(rest[:length].decode("utf-8", "surrogateescape"))
    if not isinstance(header, dict) or header.get("key") != key:
        raise _Damaged("another key")
    total = header["payload"]
    if not isinstance(total, int) or os.fstat(handle.fileno()).st_size != start + total:
        raise _Damaged("size")
    # copy on write: writable arrays, and the file is never written
    mapping = mmap.mmap(handle.fileno(), 0, access=mmap.ACCESS_COPY)
    payload = np.frombuffer(mapping, dtype=np.uint8, count=total, offset=start)
    if xxhash.xxh3_128_hexdigest(payload.data) != header["checksum"]:
        raise _Damaged("checksum")
    arrays: Arrays = {}
    for item in header["arrays"]:
        dtype = np.dtype(item["dtype"]) if item["dtype"] in _DTYPES else None
        shape = tuple(int(n) for n in item["shape"])
        offset, nbytes = int(item["offset"]), int(item["nbytes"])
        if dtype is None or min(shape, default=0) < 0 or offset < 0 \
                or nbytes != int(np.prod(shape)) * dtype.itemsize or offset + nbytes > total \
                or offset % dtype.itemsize:
            raise _Damaged("array")
        arrays[str(item["name"])] = payload[offset:offset + nbytes].view(dtype).reshape(shape)
    meta = header.get("meta")
    return CacheEntry(arrays, meta if isinstance(meta, dict) else {})


def default_cache() -> ArrayCache | None:
    """The user's cache (module docstring), or None when ``CELVIEWER_CACHE=off``."""
    if os.environ.get("CELVIEWER_CACHE", "").strip().lower() in ("off", "0", "no", "false"):
        return None
    folder = os.environ.get("CELVIEWER_CACHE_DIR", "").strip()
    try:
        limit_mb = float(os.environ.get("CELVIEWER_CACHE_MB", "") or DEFAULT_LIMIT_MB)
    except ValueError:
        limit_mb = DEFAULT_LIMIT_MB
    return ArrayCache(Path(folder) if folder else cache_dir() / "prepared",
                      max(0, int(limit_mb * 2**20)))


@functools.cache
def code_version(*packages: str) -> str:
    """A hash of the Python source of ``packages`` (e.g. "celviewer.core.geometry"): part of
    every key whose arrays that code makes, so a changed build never reads old entries."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for package in packages:
        relative = Path(*package.split(".")[1:])
        base = root / relative
        files = sorted(base.rglob("*.py")) if base.is_dir() else [base.with_suffix(".py")]
        for file in files:
            digest.update(str(file.relative_to(root)).encode())
            with contextlib.suppress(OSError):
                digest.update(file.read_bytes())
    return digest.hexdigest()[:16]


def entry_key(*parts: Any) -> str:
    """A key's text from its parts: JSON, so that no two different sets of parts meet."""
    return json.dumps(parts, sort_keys=True, separators=(",", ":"), default=str)


def cached_arrays(mesh_key: str | None, kind: str, params: Mapping[str, Any],
                  make: Callable[[], Mapping[str, np.ndarray]],
                  cache: ArrayCache | None = None) -> Arrays:
    """Arrays derived from a mesh, from the cache when they were made before.

    The interface for anything derived from a mesh's content that is worth keeping
    (intersection lines, a line type's edges): ``mesh_key`` is the mesh's
    ``RenderMesh.cache_key`` (None for a mesh not read from a file: nothing is cached),
    ``kind`` names what is made and ``params`` every setting it was made with (JSON values);
    ``make`` makes the arrays on a miss, which are then stored. ``cache``: the user's
    (``default_cache``) by default."""
    store = cache if cache is not None else default_cache() if mesh_key is not None else None
    if mesh_key is None or store is None:
        return dict(make())
    key = entry_key("derived", mesh_key, kind, dict(params))
    entry = store.load(key)
    if entry is not None:
        return entry.arrays
    arrays = dict(make())
    store.store(key, arrays)
    return arrays


class BackgroundWrites:
    """Entries written on a thread of their own, so that a load does not wait for its entry
    to reach the disk; ``wait`` before the process exits (``celviewer render``)."""

    def __init__(self) -> None:
        self._threads: list[threading.Thread] = []
        self._lock = threading.Lock()

    def submit(self, write: Callable[[], object]) -> None:
        thread = threading.Thread(target=write, name="cache-write", daemon=True)
        with self._lock:
            self._threads = [t for t in self._threads if t.is_alive()]
            self._threads.append(thread)
        thread.start()

    def wait(self, timeout: float | None = None) -> None:
        with self._lock:
            threads = list(self._threads)
        for thread in threads:
            thread.join(timeout)


#: This process's background writes (``BackgroundWrites``).
BACKGROUND = BackgroundWrites()


def temporary_files(folder: Path) -> Iterator[Path]:
    """Temporary files of writes under way (or of a process killed while writing)."""
    try:
        yield from (Path(e.path) for e in os.scandir(folder) if e.name.endswith(TEMP_SUFFIX))
    except OSError:
        return
