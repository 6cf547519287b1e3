"""A small cache of what is derived from a mesh at a cost (today: its intersection lines),
keyed by the mesh's content and the settings the result depends on.

The prepared-mesh cache of the performance issue does not exist yet; when it does, it plugs
in here (``use_cache``) and keeps results on disk across runs. Until then the default keeps
the last few results in memory, so reloading a file (``--watch``, Open again) or rendering
it again in one process does not search its triangles twice.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from typing import Protocol

import numpy as np

Arrays = tuple[np.ndarray, ...]


class DerivedCache(Protocol):
    """Where derived arrays are kept by key (``derived_key``)."""

    def get(self, key: str) -> Arrays | None: ...

    def put(self, key: str, arrays: Arrays) -> None: ...


class MemoryCache:
    """The last ``limit`` results in memory (thread-safe: the window derives on a thread)."""

    def __init__(self, limit: int = 4) -> None:
        self.limit = limit
        self._kept: OrderedDict[str, Arrays] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: str) -> Arrays | None:
        with self._lock:
            found = self._kept.get(key)
            if found is not None:
                self._kept.move_to_end(key)
            return found

    def put(self, key: str, arrays: Arrays) -> None:
        with self._lock:
            self._kept[key] = arrays
            self._kept.move_to_end(key)
            while len(self._kept) > self.limit:
                self._kept.popitem(last=False)


_cache: DerivedCache = MemoryCache()


def use_cache(cache: DerivedCache) -> DerivedCache:
    """Make ``cache`` the one derived results go to; returns the one it replaces."""
    global _cache
    previous, _cache = _cache, cache
    return previous


def derived_cache() -> DerivedCache:
    return _cache


def derived_key(what: str, arrays: tuple[np.ndarray, ...], *settings: object) -> str:
    """A key for ``what`` computed from ``arrays`` (their bytes, shapes and types) with
    ``settings``: equal meshes give equal keys, whatever their file or name."""
    digest = hashlib.blake2b(digest_size=20)
    digest.update(what.encode())
    for array in arrays:
        contiguous = np.ascontiguousarray(array)
        digest.update(f"{contiguous.dtype.str}{contiguous.shape}".encode())
        digest.update(contiguous.tobytes())
    digest.update(repr(settings).encode())
    return f"{what}-{digest.hexdigest()}"
