"""The render-mesh build: welded positions, normals split at creases, adjacency for outlines.

Vectorised numpy/scipy: a few sorts over the 3F half-edges, bincounts and one
connected-components pass restricted to the corners near a crease, so it stays a small fraction
of the parse time on multi-million-triangle meshes.
"""

from __future__ import annotations

import math

import numpy as np

from celviewer.core.geometry.adjacency import half_edges
from celviewer.core.geometry.creases import split_at_creases
from celviewer.core.geometry.folds import look_across_folds
from celviewer.core.geometry.vectors import Z_AXIS, corner_sums, face_cross, unit_rows
from celviewer.core.geometry.weld import weld_positions
from celviewer.core.geometry.winding import (
    disagreeing_faces,
    pieces_to_turn,
    same_winding_neighbours,
    single_sided_faces,
    turned_faces,
    turned_warning,
)
from celviewer.core.meshdata import RenderMesh, SourceMesh
from celviewer.core.shading.outline import face_planes


def build_render_mesh(source: SourceMesh, crease_angle: float = 60.0) -> RenderMesh:
    """The arrays the GPU draws, from a SourceMesh.

    Normals: a file's own normals are kept as they are (only normalised; no crease splitting),
    because the author chose them, e.g. to make a low-poly model look round or to mark hard
    edges already; pieces of double-sided materials wound against them are turned round to
    face the way they say (``core/geometry/winding.py``, said once among the source's
    warnings). Otherwise the
    corners around each welded position are grouped across edges whose dihedral angle is at
    most ``crease_angle`` degrees, each group gets the area-weighted normal of its faces, and
    there is one render vertex per (file vertex, group) pair, which keeps the file vertex's uv
    and colour. ``crease_angle <= 0`` means no splitting (fully smooth).
    Zero-area faces never join groups and take the smooth normal, so they cannot make NaNs.
    A mesh with nothing per vertex but positions (an STL triangle soup) is drawn from its welded
    vertices instead of the file's, since copies at one position are interchangeable.

    ``smooth_normals`` average every face at a welded position, so an inverted hull pushed out
    along them has no cracks at creases or UV seams. ``adjacency`` is in GL_TRIANGLES_ADJACENCY
    order; neighbours are found over welded positions; a boundary or non-manifold edge repeats
    the triangle's own opposite vertex. The outline looks past the folded and crumpled patches
    of scans (core/geometry/folds.py): their faces' ``face_planes`` are zero, as those of faces
    without area are, and ``fold_patches`` lists them.
    """
    if math.isnan(crease_angle):
        raise ValueError("crease_angle must be a number of degrees, not NaN")
    positions = np.ascontiguousarray(source.positions, dtype=np.float32)
    faces = np.ascontiguousarray(source.faces, dtype=np.uint32)
    nv, nf = len(positions), len(faces)

    weld, nw, welded_vertex = weld_positions(positions)
    welded_is_vertex = nw == nv
    # face-major uint32 ids for the half-edges; corner-major rows for np.take and the sparse
    # corner sums, which would otherwise stride over (or convert) their indices; scipy wants int32
    fw = faces if welded_is_vertex else weld.astype(np.uint32).take(faces)
    index = np.int32 if max(nv, nf + 1) < 2**31 else np.intp
    corners: np.ndarray = faces.T.astype(index)
    cross = face_cross(positions, corners)
    edges = face_neighbours = None
    if source.normals is not None:
        found = disagreeing_faces(cross, corners, source.normals, single_sided_faces(source))
        if found is not None:
            edges = half_edges(fw, nw)
            face_neighbours = same_winding_neighbours(edges, nf)
            turned = pieces_to_turn(face_neighbours, *found)
            del found
            if turned.any():
                faces = turned_faces(faces, turned)
                fw = faces if welded_is_vertex else turned_faces(fw, turned)
                corners = faces.T.astype(index)
                np.negative(cross, out=cross, where=turned[:, None])
                edges = face_neighbours = None
                _say(source, turned_warning(source.name, int(turned.sum()), nf))
            del turned
    welded_corners = corners if welded_is_vertex else weld.astype(index).take(corners)
    del corners
    smooth_welded = unit_rows(corner_sums(welded_corners, cross, nw), Z_AXIS)
    del welded_corners

    # The "vertex space" render vertices are made from: the file's vertices, or the welded ones
    # when vertices carry nothing but a position.
    per_vertex_data = (source.uvs is not None or source.colors is not None
                       or source.normals is not None)
    if welded_is_vertex or per_vertex_data:
        corner_vertex, welded_of, chosen = faces.ravel(), weld, None
        smooth_per_vertex = (smooth_welded if welded_is_vertex
                             else np.take(smooth_welded, weld, axis=0))
    else:
        corner_vertex, welded_of, chosen = fw.ravel(), np.arange(nw), welded_vertex
        smooth_per_vertex = smooth_welded

    if edges is None:
        edges = half_edges(fw, nw)
    start, end, here, there = edges.start, edges.end, edges.here, edges.there
    if face_neighbours is None:
        face_neighbours = same_winding_neighbours(edges, nf)

    split = None
    if source.normals is not None:
        normals = unit_rows(source.normals, smooth_per_vertex)
    elif crease_angle <= 0:
        normals = smooth_per_vertex
    else:
        split = split_at_creases(edges, corner_vertex, welded_of, cross, smooth_welded,
                                 float(crease_angle))
        normals = smooth_per_vertex if split is None else split[2]
    del start, end, edges
    # the planes after the pairing and the split, whose temporaries are the build's largest
    planes = face_planes(cross, np.take(positions, faces[:, 0], axis=0))
    del cross

    if split is None:
        from_vertex = chosen
        smooth_normals = smooth_per_vertex
    else:
        corner_vertex, from_vertex, _ = split
        smooth_normals = np.take(smooth_welded, welded_of.take(from_vertex), axis=0)
        if chosen is not None:
            from_vertex = chosen.take(from_vertex)

    if from_vertex is None:  # the file's vertices as they are: share the arrays
        render_positions, uvs, colors = positions, source.uvs, source.colors
        tangents = source.tangents
        render_faces = faces
    else:
        render_faces = corner_vertex.reshape(nf, 3).astype(np.uint32)
        render_positions = np.take(positions, from_vertex, axis=0)
        uvs = None if source.uvs is None else np.take(source.uvs, from_vertex, axis=0)
        colors = None if source.colors is None else np.take(source.colors, from_vertex, axis=0)
        tangents = None if source.tangents is None else \
            np.take(source.tangents, from_vertex, axis=0)

    # every edge slot starts as the face's own opposite vertex ("no neighbour"); half-edge h's
    # slot is 2 h + 1, so paired half-edges swap what their slots hold
    corners = corner_vertex.reshape(nf, 3)
    adjacency = np.empty((nf, 6), dtype=np.uint32)
    adjacency[:, 0::2] = corners
    adjacency[:, 1] = corners[:, 2]
    adjacency[:, 3] = corners[:, 0]
    adjacency[:, 5] = corners[:, 1]
    slots = adjacency.reshape(-1)[1::2]
    opposite_here = slots.take(here)
    slots[here] = slots.take(there)
    slots[there] = opposite_here
    del here, there, opposite_here
    patches = look_across_folds(render_positions, render_faces, adjacency, planes,
                                face_neighbours, fw)

    mesh = RenderMesh(
        name=source.name,
        positions=render_positions,
        normals=np.ascontiguousarray(normals, dtype=np.float32),
        smooth_normals=np.ascontiguousarray(smooth_normals, dtype=np.float32),
        uvs=uvs,
        colors=colors,
        texture=source.texture,
        faces=render_faces,
        adjacency=adjacency,
        face_planes=planes,
        neighbours=face_neighbours,
        source=source,
        tangents=tangents,
        fold_patches=patches,
    )
    return mesh


def _say(source: SourceMesh, warning: str) -> None:
    """``warning`` among ``source``'s, once however often the source is rebuilt."""
    if warning not in source.warnings:
        source.warnings.append(warning)
