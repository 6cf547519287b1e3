"""Winding against the file's normals: the pieces of a mesh wound the other way round.

An exporter writes the normals with care; what goes wrong is the winding (a mirror, a
flipped export axis, a hand-edited index order). The fill lights back faces by their
negated normal (``mesh.frag``), the way the inside of an open mesh is seen, so a piece
wound against its own normals looks at the camera with its back faces and is lit from
behind: almost all shade colour. The outlines, which find edges between front and back
faces, go wrong with it. So the build turns such pieces round to face where the normals say.

A face disagrees when its geometric normal points against the sum of its three stored
normals; faces without area and faces whose normals cancel count for neither side. A piece is
a set of faces joined across edges of one winding (two faces sharing an edge in opposite
directions); a piece turns when more of its faces disagree than agree, so a mesh that is half
right is fixed only where it is wrong, and a lone disagreeing face inside an agreeing piece
(a fold of a scan) stays as it is.

Faces of a single-sided material keep the file's winding: such a material (glTF's
``doubleSided: false``) declares the winding's front to be the side drawn and culls the other,
so every renderer that follows the file (three-vrm, Blender) draws that side, and celviewer
draws it with them. Formats without culling (OBJ, PLY, STL, OFF) are double-sided throughout.
"""

from __future__ import annotations

import numpy as np

from celviewer.core.geometry.adjacency import HalfEdges
from celviewer.core.geometry.creases import connected_components
from celviewer.core.geometry.vectors import TINY
from celviewer.core.meshdata import SourceMesh


def single_sided_faces(source: SourceMesh) -> np.ndarray | None:
    """Per face, whether its material is single-sided; None when none is."""
    spans = source.spans()
    if all(material.double_sided for material, _, _ in spans):
        return None
    single = np.zeros(len(source.faces), dtype=bool)
    for material, first, count in spans:
        single[first:first + count] = not material.double_sided
    return single


def disagreeing_faces(cross: np.ndarray, corners: np.ndarray, normals: np.ndarray,
                      kept: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray] | None:
    """Per face, whether it disagrees and whether it agrees with its stored normals (both
    False for faces that count for neither), or None when no face disagrees.

    ``cross`` is the faces' (p1 - p0) x (p2 - p0), ``corners[k]`` the vertex of corner k of
    every face, ``normals`` the file's per-vertex normals; ``kept`` faces (single-sided ones)
    count for neither and are never turned."""
    summed = np.take(normals, corners[0], axis=0)
    summed += np.take(normals, corners[1], axis=0)
    summed += np.take(normals, corners[2], axis=0)
    dot = np.einsum("ij,ij->i", cross, summed)
    if kept is not None:
        dot[kept] = 0.0
    against = np.flatnonzero(dot < 0)
    if not len(against):
        return None
    # only the faces that seem to disagree are checked for a dot lost in the rounding of a
    # face without area or of normals that cancel: most meshes have none or a few folds
    doubtful = np.concatenate([against, np.flatnonzero(dot == 0)])
    size = np.einsum("ij,ij->i", cross[doubtful], cross[doubtful]) * \
        np.einsum("ij,ij->i", summed[doubtful], summed[doubtful])
    del summed
    uncounted = doubtful[(dot[doubtful] ** 2 <= 1e-12 * size) | (size <= TINY)]
    dot[uncounted] = 0.0
    disagree = dot < 0
    if not disagree.any():
        return None
    return disagree, dot > 0


def same_winding_neighbours(edges: HalfEdges, face_count: int) -> np.ndarray:
    """(F, 3) int32: the face across each edge of each face, -1 where there is none or it is
    wound the other way (which the outline shaders count as none)."""
    here, there = edges.here, edges.there
    neighbours = np.full(3 * face_count, -1, dtype=np.int32)
    neighbours[here] = there // 3
    neighbours[there] = here // 3
    flipped = np.flatnonzero(edges.start.take(here) != edges.end.take(there))
    if len(flipped):
        neighbours[here.take(flipped)] = -1
        neighbours[there.take(flipped)] = -1
    return neighbours.reshape(face_count, 3)


#: Rings of faces grown around the disagreeing ones before their pieces are voted on.
GROWTH_ROUNDS = 2


def pieces_to_turn(neighbours: np.ndarray, against: np.ndarray,
                   agree: np.ndarray) -> np.ndarray:
    """The faces of the pieces (faces joined across edges of one winding, ``neighbours``)
    where more faces disagree with their normals than agree: a boolean per face.

    Only the faces around the disagreeing ones are looked at: their pieces are grown ring by
    ring from them, so a few folds in a million-face scan cost a few small steps. A piece
    whose growth stopped early is whole and is voted on exactly; one still growing after
    ``GROWTH_ROUNDS`` that already has at least as many agreeing faces as disagreeing ones
    cannot turn (the rest of its piece adds only agreeing faces and other such parts). Only
    a still-growing part that mostly disagrees needs the components of the whole mesh."""
    face_count = len(against)
    reached = against.copy()
    frontier = np.flatnonzero(against)
    first = np.empty(face_count, dtype=np.intp)  # deduplicates a ring without a sort
    for _ in range(GROWTH_ROUNDS):
        ahead = neighbours.take(frontier, axis=0).ravel()
        ahead = ahead.compress(ahead >= 0)
        ahead = ahead.compress(~reached.take(ahead))
        order = np.arange(len(ahead))
        first[ahead[::-1]] = order[::-1]
        frontier = ahead.compress(first.take(ahead) == order)
        if not len(frontier):
            break
        reached[frontier] = True
    members = np.flatnonzero(reached)
    across = neighbours.take(members, axis=0)
    has_face = across >= 0
    inside = has_face.copy()
    inside[has_face] = reached.take(across[has_face])
    local = np.full(face_count, -1, dtype=np.intp)
    local[members] = np.arange(len(members))
    count, piece = connected_components(
        len(members), np.repeat(np.arange(len(members)), 3).compress(inside.ravel()),
        local.take(across[inside]))
    growing = np.bincount(piece, weights=(has_face & ~inside).any(axis=1), minlength=count) > 0
    votes = np.bincount(piece, weights=against.take(members), minlength=count)
    votes -= np.bincount(piece, weights=agree.take(members), minlength=count)
    turning = votes > 0
    if (turning & growing).any():
        rows = np.repeat(np.arange(face_count), 3)
        across_all = neighbours.ravel()
        real = across_all >= 0
        count, piece = connected_components(face_count, rows.compress(real),
                                            across_all.compress(real))
        votes = np.bincount(piece, weights=against, minlength=count)
        votes -= np.bincount(piece, weights=agree, minlength=count)
        all_turned: np.ndarray = (votes > 0).take(piece)
        return all_turned
    turned = np.zeros(face_count, dtype=bool)
    turned[members] = turning.take(piece)
    return turned


def turned_faces(faces: np.ndarray, turned: np.ndarray) -> np.ndarray:
    """``faces`` with the winding of the ``turned`` ones reversed (corners 1 and 2 swapped)."""
    out = faces.copy()
    rows = np.flatnonzero(turned)
    out[rows, 1] = faces[rows, 2]
    out[rows, 2] = faces[rows, 1]
    return out


def turned_warning(name: str, turned: int, total: int) -> str:
    """The one sentence a load says when the build turned faces round."""
    return (f"{name}: {turned:,} of its {total:,} faces are wound against their normals; "
            f"they are drawn turned to face the way the normals say.")
