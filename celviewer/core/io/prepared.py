"""Prepared meshes: a file read, turned and built once, read back from the cache after that.

``load_prepared`` is ``load_mesh`` through the cache of derived arrays (``core/cache.py``). The
key of a prepared mesh is everything its arrays are made from: the content hash (XXH3-128,
``core/io/inputs.py``) of the mesh file's bytes and its name (the warnings name it), the user's
texture's hash, the crease angle and up axis, and the version of the code that reads and
builds (a hash of its source) and of the libraries it reads with. The entry also lists every
other file the read took (an MTL, a texture, a glTF buffer, each with its hash) and every one
it looked for and missed: it is used only while those still hold. On a hit nothing is parsed or
built and trimesh is not even imported: the arrays come back as they were stored.

Meshes are stored field by field from their dataclasses (``pack``), so a field added to
``SourceMesh``, ``RenderMesh`` or ``Material`` is kept without a change here; a field of a
type this module does not know makes the mesh uncacheable (stored never, built always)
rather than cached without it. Arrays shared between fields (the render mesh's positions and
its source's) stay shared.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib.metadata
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.cache import BACKGROUND, ArrayCache, CacheEntry, code_version, entry_key
from celviewer.core.errors import MeshLoadError
from celviewer.core.io.inputs import file_hash, inputs_hold, recording_inputs
from celviewer.core.meshdata import Material, RenderMesh, SourceMesh

#: Bump when the way meshes are packed or their files hashed changes (2: XXH3, not SHA-256).
FORMAT = 2
#: The code whose output an entry holds; any change to its source makes new keys.
PREPARATION_CODE = ("celviewer.core.io", "celviewer.core.geometry", "celviewer.core.meshdata",
                    "celviewer.core.shading.outline", "celviewer.core.cache",
                    "celviewer.options")
#: The libraries whose reading is part of what an entry holds.
LIBRARIES = ("numpy", "trimesh", "pillow", "scipy", "meshoptimizer")
_CLASSES: dict[str, type[Any]] = {"SourceMesh": SourceMesh, "RenderMesh": RenderMesh,
                                  "Material": Material}


@functools.cache
def _library_versions() -> tuple[str, ...]:
    versions = []
    for name in LIBRARIES:
        try:
            versions.append(f"{name} {importlib.metadata.version(name)}")
        except importlib.metadata.PackageNotFoundError:
            versions.append(f"{name} -")
    return tuple(versions)


@dataclasses.dataclass(frozen=True)
class MeshKey:
    """A prepared mesh's key, and the mesh file's (size, mtime, inode) when it was hashed: a
    file that changes while it is read is not stored under the hash of what it was."""

    text: str
    stat: tuple[int, int, int]


def _stat(path: str | os.PathLike[str]) -> tuple[int, int, int] | None:
    try:
        info = os.stat(path)
    except (OSError, ValueError):
        return None
    return info.st_size, info.st_mtime_ns, info.st_ino


def mesh_key(path: str | os.PathLike[str], texture: str | os.PathLike[str] | None = None,
             crease_angle: float = 60.0, up: str = "+y") -> MeshKey | None:
    """The key of ``load_prepared``'s entry, or None when the files cannot be hashed (the
    read then says what is wrong with them)."""
    stat = _stat(path)
    digest = file_hash(path) if stat is not None else None
    if stat is None or digest is None:
        return None
    texture_digest = None
    if texture is not None and str(texture).strip():
        texture_digest = file_hash(texture)
        if texture_digest is None:
            return None
    text = entry_key("prepared mesh", FORMAT, code_version(*PREPARATION_CODE),
                     _library_versions(), Path(path).name, digest, texture_digest,
                     float(crease_angle), up)
    return MeshKey(text, stat)


def copy_key(mesh: RenderMesh, kind: str, triangles: int) -> str | None:
    """The key of a simplified copy of ``mesh`` (``kind``: how it was made) at ``triangles``."""
    if mesh.cache_key is None:
        return None
    return entry_key("copy", mesh.cache_key, kind, int(triangles))


class _Packer:
    """Arrays by name, each array object once."""

    def __init__(self) -> None:
        self.arrays: dict[str, np.ndarray] = {}
        self._names: dict[int, str] = {}

    def add(self, array: np.ndarray) -> str:
        name = self._names.get(id(array))
        if name is None:
            name = self._names[id(array)] = str(len(self.arrays))
            self.arrays[name] = array
        return name


def _encode(value: Any, packer: _Packer) -> Any:
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, np.ndarray):
        return {"@a": packer.add(value)}
    if isinstance(value, np.generic):
        return {"@n": [np.dtype(value.dtype).str, value.item()]}
    if isinstance(value, tuple):
        return {"@t": [_encode(v, packer) for v in value]}
    if isinstance(value, list):
        return [_encode(v, packer) for v in value]
    if isinstance(value, dict):  # items listed at once: another thread may add to it
        return {"@d": [[_encode(k, packer), _encode(v, packer)] for k, v in list(value.items())]}
    kind = type(value).__name__
    if dataclasses.is_dataclass(value) and _CLASSES.get(kind) is type(value):
        return {"@c": kind, "f": {f.name: _encode(getattr(value, f.name), packer)
                                  for f in dataclasses.fields(value)}}
    raise TypeError(f"a prepared mesh cannot keep a {kind}")


def _decode(value: Any, arrays: dict[str, np.ndarray]) -> Any:
    if isinstance(value, list):
        return [_decode(v, arrays) for v in value]
    if not isinstance(value, dict):
        return value
    if "@a" in value:
        return arrays[value["@a"]]
    if "@n" in value:
        dtype, number = value["@n"]
        return np.dtype(dtype).type(number)
    if "@t" in value:
        return tuple(_decode(v, arrays) for v in value["@t"])
    if "@d" in value:
        return {_decode(k, arrays): _decode(v, arrays) for k, v in value["@d"]}
    cls = _CLASSES[value["@c"]]
    return cls(**{name: _decode(v, arrays) for name, v in value["f"].items()})


def pack(mesh: RenderMesh) -> tuple[dict[str, np.ndarray], Any]:
    """``mesh`` (with its source and materials) as named arrays and JSON; TypeError when it
    holds something that cannot be kept."""
    packer = _Packer()
    return packer.arrays, _encode(mesh, packer)


def unpack(arrays: dict[str, np.ndarray], packed: Any) -> RenderMesh:
    """The mesh ``pack`` made; KeyError, TypeError or ValueError for anything else."""
    mesh = _decode(packed, arrays)
    if not isinstance(mesh, RenderMesh) or not isinstance(mesh.source, SourceMesh):
        raise TypeError("not a prepared mesh")
    return mesh


def cached_mesh(cache: ArrayCache, key: str, path: str | os.PathLike[str] | None = None
                ) -> RenderMesh | None:
    """The mesh stored under ``key`` if its inputs still hold, named after ``path``."""
    found: list[RenderMesh] = []

    def accept(entry: CacheEntry) -> bool:
        if not inputs_hold(entry.meta.get("inputs", [])):
            return False
        try:
            found.append(unpack(entry.arrays, entry.meta.get("mesh")))
        except (KeyError, TypeError, ValueError, IndexError):
            return False
        return True

    if cache.load(key, accept) is None:
        return None
    mesh = found[0]
    mesh.cache_key = key
    if path is not None:
        mesh.source.path = str(path)
        mesh.name = mesh.source.name = Path(path).name or str(path)
    return mesh


def store_mesh(cache: ArrayCache, key: str, mesh: RenderMesh,
               inputs: list[list[str | None]] | None = None, *, background: bool = False) -> None:
    """Keep ``mesh`` under ``key`` (on a thread of its own with ``background``: wait for it
    with ``core.cache.BACKGROUND.wait()``); a mesh that cannot be packed is not kept."""
    try:
        arrays, packed = pack(mesh)
    except TypeError:
        return
    meta = {"mesh": packed, "inputs": inputs or []}
    if background:
        BACKGROUND.submit(lambda: cache.store(key, arrays, meta))
    else:
        cache.store(key, arrays, meta)


def read_source(path: str | os.PathLike[str], texture: str | os.PathLike[str] | None = None,
                up: str = "+y") -> tuple[SourceMesh, list[list[str | None]]]:
    """The file read and turned for ``up``, and the inputs the read took (to store with it)."""
    from celviewer.core.geometry.orient import orient
    from celviewer.core.io.reading import read_mesh

    with recording_inputs() as inputs:
        source = orient(read_mesh(path, texture), up)
    return source, inputs.as_list()


def claim(cache: ArrayCache | None, key: MeshKey | None, path: str | os.PathLike[str],
          mesh: RenderMesh) -> bool:
    """Give ``mesh``, read from ``path``, its key (``RenderMesh.cache_key``), unless the file
    changed since it was hashed: then its content may not be the hash's, and nothing made
    from it is cached. Whether it was given."""
    if cache is None or key is None or _stat(path) != key.stat:
        return False
    mesh.cache_key = key.text
    return True


def keep(cache: ArrayCache | None, key: MeshKey | None, path: str | os.PathLike[str],
         mesh: RenderMesh, inputs: list[list[str | None]], *, background: bool = False) -> None:
    """``mesh``, read from ``path``, given its key and stored under it (see ``claim``)."""
    if claim(cache, key, path, mesh) and cache is not None and key is not None:
        store_mesh(cache, key.text, mesh, inputs, background=background)


def cached_copy(cache: ArrayCache | None, mesh: RenderMesh, kind: str, triangles: int,
                make: Callable[[], RenderMesh | None]) -> RenderMesh | None:
    """A simplified copy of ``mesh`` (``kind``, about ``triangles``): from the cache, or made
    by ``make`` and stored."""
    key = copy_key(mesh, kind, triangles) if cache is not None else None
    if cache is None or key is None:
        return make()
    found = cached_mesh(cache, key)
    if found is not None:
        return found
    copy = make()
    if copy is not None:
        copy.cache_key = key
        store_mesh(cache, key, copy)
    return copy


def load_prepared(path: str | os.PathLike[str], texture: str | os.PathLike[str] | None = None,
                  crease_angle: float = 60.0, up: str = "+y", cache: ArrayCache | None = None,
                  *, lines: tuple[str, ...] = ("boundary",), background: bool = False
                  ) -> RenderMesh:
    """``load_mesh`` with the edges of ``lines`` found (the line types drawn by default),
    through ``cache`` when one is given (module docstring). Raises ``MeshLoadError`` as
    ``load_mesh`` does; a cache that cannot be read or written only costs the build."""
    from celviewer.core.geometry import build_render_mesh
    from celviewer.core.geometry.lines import line_edges

    key = mesh_key(path, texture, crease_angle, up) if cache is not None else None
    if cache is not None and key is not None:
        found = cached_mesh(cache, key.text, path)
        if found is not None:
            return found
    try:
        source, inputs = read_source(path, texture, up)
        mesh = build_render_mesh(source, crease_angle)
        for kind in lines:
            line_edges(mesh, kind)
    except MemoryError:
        name = Path(path).name or str(path)
        raise MeshLoadError(name, "is too large to load into the memory available") from None
    keep(cache, key, path, mesh, inputs, background=background)
    return mesh
