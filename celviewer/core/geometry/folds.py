"""Folded and crumpled patches of scans, kept out of the silhouette test.

Scanned meshes (nefertiti's flat cap) hold tiny patches of one or two triangles that turn
against the surface around them although the winding is consistent:

- a *flap*: one triangle folded over onto its own neighbourhood, facing opposite to all three
  of its neighbours (every dihedral beyond 120 degrees);
- a *folded pair*: two triangles that agree with each other, folded over together along the
  four edges they share with the surface;
- a *crumple*: a sliver tilted more than 60 degrees against all three of its neighbours
  while those agree with one another (within about 25 degrees). Its vertices lie on a smooth
  surface, so the tilt is the scanner's noise magnified by the sliver's thinness.

Drawn, such a patch faces away inside a front-facing region (or toward the camera inside a
back-facing one), so the silhouette shader puts a 3 px outline around it: the "dark speckles".
The shading does not show it (vertex normals average it away).

The outline's adjacency looks across each patch instead (:func:`look_across_folds`): every
edge slot on the patch's border, seen from the surface, and every slot of the patch's own
faces, gets as its far vertex the vertex near the patch (on a face that touches one of the
patch's vertices, not on the patch) that makes the neighbour triangle agree best with the face
itself. Seen from the surface, that is the surface beyond the patch; seen from the patch, a
triangle of its own facing, so the patch never draws an edge. Geometry, shading and every
other edge are untouched.
"""

from __future__ import annotations

import numpy as np

#: A fold: faces that meet at more than 120 degrees (their normals' cosine below this).
FOLD_COSINE = -0.5
#: A crumple is tilted against each of its three neighbours by more than this many degrees...
CRUMPLE_TILT = 30.0
#: ...and by more than this many times the largest angle between two of those neighbours.
CRUMPLE_RATIO = 1.5
#: A neighbour triangle thinner than this share of its edge's length squared (twice its area
#: over the edge squared) is too close to edge-on for a facing decision; never chosen.
MIN_SHAPE = 0.05


