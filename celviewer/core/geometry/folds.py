"""Folded and crumpled patches of scans, kept out of the silhouette test.

Scanned meshes (nefertiti's flat cap) hold tiny patches of one or two triangles that turn
against the surface around them although the winding is consistent:

- a *flap*: one triangle folded over onto its own neighbourhood, facing opposite to all three
  of its neighbours (every dihedral beyond 120 degrees);
- a *folded pair*: two triangles that agree with each other, folded over together along the
  four edges they share with the surface;
- a *crumple*: one triangle tilted against each of its three neighbours by more than 30
  degrees and by more than 1.5 times the largest angle between two of those neighbours;
- a *crumpled pair*: two triangles folded along the edge they share (at any angle), each
  tilted so against its two other neighbours, measured against all four.

A triangle whose every edge lies in a nearly common plane (its neighbours agree) can only
stand out of that plane if it is a sliver: the tilt is the scanner's noise magnified by the
sliver's thinness (every crumple found in the test models is one), not relief an artist made.

Drawn, such a patch faces away inside a front-facing region (or toward the camera inside a
back-facing one), so the silhouette shader puts a 3 px outline around it: the "dark speckles".
The shading does not show it (vertex normals average it away).

The outline's adjacency looks across each patch instead (:func:`look_across_folds`): every
edge slot on the patch's border, seen from the surface, and every slot of a pair's two faces,
gets as its far vertex the vertex near the patch (a corner of a face within two edges of it,
not of the patch) that makes the neighbour triangle agree best with the face itself. Seen from
the surface, that is the surface beyond the patch; seen from a pair, a triangle of its own
facing, so the pair never draws an edge, not even along the one its two faces share. The patch
faces' planes become zero, so the outline's candidate test leaves the decision to the shader,
and crease lines leave their edges out (``core/geometry/lines.py``). Positions, faces,
shading and every other edge are untouched.
"""

from __future__ import annotations

import numpy as np

from celviewer.core.meshdata import RenderMesh

#: A fold: faces that meet at more than 120 degrees (their normals' cosine below this).
FOLD_COSINE = -0.5
#: A crumple is tilted against each of its three neighbours by more than this many degrees...
CRUMPLE_TILT = 30.0
#: ...and by more than this many times the largest angle between two of those neighbours.
CRUMPLE_RATIO = 1.5
#: A neighbour triangle thinner than this share of its edge's length squared (twice its area
#: over the edge squared) is too close to edge-on for a facing decision; never chosen.
MIN_SHAPE = 0.05


def _cosines(normals: np.ndarray, neighbours: np.ndarray) -> np.ndarray:
    """(F, 3) cosines between each face and its neighbours; 1 where there is none, so that a
    face with an open or unpaired edge never counts as turned against all its neighbours.

    Column by column into buffers made once (the same sums, in the same order, as one einsum
    over the (F, 3, 3) gathered neighbour normals, without making that array: 0.11 s against
    0.18 s at 1.3M, and a third of the memory)."""
    across = np.empty(neighbours.shape, dtype=normals.dtype)
    columns = [np.ascontiguousarray(normals[:, c]) for c in range(3)]
    dot = np.empty(len(neighbours), dtype=normals.dtype)
    gathered = np.empty_like(dot)
    for k in range(3):
        other = np.maximum(neighbours[:, k], 0)
        np.take(columns[0], other, out=gathered)
        np.multiply(columns[0], gathered, out=dot)
        for c in (1, 2):
            np.take(columns[c], other, out=gathered)
            gathered *= columns[c]
            dot += gathered
        across[:, k] = dot
    across[neighbours < 0] = 1.0
    return across


def fold_patches(face_planes: np.ndarray, neighbours: np.ndarray) -> list[np.ndarray]:
    """The flaps, folded pairs, crumples and crumpled pairs of a mesh (module docstring), each
    as an array of its one or two faces; faces with an open or unpaired edge are never part of
    one, nor is a face part of two."""
    if not len(neighbours):
        return []
    cosine = _cosines(face_planes[:, :3], neighbours)
    folds = cosine < FOLD_COSINE
    # column by column: numpy's reductions over a last axis of three are slow
    fold_count = folds[:, 0].view(np.uint8) + folds[:, 1].view(np.uint8) \
        + folds[:, 2].view(np.uint8)
    flaps = np.flatnonzero(fold_count == 3)

    # a folded pair: two folds on each face, and the third edge joins the two faces
    twos = np.flatnonzero(fold_count == 2)
    partner = neighbours[twos, np.argmin(folds[twos], axis=1)].astype(np.intp)
    twos, partner = twos.compress(partner >= 0), partner.compress(partner >= 0)
    back = neighbours.take(partner, axis=0)[np.arange(len(twos)),
                                            np.argmin(folds.take(partner, axis=0), axis=1)]
    keep = (fold_count.take(partner) == 2) & (back == twos) & (twos < partner)
    pairs = np.stack([twos.compress(keep), partner.compress(keep)], axis=1)
    taken = np.zeros(len(neighbours), dtype=bool)
    taken[np.concatenate([flaps, pairs.ravel()])] = True

    nearest = np.maximum(np.maximum(cosine[:, 0], cosine[:, 1]), cosine[:, 2])
    candidates = np.flatnonzero(nearest < np.cos(np.radians(CRUMPLE_TILT)))
    candidates = candidates.compress(~taken.take(candidates))
    tilt = np.degrees(np.arccos(np.clip(nearest.take(candidates), -1.0, 1.0)))
    crumples = candidates.compress(
        tilt > CRUMPLE_RATIO * _spread(face_planes, neighbours.take(candidates, axis=0)))
    taken[crumples] = True
    crumpled = _crumpled_pairs(face_planes, neighbours, cosine, taken)
    return ([np.array([face]) for face in flaps] + list(pairs)
            + [np.array([face]) for face in crumples] + list(crumpled))


