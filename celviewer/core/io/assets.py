"""The files a mesh file brings with it, for the memory estimate made before parsing.

A .gltf names buffers and images by URI, an OBJ names MTL files that name textures, and a GLB
embeds images whose decoded size can be far above their compressed bytes (a 2 MB JPEG is
64 MB as RGBA). ``companion_bytes`` adds up what loading them costs: the bytes of each
external file and four bytes per pixel of each image (read from its header only). Only files
in the mesh's folder count, as only those are read (``scene.py``); missing ones count nothing.
"""

from __future__ import annotations

import io
import json
import re
from pathlib import Path
from typing import Any

from celviewer.core.io.references import find_inside
from celviewer.core.io.textures import MAX_IMAGE_FILE_BYTES, split_map_options

#: A material library is text of a few kilobytes; a larger one than this is refused unread
#: (``scene.py``), so it costs no memory.
MAX_MTL_BYTES = 16 << 20

#: Bytes held per decoded texture pixel while loading: the PIL image, the RGBA array and the
#: flipped copy uploaded to the GPU.
BYTES_PER_PIXEL = 12
_MTLLIB = re.compile(rb"^[ \t]*mtllib[ \t]+(.+?)[ \t]*\r?$", re.MULTILINE)
_MAPS = re.compile(r"^[ \t]*(map_kd|map_d)[ \t]+(.+?)[ \t]*$", re.MULTILINE | re.IGNORECASE)


def _inside(folder: Path, name: str) -> Path | None:
    """The regular file in ``folder`` that ``name`` means, as the reader finds it."""
    try:
        path = find_inside(folder, name)
        return path if path is not None and path.is_file() else None
    except (OSError, ValueError, RuntimeError):  # RuntimeError: a loop of links (the reader
        return None  # says so)


def _pixels(data: bytes | Path) -> int:
    try:
        from PIL import Image

        source: io.BytesIO | Path = io.BytesIO(data) if isinstance(data, bytes) else data
        with Image.open(source) as image:
            width, height = image.size
        return width * height
    except Exception:
        return 0


def companion_bytes(path: Path, suffix: str, head: bytes) -> int:
    """Bytes loading ``path`` needs beyond the file itself (see the module docstring)."""
    try:
        if suffix == ".obj":
            return _obj(path, head)
        if suffix == ".gltf":
            if path.stat().st_size > 64 << 20:
                return 0  # too large to parse twice; the file's own size is counted
            return _gltf(path, json.loads(path.read_bytes().decode("utf-8-sig")), None)
        if suffix in (".glb", ".vrm"):
            return _glb(path)
    except (OSError, ValueError, TypeError, AttributeError, KeyError, IndexError,
            RecursionError, RuntimeError):
        return 0
    return 0


def _obj(path: Path, head: bytes) -> int:
    total = 0
    for match in _MTLLIB.finditer(head):
        for name in match.group(1).decode("latin-1").split():
            mtl = _inside(path.parent, name)
            if mtl is None:
                continue
            size = mtl.stat().st_size
            if size > MAX_MTL_BYTES:
                continue  # refused unread (scene.py): it costs nothing
            total += size
            with mtl.open("rb") as handle:  # the head only, whatever the file holds
                text = handle.read(1 << 22).decode("latin-1")
            for _, rest in _MAPS.findall(text):
                image = _inside(mtl.parent, split_map_options(rest)[0])
                if image is not None and image.stat().st_size <= MAX_IMAGE_FILE_BYTES:
                    total += image.stat().st_size + BYTES_PER_PIXEL * _pixels(image)
    return total


def _gltf(path: Path, document: dict[str, Any], binary: int | None) -> int:
    """``binary``: where a GLB's binary chunk starts in the file (its embedded images)."""
    total = 0
    for buffer in document.get("buffers", []):
        uri = buffer.get("uri")
        if isinstance(uri, str) and not uri.startswith("data:"):
            found = _inside(path.parent, uri)
            total += found.stat().st_size if found is not None else 0
    views = document.get("bufferViews", [])
    for image in document.get("images", []):
        uri = image.get("uri")
        if isinstance(uri, str) and not uri.startswith("data:"):
            found = _inside(path.parent, uri)
            if found is not None:
                total += found.stat().st_size + BYTES_PER_PIXEL * _pixels(found)
        elif binary is not None and "bufferView" in image:
            view = views[image["bufferView"]]
            with path.open("rb") as handle:  # the header is in the first bytes of an image
                handle.seek(binary + int(view.get("byteOffset", 0)))
                total += BYTES_PER_PIXEL * _pixels(handle.read(min(int(view["byteLength"]),
                                                                   1 << 16)))
    return total


def _glb(path: Path) -> int:
    with path.open("rb") as handle:
        header = handle.read(20)
        length = int.from_bytes(header[12:16], "little")
        document = json.loads(handle.read(length))
    return _gltf(path, document, 20 + length + 8)
