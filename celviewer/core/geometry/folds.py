"""Fold-over triangles in scans, kept out of the silhouette test.

Scanned meshes (nefertiti's flat cap) hold small triangles folded over onto their own
neighbourhood: the winding is consistent, but the face points opposite to all three of its
neighbours. Drawn, it is a sliver that faces away inside a front-facing region, so the
silhouette shader puts a 3 px dash around it: the "dark speckles". The shading does not show
it (vertex normals average it away).

The outline's adjacency looks across such a flap instead: in each neighbour's row, the
vertex across the shared edge becomes the far vertex of one of the flap's other neighbours,
chosen so that the triangle it makes with the edge has the neighbour's facing, as the
surface beyond the flap has. Geometry, shading and every other edge are untouched.
"""

from __future__ import annotations

import numpy as np

#: A face whose three neighbours all meet it at more than this angle's cosine is a flap.
FOLD_COSINE = -0.5


def fold_faces(face_planes: np.ndarray, neighbours: np.ndarray) -> np.ndarray:
    """Faces whose three neighbours all point away from them (cosine below FOLD_COSINE)."""
    if not len(neighbours):
        return np.zeros(0, dtype=np.intp)
    normals = face_planes[:, :3]
    has = neighbours >= 0
    across = np.einsum("fj,fkj->fk", normals, normals.take(np.maximum(neighbours, 0), axis=0))
    return np.flatnonzero((has & (across < FOLD_COSINE)).all(axis=1))


def look_across_folds(positions: np.ndarray, faces: np.ndarray, adjacency: np.ndarray,
                      face_planes: np.ndarray, neighbours: np.ndarray) -> int:
    """Rewrite ``adjacency`` (F, 6) in place so that the neighbours of each flap look past it;
    returns how many slots changed."""
    flaps = fold_faces(face_planes, neighbours)
    if not len(flaps):
        return 0
    changed = 0
    normals = face_planes[:, :3]
    for flap in flaps:
        around = neighbours[flap]
        # the far vertex of each neighbour, seen from the flap (its adjacency slot)
        far = adjacency[flap, 1::2]
        for k in range(3):
            face = int(around[k])
            row = neighbours[face]
            slot = int(np.flatnonzero(row == flap)[0]) if (row == flap).any() else -1
            if slot < 0:
                continue
            a = positions[faces[face, slot]]
            b = positions[faces[face, (slot + 1) % 3]]
            for other in (far[(k + 1) % 3], far[(k + 2) % 3]):
                candidate = positions[other]
                # the triangle (b, a, x) across the edge must face as this face does
                if np.dot(np.cross(a - b, candidate - b), normals[face]) > 0:
                    adjacency[face, 2 * slot + 1] = other
                    changed += 1
                    break
    return changed
