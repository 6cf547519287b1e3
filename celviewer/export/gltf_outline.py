"""Baked outline normals in glTF: the attribute an engine's inverted-hull outline reads.

``add_vertex_attribute`` appends one float attribute to a glTF document being written (a
buffer view and an accessor in the document's single binary buffer, named in a primitive's
``attributes``); the glTF writer of the look-export issue calls it with the result of
``core.geometry.outline_normals.bake_outline_normals``. ``outline_normals_glb`` writes a
mesh alone (positions in the file's units, normals, faces) with the baked attribute, which
is what the tests read back.
"""

from __future__ import annotations

import json
import struct
from typing import Any

import numpy as np

from celviewer.core.geometry.outline_normals import OutlineNormals, bake_outline_normals
from celviewer.core.meshdata import RenderMesh

_FLOAT, _UINT32 = 5126, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}


def _append(document: dict[str, Any], binary: bytearray, data: np.ndarray, target: int,
            component: int, kind: str, bounds: bool = False) -> int:
    """One accessor over ``data`` appended to the document's buffer; its index."""
    while len(binary) % 4:
        binary.append(0)
    raw = np.ascontiguousarray(data).tobytes()
    views = document.setdefault("bufferViews", [])
    views.append({"buffer": 0, "byteOffset": len(binary), "byteLength": len(raw),
                  "target": target})
    binary.extend(raw)
    accessor: dict[str, Any] = {"bufferView": len(views) - 1, "componentType": component,
                                "count": len(data), "type": kind}
    if bounds:
        accessor["min"] = [float(v) for v in data.min(axis=0)]
        accessor["max"] = [float(v) for v in data.max(axis=0)]
    accessors = document.setdefault("accessors", [])
    accessors.append(accessor)
    return len(accessors) - 1


def add_vertex_attribute(document: dict[str, Any], binary: bytearray,
                         primitive: dict[str, Any], name: str, values: np.ndarray) -> None:
    """Write (V, K) float ``values`` as attribute ``name`` of ``primitive``."""
    values = np.asarray(values, dtype=np.float32)
    primitive.setdefault("attributes", {})[name] = _append(
        document, binary, values, _ARRAY_BUFFER, _FLOAT, _TYPES[values.shape[1]])


def outline_normals_glb(mesh: RenderMesh, convention: OutlineNormals) -> bytes:
    """A binary glTF of ``mesh`` with its averaged normals baked by ``convention``."""
    source = mesh.source
    positions = (np.asarray(mesh.positions, dtype=np.float64) / source.scale
                 + np.asarray(source.center, dtype=np.float64)).astype(np.float32)
    document: dict[str, Any] = {"asset": {"version": "2.0", "generator": "celviewer"},
                                "scene": 0, "scenes": [{"nodes": [0]}],
                                "nodes": [{"mesh": 0, "name": mesh.name}]}
    binary = bytearray()
    primitive: dict[str, Any] = {"attributes": {}}
    primitive["attributes"]["POSITION"] = _append(document, binary, positions, _ARRAY_BUFFER,
                                                  _FLOAT, "VEC3", bounds=True)
    primitive["attributes"]["NORMAL"] = _append(
        document, binary, np.asarray(mesh.normals, dtype=np.float32), _ARRAY_BUFFER, _FLOAT,
        "VEC3")
    name, values = bake_outline_normals(mesh.positions, mesh.faces, convention)
    add_vertex_attribute(document, binary, primitive, name, values)
    primitive["indices"] = _append(document, binary,
                                   np.asarray(mesh.faces, dtype=np.uint32).ravel(),
                                   _ELEMENT_ARRAY_BUFFER, _UINT32, "SCALAR")
    document["meshes"] = [{"primitives": [primitive], "name": mesh.name}]
    while len(binary) % 4:
        binary.append(0)
    document["buffers"] = [{"byteLength": len(binary)}]
    text = json.dumps(document, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    return b"".join([struct.pack("<4sII", b"glTF", 2, total),
                     struct.pack("<I4s", len(text), b"JSON"), text,
                     struct.pack("<I4s", len(binary), b"BIN\0"), bytes(binary)])