def _cosines(normals: np.ndarray, neighbours: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(F, 3) cosines between each face and its neighbours (1 where there is none), and
    (F, 3) whether the neighbour exists."""
    has = neighbours >= 0
    across = np.einsum("fj,fkj->fk", normals, normals.take(np.maximum(neighbours, 0), axis=0))
    return np.where(has, across, 1.0), has


def fold_patches(face_planes: np.ndarray, neighbours: np.ndarray) -> list[np.ndarray]:
    """The flaps, folded pairs and crumples of a mesh (module docstring), each as an array
    of its one or two faces; faces with an open or unpaired edge are never part of one."""
    if not len(neighbours):
        return []
    normals = face_planes[:, :3]
    cosine, has = _cosines(normals, neighbours)
    closed = has.all(axis=1)
    folds = (cosine < FOLD_COSINE) & has
    fold_count = folds.sum(axis=1)
    flaps = np.flatnonzero(closed & (fold_count == 3))

    nearest = cosine.max(axis=1)
    candidates = np.flatnonzero(closed & (nearest < np.cos(np.radians(CRUMPLE_TILT)))
                                & (fold_count < 3))
    ring = normals.take(neighbours.take(candidates, axis=0), axis=0)  # (C, 3, 3)
    spread = np.minimum.reduce([np.einsum("cj,cj->c", ring[:, i], ring[:, j])
                                for i, j in ((0, 1), (1, 2), (2, 0))])
    tilt = np.degrees(np.arccos(np.clip(nearest.take(candidates), -1.0, 1.0)))
    crumples = candidates.compress(
        tilt > CRUMPLE_RATIO * np.degrees(np.arccos(np.clip(spread, -1.0, 1.0))))

    # a folded pair: two folds on each face, and the third edge joins the two faces
    twos = np.flatnonzero(closed & (fold_count == 2))
    partner = neighbours[twos, np.argmin(folds[twos], axis=1)]
    paired = (fold_count.take(partner) == 2) & closed.take(partner)
    back = neighbours.take(partner, axis=0)[np.arange(len(twos)),
                                            np.argmin(folds.take(partner, axis=0), axis=1)]
    keep = paired & (back == twos) & (twos < partner)
    pairs = np.stack([twos.compress(keep), partner.compress(keep)], axis=1)

    return ([np.array([face]) for face in flaps] + list(pairs)
            + [np.array([face]) for face in crumples])


def fold_faces(face_planes: np.ndarray, neighbours: np.ndarray) -> np.ndarray:
    """Every face of every patch :func:`fold_patches` finds, sorted."""
    patches = fold_patches(face_planes, neighbours)
    if not patches:
        return np.zeros(0, dtype=np.intp)
    return np.sort(np.concatenate(patches)).astype(np.intp)


def _faces_around(patch: np.ndarray, welded_faces: np.ndarray,
                  neighbours: np.ndarray) -> list[int]:
    """The faces that share a (welded) vertex with ``patch``, the patch's own faces left out:
    a walk over neighbours that stays on faces touching one of the patch's vertices."""
    corners = set(welded_faces[patch].ravel().tolist())
    inside = set(patch.tolist())
    found: list[int] = []
    seen = set(inside)
    todo = [int(g) for f in patch for g in neighbours[f] if g >= 0]
    while todo:
        face = todo.pop()
        if face in seen:
            continue
        seen.add(face)
        if not corners.intersection(welded_faces[face].tolist()):
            continue
        found.append(face)
        todo.extend(int(g) for g in neighbours[face] if g >= 0 and g not in seen)
    return found


def _best_far_vertex(positions: np.ndarray, a: np.ndarray, b: np.ndarray,
                     normal: np.ndarray, candidates: np.ndarray) -> int | None:
    """Of ``candidates`` (render-vertex ids), the x for which the neighbour triangle (b, a, x)
    across the face's edge a-b agrees best with the face's ``normal``; None when none agrees."""
    points = positions.take(candidates, axis=0).astype(np.float64)
    cross = np.cross(a - b, points - b)
    length = np.linalg.norm(cross, axis=1)
    edge = float(np.dot(b - a, b - a))
    score = np.where(length > MIN_SHAPE * edge, cross @ normal / np.maximum(length, 1e-30), -1.0)
    best = int(np.argmax(score))
    return int(candidates[best]) if score[best] > 0.0 else None


def look_across_folds(positions: np.ndarray, faces: np.ndarray, adjacency: np.ndarray,
                      face_planes: np.ndarray, neighbours: np.ndarray,
                      welded_faces: np.ndarray | None = None) -> int:
    """Rewrite ``adjacency`` (F, 6) in place so that the edges around and inside each patch
    look past it (module docstring); returns how many slots changed.

    ``welded_faces`` (F, 3): the faces over welded positions, so that vertices split at a
    crease or seam count as one; the render faces themselves by default."""
    patches = fold_patches(face_planes, neighbours)
    if not patches:
        return 0
    welded_of_corner = np.asarray(faces if welded_faces is None else welded_faces)
    # welded id -> render vertex ids at that position (a candidate is any one of them)
    render_of: dict[int, int] = {}
    normals = face_planes[:, :3].astype(np.float64)
    changed = 0
    for patch in patches:
        around = _faces_around(patch, welded_of_corner, neighbours)
        own = set(welded_of_corner[patch].ravel().tolist())
        for face in around:
            for corner in range(3):
                render_of.setdefault(int(welded_of_corner[face, corner]), int(faces[face, corner]))
        pool = sorted({int(welded_of_corner[f, c]) for f in around for c in range(3)} - own)
        # the slots to rewrite: the patch's own, and the surface's slots that face the patch
        slots: dict[tuple[int, int], None] = {}
        inside = set(patch.tolist())
        for f in patch:
            for k in range(3):
                slots[(int(f), k)] = None
                g = int(neighbours[f, k])
                if g not in inside:
                    for j in np.flatnonzero(neighbours[g] == f):
                        slots[(g, int(j))] = None
        for face, k in slots:
            edge = {int(welded_of_corner[face, k]), int(welded_of_corner[face, (k + 1) % 3])}
            ids = np.array([render_of[w] for w in pool if w not in edge], dtype=np.intp)
            if not len(ids):
                continue
            a = positions[faces[face, k]].astype(np.float64)
            b = positions[faces[face, (k + 1) % 3]].astype(np.float64)
            far = _best_far_vertex(positions, a, b, normals[face], ids)
            if far is not None and adjacency[face, 2 * k + 1] != far:
                adjacency[face, 2 * k + 1] = far
                changed += 1
    return changed
