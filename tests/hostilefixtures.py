"""The files of the hostile-input table (tests/core/io/test_hostile_inputs.py): small
meshes of every format written byte by byte, files that never end (FIFOs, sparse files,
links), and the ``Case`` row each one is described by."""

from __future__ import annotations

import base64
import io
import json
import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from PIL import Image

# --- building blocks ---------------------------------------------------------------------------

TRIANGLE = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n"
OBJ_WITH_UVS = OBJ.replace("f 1 2 3\nf 2 4 3\n", "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                           "f 1/1 2/2 3/3\nf 2/2 4/4 3/3\n")
PLY_HEADER = ("ply\nformat {fmt} 1.0\nelement vertex {vertices}\nproperty float x\n"
              "property float y\nproperty float z\nelement face {faces}\n"
              "property list uchar int vertex_indices\nend_header\n")


def ply_binary(vertices: list[list[float]], faces: list[list[int]],
               announced: tuple[int, int] | None = None) -> bytes:
    counts = announced or (len(vertices), len(faces))
    body = np.asarray(vertices, "<f4").tobytes()
    for face in faces:
        body += bytes([len(face)]) + np.asarray(face, "<i4").tobytes()
    header = PLY_HEADER.format(fmt="binary_little_endian", vertices=counts[0], faces=counts[1])
    return header.encode() + body


def ply_ascii(vertices: list[list[float]], faces: list[list[int]]) -> str:
    rows = [" ".join(map(str, v)) for v in vertices]
    rows += [" ".join(map(str, [len(f), *f])) for f in faces]
    return (PLY_HEADER.format(fmt="ascii", vertices=len(vertices), faces=len(faces))
            + "\n".join(rows) + "\n")


def stl_binary(triangles: np.ndarray, announced: int | None = None) -> bytes:
    triangles = np.asarray(triangles, "<f4").reshape(-1, 3, 3)
    count = len(triangles) if announced is None else announced
    rows = b"".join(b"\0" * 12 + t.tobytes() + b"\0\0" for t in triangles)
    return b"binary stl".ljust(80, b"\0") + struct.pack("<I", count) + rows


STL_ASCII = ("solid box\n" + "".join(
    "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
    "endfacet\n" for _ in range(4)) + "endsolid box\n")
OFF = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2\n"


def gltf_document(positions: list[list[float]] = TRIANGLE, indices: tuple[int, ...] = (0, 1, 2),
                  mode: int = 4) -> tuple[dict, bytes]:
    """A minimal glTF 2.0 document (one primitive) and its binary buffer."""
    position_bytes = np.asarray(positions, "<f4").tobytes()
    index_bytes = np.asarray(indices, "<u4").tobytes()
    document = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": mode}]}],
        "buffers": [{"byteLength": len(position_bytes) + len(index_bytes)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(position_bytes)},
            {"buffer": 0, "byteOffset": len(position_bytes), "byteLength": len(index_bytes)}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3"},
            {"bufferView": 1, "componentType": 5125, "count": len(indices), "type": "SCALAR"}],
    }
    return document, position_bytes + index_bytes