def _spread(planes: np.ndarray, ring: np.ndarray) -> np.ndarray:
    """(P,) the largest angle in degrees between two of each row's faces (``ring`` (P, R)).
    Rows of the (contiguous) planes, then their normals: ndarray.take copies a strided array
    (the planes' normals alone) whole first, 20 ms at 1.3M faces even for no rows."""
    gathered = planes.take(ring, axis=0)[..., :3]  # (P, R, 3)
    count = ring.shape[1]
    cosine = np.minimum.reduce([np.einsum("pj,pj->p", gathered[:, i], gathered[:, j])
                                for i in range(count) for j in range(i + 1, count)])
    degrees: np.ndarray = np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))
    return degrees


def _crumpled_pairs(planes: np.ndarray, neighbours: np.ndarray, cosine: np.ndarray,
                    taken: np.ndarray) -> np.ndarray:
    """(P, 2) crumpled pairs: two faces that share an edge (at any angle), each tilted by more
    than CRUMPLE_TILT against its two other neighbours, by more than CRUMPLE_RATIO times the
    largest angle between two of those four; faces of other patches left out."""
    tilted = cosine < np.cos(np.radians(CRUMPLE_TILT))
    found = []
    for k in range(3):
        after, before = (k + 1) % 3, (k + 2) % 3
        face = np.flatnonzero(tilted[:, after] & tilted[:, before] & ~taken)
        other = neighbours[face, k].astype(np.intp)
        face, other = face.compress(other > face), other.compress(other > face)
        back = neighbours.take(other, axis=0) == face[:, None]
        edge = np.argmax(back, axis=1)
        keep = (back.any(axis=1) & ~taken.take(other) & tilted[other, (edge + 1) % 3]
                & tilted[other, (edge + 2) % 3])
        face, other, edge = face[keep], other[keep], edge[keep]
        ring = np.stack([neighbours[face, after], neighbours[face, before],
                         neighbours[other, (edge + 1) % 3], neighbours[other, (edge + 2) % 3]],
                        axis=1)
        nearest = np.max(np.stack([cosine[face, after], cosine[face, before],
                                   cosine[other, (edge + 1) % 3],
                                   cosine[other, (edge + 2) % 3]], axis=1), axis=1)
        tilt = np.degrees(np.arccos(np.clip(nearest, -1.0, 1.0)))
        keep = tilt > CRUMPLE_RATIO * _spread(planes, ring)
        found.append(np.stack([face[keep], other[keep]], axis=1))
    pairs = np.concatenate(found) if found else np.zeros((0, 2), dtype=np.intp)
    # a face in two candidate pairs belongs to neither: the crumple is larger than a pair
    faces, counts = np.unique(pairs, return_counts=True)
    shared = np.isin(pairs, faces[counts > 1]).any(axis=1)
    return pairs[~shared]


def patch_faces(mesh: RenderMesh) -> np.ndarray:
    """Every face of the patches the build found, sorted (none for a mesh made otherwise)."""
    if not mesh.fold_patches:
        return np.zeros(0, dtype=np.intp)
    return np.sort(np.concatenate(mesh.fold_patches)).astype(np.intp)


def _patch_rows(patches: list[np.ndarray], count: int) -> np.ndarray:
    """(Q, 2) faces of each patch, -1 after a single face's."""
    rows = np.full((len(patches), 2), -1, dtype=np.intp)
    for q, patch in enumerate(patches):
        rows[q, :len(patch)] = patch
    return rows


def _slots(rows: np.ndarray, neighbours: np.ndarray) -> tuple[np.ndarray, ...]:
    """The (patch, face, edge) slots to rewrite: the surface's slots that face a patch, and a
    pair's own (a single face's own rows stay: see :func:`look_across_folds`)."""
    q, i, k = np.nonzero(np.broadcast_to((rows >= 0)[:, :, None], (*rows.shape, 3)))
    face = rows[q, i]
    paired = rows[q, 1] >= 0
    own = (q[paired], face[paired], k[paired])
    other = neighbours[face, k].astype(np.intp)
    outside = (other >= 0) & (other != rows[q, 0]) & (other != rows[q, 1])
    q, face, other = q[outside], face[outside], other[outside]
    back = neighbours[other] == face[:, None]  # (n, 3): which of its edges faces the patch
    n, j = np.nonzero(back)
    patch_of, face_of, edge_of = (np.concatenate([own[0], q[n]]),
                                  np.concatenate([own[1], other[n]]),
                                  np.concatenate([own[2], j]))
    # a face beside both faces of a pair, or twice beside one, has its slots once
    _, first = np.unique(np.stack([patch_of, face_of, edge_of], axis=1), axis=0,
                         return_index=True)
    return patch_of[first], face_of[first], edge_of[first]


