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
    # the dot must stand clear of the rounding of a face without area or normals that cancel
    size = np.einsum("ij,ij->i", cross, cross) * np.einsum("ij,ij->i", summed, summed)
    del summed
    counted = dot * dot > 1e-12 * size
    counted &= size > TINY
    if kept is not None:
        counted &= ~kept
    against = dot < 0
    against &= counted
    if not against.any():
        return None
    return against, counted & ~against


def pieces_to_turn(edges: HalfEdges, against: np.ndarray, agree: np.ndarray) -> np.ndarray:
    """The faces of the pieces (faces joined across edges of one winding) where more faces
    disagree with their normals than agree: a boolean per face."""
    here, there = edges.here, edges.there
    same_winding = edges.start.take(here) == edges.end.take(there)
    count, piece = connected_components(len(against), here.compress(same_winding) // 3,
                                        there.compress(same_winding) // 3)
    votes = np.bincount(piece, weights=against, minlength=count)
    votes -= np.bincount(piece, weights=agree, minlength=count)
    turned: np.ndarray = (votes > 0).take(piece)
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
