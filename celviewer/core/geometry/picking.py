"""Which triangle a ray meets first: the face under the pointer (Alt+click finds a material).

Moeller-Trumbore over every face at once, in blocks so that a mesh of millions of faces
needs a bounded amount of memory; a click costs a few milliseconds for 100k faces, so no
acceleration structure is kept."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from celviewer.core.meshdata import Material, SourceMesh

#: Faces tested per block.
_BLOCK = 1 << 18


def first_face(positions: np.ndarray, faces: np.ndarray, origin: np.ndarray,
               direction: np.ndarray) -> int | None:
    """The index of the face the ray ``origin + t * direction`` (t > 0) meets first, either
    side facing; None where it meets none."""
    origin = np.asarray(origin, dtype=np.float64)
    direction = np.asarray(direction, dtype=np.float64)
    best, best_t = None, np.inf
    for start in range(0, len(faces), _BLOCK):
        block = faces[start:start + _BLOCK]
        a = positions[block[:, 0]].astype(np.float64)
        edge1 = positions[block[:, 1]] - a
        edge2 = positions[block[:, 2]] - a
        p = np.cross(direction, edge2)
        determinant = np.einsum("ij,ij->i", edge1, p)
        usable = np.abs(determinant) > 1e-12
        inverse = np.divide(1.0, determinant, out=np.zeros_like(determinant), where=usable)
        s = origin - a
        u = np.einsum("ij,ij->i", s, p) * inverse
        q = np.cross(s, edge1)
        v = (q @ direction) * inverse
        t = np.einsum("ij,ij->i", edge2, q) * inverse
        hit = usable & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0) & (t > 1e-9)
        if not hit.any():
            continue
        candidates = np.flatnonzero(hit)
        nearest = candidates[np.argmin(t[candidates])]
        if t[nearest] < best_t:
            best, best_t = start + int(nearest), float(t[nearest])
    return best


def face_material(source: SourceMesh, face: int) -> Material:
    """The material ``face`` of ``source`` is drawn with."""
    for material, first, count in source.spans():
        if first <= face < first + count:
            return material
    raise IndexError(f"face {face} is not in the mesh")