def _candidates(rows: np.ndarray, faces: np.ndarray, welded: np.ndarray,
                neighbours: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Q, C) render-vertex ids near each patch, the corners of the faces within two steps
    of it (not its own), and their welded ids, -1 where a corner is not one."""
    first = np.where(rows[:, :, None] >= 0, neighbours.take(np.maximum(rows, 0), axis=0), -1)
    first = first.reshape(len(rows), -1)  # (Q, 6)
    second = np.where(first[:, :, None] >= 0, neighbours.take(np.maximum(first, 0), axis=0), -1)
    around = np.concatenate([first, second.reshape(len(rows), -1)], axis=1)  # (Q, 24)
    around[(around == rows[:, :1]) | (around == rows[:, 1:])] = -1
    ids = faces.take(np.maximum(around, 0), axis=0).reshape(len(rows), -1)  # (Q, 72)
    # signed, so that -1 can mark what is not a candidate
    positions = welded.take(np.maximum(around, 0), axis=0).reshape(len(rows), -1).astype(np.intp)
    own = welded.take(np.maximum(rows, 0), axis=0).astype(np.intp)  # (Q, 2, 3)
    own = np.where(rows[:, :, None] >= 0, own, -1).reshape(len(rows), 1, -1)
    invalid = (np.repeat(around, 3, axis=1) < 0) | (positions[:, :, None] == own).any(axis=2)
    return ids, np.where(invalid, -1, positions)


def look_across_folds(positions: np.ndarray, faces: np.ndarray, adjacency: np.ndarray,
                      face_planes: np.ndarray, neighbours: np.ndarray,
                      welded_faces: np.ndarray | None = None) -> list[np.ndarray]:
    """Rewrite ``adjacency`` (F, 6) in place so that the surface's edges look past each patch
    and a pair's own edges past the pair (module docstring), then zero the patch faces' rows
    of ``face_planes`` (F, 4) in place; returns the patches (:func:`fold_patches`).

    The candidates for a slot's far vertex are the corners of the faces within two steps of
    the patch, the patch's own vertices and the edge's two ends left out; the one chosen
    makes the triangle across the edge agree best with the face (and none is chosen when
    none agrees). ``welded_faces`` (F, 3): the faces over welded positions, so that vertices
    split at a crease or seam count as one; the render faces themselves by default.

    A zero plane is how faces without area already read to the outline's candidate test
    (core/shading/outline.py): both facings. So every face whose row changed stays a
    candidate from every view (a surface face has a patch for a neighbour, a pair's face its
    partner), and the geometry shader decides with the rows, as drawing every face would. A
    single face's own rows are left as they are for the same reason: it may only draw where
    one of its own neighbours faces the other way. Seen from behind, with the surface around
    it facing away, such a face outlines itself; on a closed mesh the front surface hides it.
    Crease lines leave faces with a zero plane out (core/geometry/lines.py)."""
    patches = fold_patches(face_planes, neighbours)
    if not patches:
        return patches
    welded = np.asarray(faces if welded_faces is None else welded_faces)
    rows = _patch_rows(patches, len(faces))
    ids, near = _candidates(rows, faces, welded, neighbours)
    patch, face, edge = _slots(rows, neighbours)
    following = (edge + 1) % 3
    a = positions[faces[face, edge]].astype(np.float64)[:, None]
    b = positions[faces[face, following]].astype(np.float64)[:, None]
    candidate, welded_candidate = ids[patch], near[patch]  # (S, C)
    cross = np.cross(a - b, positions.take(candidate, axis=0) - b)  # (S, C, 3)
    length = np.linalg.norm(cross, axis=2)
    score = np.einsum("scj,sj->sc", cross, face_planes[face, :3]) / np.maximum(length, 1e-30)
    unusable = ((welded_candidate < 0) | (welded_candidate == welded[face, edge][:, None])
                | (welded_candidate == welded[face, following][:, None])
                | (length <= MIN_SHAPE * np.sum((b - a) ** 2, axis=2)))
    score[unusable] = -1.0
    best = np.argmax(score, axis=1)
    found = score[np.arange(len(best)), best] > 0.0
    far = candidate[np.arange(len(best)), best].compress(found)
    rows_found, columns = face.compress(found), 2 * edge.compress(found) + 1
    adjacency[rows_found, columns] = far
    face_planes[rows.ravel().compress(rows.ravel() >= 0)] = 0.0
    return patches