def textured_document(image: bytes | None = None, mime: str = "image/png",
                      **image_fields: object) -> tuple[dict, bytes]:
    """A triangle with UVs and a base-colour texture: ``image``'s bytes in the buffer, or
    the image entry ``image_fields`` (a ``uri``) when there are none."""
    document, blob = gltf_document()
    uv_bytes = np.asarray([[0, 0], [1, 0], [0, 1]], "<f4").tobytes()
    views = document["bufferViews"]
    views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(uv_bytes)})
    document["accessors"].append({"bufferView": 2, "componentType": 5126, "count": 3,
                                  "type": "VEC2"})
    blob += uv_bytes
    if image is not None:
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(image)})
        blob += image
        image_fields = {"bufferView": 3, "mimeType": mime}
    document["buffers"][0]["byteLength"] = len(blob)
    document["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 2
    document["meshes"][0]["primitives"][0]["material"] = 0
    document["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    document["textures"] = [{"source": 0}]
    document["images"] = [image_fields]
    return document, blob


def textured_glb(image: bytes, mime: str = "image/png") -> bytes:
    """A GLB whose triangle has UVs and a base-colour texture embedded as ``image``."""
    return glb(*textured_document(image, mime))


def textured_gltf(**image_fields: object) -> str:
    """A .gltf (its buffer a data URI) whose texture is the image entry ``image_fields``."""
    document, blob = textured_document(None, **image_fields)
    document["buffers"][0]["uri"] = ("data:application/octet-stream;base64,"
                                     + base64.b64encode(blob).decode())
    return json.dumps(document)


def glb(document: dict, blob: bytes, *, version: int = 2, total: int | None = None,
        json_length: int | None = None, json_bytes: bytes | None = None) -> bytes:
    text = json_bytes if json_bytes is not None else json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    blob += b"\0" * (-len(blob) % 4)
    body = (struct.pack("<II", len(text) if json_length is None else json_length, 0x4E4F534A)
            + text + struct.pack("<II", len(blob), 0x004E4942) + blob)
    return struct.pack("<III", 0x46546C67, version, 12 + len(body) if total is None else total) \
        + body


def good_glb() -> bytes:
    return glb(*gltf_document())


def gltf_with_buffer_uri(uri: str) -> str:
    document, _ = gltf_document()
    document["buffers"][0]["uri"] = uri
    return json.dumps(document)


def edited_glb(edit: Callable[[dict], None]) -> bytes:
    document, blob = gltf_document()
    edit(document)
    return glb(document, blob)


def chunk(kind: bytes, body: bytes) -> bytes:
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


def png_header_only(width: int, height: int) -> bytes:
    """A PNG that claims ``width x height`` but holds no pixels: a decompression bomb's
    header, costing nothing to make. Refusing it by its size (rather than failing to decode
    it) shows the size was checked before decoding."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b""))
            + chunk(b"IEND", b""))


def small_png() -> bytes:
    buffer = io.BytesIO()
    Image.new("RGB", (4, 4), (200, 30, 30)).save(buffer, format="PNG")
    return buffer.getvalue()


def session(**content: object) -> str:
    return json.dumps({"format": "celviewer-session", "version": 1, **content})


@dataclass(frozen=True)
class Fifo:
    """A named pipe in place of a file: opening it for reading would wait for a writer."""


@dataclass(frozen=True)
class Sparse:
    """A sparse file of ``size`` bytes that starts with ``head``: its stated size costs no
    disk, and reading it through would take as long as that size says."""

    size: int
    head: bytes = b""


@dataclass(frozen=True)
class Link:
    """A symbolic link to ``target`` (``/dev/zero``: a file that never ends)."""

    target: str


def glb_cut_in_binary_header() -> bytes:
    """A GLB whose length fields agree with the file, cut inside its binary chunk's header."""
    whole = good_glb()
    json_length = int.from_bytes(whole[12:16], "little")
    cut = whole[:20 + json_length + 3]
    return cut[:8] + struct.pack("<I", len(cut)) + cut[12:]


def glb_dataless_accessor(count: int) -> bytes:
    """A GLB whose POSITION accessor declares ``count`` elements and has no buffer view."""
    def edit(document: dict) -> None:
        document["accessors"][0] = {"componentType": 5126, "count": count, "type": "VEC3"}
    return edited_glb(edit)


def look(**content: object) -> str:
    return json.dumps({"format": "celviewer-look", "version": 1, **content})


# --- the corpus --------------------------------------------------------------------------------

Kind = Literal["mesh", "texture", "ramp", "session", "look"]
Files = dict[str, "bytes | str | Fifo | Sparse | Link"]


@dataclass(frozen=True)
class Case:
    id: str
    kind: Kind
    #: file name -> content; the first file is the one that is opened
    files: Files
    fragment: str
    outcome: Literal["error", "warning"] = "error"


def given(name: str, content: bytes | str | Fifo | Sparse | Link,
           **others: bytes | str | Fifo | Sparse | Link) -> Files:
    return {name: content, **{key.replace("__", "/").replace("_dot_", "."): value
                              for key, value in others.items()}}
