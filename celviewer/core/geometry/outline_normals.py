"""Outline normals baked for engines: the mesh's averaged normals in a vertex attribute.

An engine's inverted-hull outline pushes each vertex out along its normal; where a hard edge
or a uv seam splits a vertex, the copies' normals differ and the hull cracks open. The fix
every toon pipeline uses is a second normal per vertex, the average of every face around
its position (welded across splits), stored where the outline shader reads it:

- ``tangent``: in ``TANGENT`` (xyz: the unit averaged normal in object space, w = 1), as Unity
  Toon Shader's and most Unity toon outlines' bakers write it. It replaces the tangents a
  normal map needs: a model that uses normal maps should take ``color`` or ``uv1``.
- ``color``: in ``COLOR_0``, encoded to 0..1 (``n * 0.5 + 0.5``, alpha 1); it replaces the
  vertex colours.
- ``uv1``: in ``TEXCOORD_1``, a second uv set: glTF uvs have two components, so the unit
  normal is octahedron-encoded (``octahedron_encode``, -1..1; ``octahedron_decode`` inverts
  it).

Faces are weighted by their area, as the renderer's own smooth normals are.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from celviewer.core.geometry.weld import weld_positions

OutlineNormals = Literal["tangent", "color", "uv1"]
#: The glTF attribute each convention writes.
ATTRIBUTES: dict[str, str] = {"tangent": "TANGENT", "color": "COLOR_0", "uv1": "TEXCOORD_1"}


def averaged_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(V, 3) float32 unit normals: each vertex gets the area-weighted mean of the normals of
    every face around its position, vertices at bit-identical positions alike."""
    positions = np.asarray(positions, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    welded, count, _ = weld_positions(positions)
    welded = np.asarray(welded, dtype=np.int64)
    corners = positions.take(faces, axis=0)
    # the cross product is twice the area along the normal: an area-weighted sum
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    total = np.zeros((int(count), 3))
    for corner in range(3):
        np.add.at(total, welded.take(faces[:, corner]), cross)
    per_vertex = total.take(welded, axis=0)
    length = np.linalg.norm(per_vertex, axis=1, keepdims=True)
    fallback = np.array([0.0, 1.0, 0.0])  # a vertex of no face with area
    unit = np.where(length > 1e-30, per_vertex / np.where(length > 0, length, 1.0), fallback)
    return np.ascontiguousarray(unit, dtype=np.float32)


def octahedron_encode(normals: np.ndarray) -> np.ndarray:
    """Unit vectors (N, 3) to (N, 2) in -1..1 (the octahedral map)."""
    n = np.asarray(normals, dtype=np.float64)
    n = n / np.maximum(np.abs(n).sum(axis=1, keepdims=True), 1e-30)
    xy = n[:, :2].copy()
    lower = n[:, 2] < 0
    folded = (1.0 - np.abs(xy[:, ::-1])) * np.where(xy >= 0, 1.0, -1.0)
    xy[lower] = folded[lower]
    encoded: np.ndarray = xy.astype(np.float32)
    return encoded


def octahedron_decode(encoded: np.ndarray) -> np.ndarray:
    """``octahedron_encode``'s inverse: (N, 2) to unit vectors (N, 3)."""
    e = np.asarray(encoded, dtype=np.float64)
    z = 1.0 - np.abs(e).sum(axis=1)
    xy = e.copy()
    lower = z < 0
    xy[lower] = ((1.0 - np.abs(e[:, ::-1])) * np.where(e >= 0, 1.0, -1.0))[lower]
    n = np.column_stack([xy, z])
    result: np.ndarray = (n / np.linalg.norm(n, axis=1, keepdims=True)).astype(np.float32)
    return result


def bake_outline_normals(positions: np.ndarray, faces: np.ndarray,
                         convention: OutlineNormals) -> tuple[str, np.ndarray]:
    """The glTF attribute name and its (V, K) float32 values for ``convention``."""
    normals = averaged_normals(positions, faces)
    if convention == "tangent":
        values = np.column_stack([normals, np.ones(len(normals), dtype=np.float32)])
    elif convention == "color":
        values = np.column_stack([normals * 0.5 + 0.5, np.ones(len(normals), dtype=np.float32)])
    elif convention == "uv1":
        values = octahedron_encode(normals)
    else:
        raise ValueError(f"no outline-normal convention {convention!r}: tangent, color or uv1")
    return ATTRIBUTES[convention], np.ascontiguousarray(values, dtype=np.float32)
