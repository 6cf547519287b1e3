"""STL, text and binary."""

from __future__ import annotations

from pathlib import Path

from celviewer.core.errors import MeshLoadError
from celviewer.core.io.format import Format
from celviewer.core.io.preflight import (
    HEAD_BYTES,
    check_text_body,
    count_text,
    size_text,
    tail,
)
from celviewer.core.io.scene import Loaded, read_with_trimesh

LABEL = "an STL file"


def binary_stl_problem(head: bytes, size: int) -> str | None:
    """Why a file of ``size`` bytes starting with ``head`` is not a complete binary STL, if it
    is not: shorter than the header, or than the triangles the header announces."""
    if size < 84 or len(head) < 84:
        return (f"is not a complete STL file; it is {size} bytes, shorter than the 84-byte "
                "header of a binary STL")
    count = int.from_bytes(head[80:84], "little")
    expected = 84 + 50 * count
    if size < expected:
        return (f"is not a complete STL file; its header announces {count_text(count)} "
                f"triangles ({size_text(expected)}) but the file is {size_text(size)}")
    return None


def _file_problem(path: Path) -> str | None:
    """``binary_stl_problem`` of a file on disk (when trimesh could not decode it as text)."""
    try:
        size = path.stat().st_size
        with path.open("rb") as handle:
            head = handle.read(84)
    except OSError:
        return None
    return binary_stl_problem(head, size)


def _read_stl(path: Path) -> Loaded:
    """STL through trimesh. A binary STL with bytes after its last triangle (some exporters pad
    it) is valid, but trimesh then takes it for text: it is handed over without them, and a
    warning says how many were ignored."""
    size = path.stat().st_size
    with path.open("rb") as handle:
        head = handle.read(84)
    expected = 84 + 50 * int.from_bytes(head[80:84], "little") if len(head) == 84 else size
    if size <= expected or _text_like(head):
        return read_with_trimesh(path, "stl", label=LABEL, binary_problem=_file_problem)
    with path.open("rb") as handle:
        data = handle.read(expected)
    loaded = read_with_trimesh(path, "stl", label=LABEL, binary_problem=_file_problem,
                               data=data)
    extra = size - expected
    loaded.warnings.append(f"{path.name}: has {extra} byte{'s' if extra != 1 else ''} after "
                           "its last triangle, which were ignored.")
    return loaded


def _text_like(head: bytes) -> bool:
    return b"\0" not in head and head.lstrip()[:5].lower() == b"solid"


def check_stl(name: str, path: Path, head: bytes, size: int) -> str:
    """A text STL must end with 'endsolid'; a binary one must hold the triangles its
    header announces. Returns the variant, "ascii" or "binary"."""
    text_like = _text_like(head[:HEAD_BYTES])
    if text_like and (size < 84 or 84 + 50 * int.from_bytes(head[80:84], "little") != size):
        check_text_body(name, path, size, "a text STL file")
        # whitespace after 'endsolid' (padding) is allowed: up to 64 MB of it is skipped
        if b"endsolid" not in tail(path, skip_space=64 << 20).lower():
            raise MeshLoadError(name, "is truncated; the text STL file does not end with "
                                "an 'endsolid' line")
        return "ascii"
    problem = binary_stl_problem(head, size)
    if problem:
        raise MeshLoadError(name, problem)
    return "binary"


# measured: binary 9.2 and 10.4, text 6.5
FORMAT = Format(".stl", LABEL, _read_stl, check_stl, {"binary": 12.0, "ascii": 8.0})
