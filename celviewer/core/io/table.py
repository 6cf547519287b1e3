"""The loader table: every mesh format celviewer reads, and the preflight check run on it.

Each format module declares its row (reader, header check, label, memory factor); this is the
one place that lists them.
"""

from __future__ import annotations

from pathlib import Path

from celviewer.core.io import gltf, obj, off, ply, stl
from celviewer.core.io.assets import companion_bytes
from celviewer.core.io.format import Format
from celviewer.core.io.preflight import check_content, check_memory

FORMATS: dict[str, Format] = {
    fmt.suffix: fmt for fmt in (obj.FORMAT, stl.FORMAT, ply.FORMAT, off.FORMAT, gltf.GLB, gltf.GLTF,
                                 gltf.VRM)
}

#: File extensions ``read_mesh`` understands (lower case, with the dot), for file dialogs.
SUPPORTED_EXTENSIONS: tuple[str, ...] = tuple(FORMATS)

_LABELS = {suffix: fmt.label for suffix, fmt in FORMATS.items()}


def check_mesh_file(path: Path, suffix: str, head: bytes, size: int) -> None:
    """Content, header and memory checks for a mesh file with extension ``suffix`` (lower case,
    in ``FORMATS``) whose first bytes are ``head``; raises ``MeshLoadError``."""
    name = path.name or str(path)
    check_content(name, suffix, head, size, _LABELS)
    fmt = FORMATS[suffix]
    variant = fmt.check(name, path, head, size)
    check_memory(name, size, fmt.memory[variant], companion_bytes(path, suffix, head))
