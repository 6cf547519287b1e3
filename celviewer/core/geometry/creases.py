"""Crease split: smoothing groups around each welded position, split at hard edges."""

from __future__ import annotations

import math

import numpy as np

from celviewer.core.geometry.adjacency import HalfEdges
from celviewer.core.geometry.vectors import TINY, unit_rows

_PAIR_BLOCK = 1 << 16  # neighbouring pairs per block in split_at_creases
#: Graphs of more nodes than this go to scipy's connected_components: twice as fast, which
#: outweighs the 0.3-0.5 s of importing it.
SCIPY_NODES = 200_000


def connected_components(n: int, a: np.ndarray, b: np.ndarray) -> tuple[int, np.ndarray]:
    """The components of the undirected graph of ``n`` nodes and edges (a[i], b[i]): their
    number and each node's, numbered in order of each component's smallest node (as scipy's
    ``connected_components`` numbers them, which large graphs use).

    Union by the smaller root and pointer jumping: every edge hooks its larger root under the
    smaller, then every node jumps to its root; a component's root is its smallest node."""
    if n > SCIPY_NODES:
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import connected_components as scipy_components

        graph = csr_matrix((np.ones(len(a), dtype=np.int8), (a, b)), shape=(n, n))
        count, labels = scipy_components(graph, directed=False)
        return int(count), labels
    parent = np.arange(n)
    a, b = np.asarray(a, dtype=np.intp), np.asarray(b, dtype=np.intp)
    while True:
        root_a, root_b = parent.take(a), parent.take(b)
        apart = root_a != root_b
        if not apart.any():
            break
        a, b, root_a, root_b = a[apart], b[apart], root_a[apart], root_b[apart]
        np.minimum.at(parent, np.maximum(root_a, root_b), np.minimum(root_a, root_b))
        while True:
            jumped = parent.take(parent)
            if np.array_equal(jumped, parent):
                break
            parent = jumped
    roots, inverse = np.unique(parent, return_inverse=True)
    return len(roots), inverse.astype(np.int32)


def split_at_creases(edges: HalfEdges, corner_vertex: np.ndarray, welded_of: np.ndarray,
                     cross: np.ndarray, smooth_welded: np.ndarray,
                     crease_angle: float) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Smoothing groups, or None when no edge is a crease.

    ``edges`` are the paired half-edges, ``cross`` the face cross products,
    ``corner_vertex`` the vertex of every corner and ``welded_of`` each vertex's welded id.
    Only the corners at welded positions that touch a hard edge (a crease, a non-manifold edge or
    an edge of a zero-area face) go into the connected-components graph; every other corner
    keeps the one smooth normal of its position, so the graph is as big as the creases, not the
    mesh. Returns the render vertex of every corner, the vertex each render vertex copies, and
    the render normals.
    """
    start, end, here, there = edges.start, edges.end, edges.here, edges.there
    n = len(start)
    length = np.sqrt(np.einsum("ij,ij->i", cross, cross))
    flat = length <= math.sqrt(TINY)
    any_flat = bool(flat.any())
    cosine = np.float32(math.cos(math.radians(min(crease_angle, 180.0))) - 1e-6)
    # in blocks: the gathered face rows of every pair would be the largest arrays of the build
    smooth = np.empty(len(here), dtype=bool)
    for begin in range(0, len(here), _PAIR_BLOCK):
        face_here = here[begin:begin + _PAIR_BLOCK] // 3
        face_there = there[begin:begin + _PAIR_BLOCK] // 3
        # cos(angle) >= cosine without normalising: dot(c1, c2) >= cosine |c1| |c2|
        dots = np.einsum("ij,ij->i", np.take(cross, face_here, axis=0),
                         np.take(cross, face_there, axis=0))
        limit = length.take(face_here)
        limit *= length.take(face_there)
        limit *= cosine
        block = np.greater_equal(dots, limit, out=smooth[begin:begin + _PAIR_BLOCK])
        if any_flat:
            block &= ~flat.take(face_here) & ~flat.take(face_there)
    hard = [here.compress(~smooth), there.compress(~smooth), edges.non_manifold]
    if any_flat:
        hard.append(np.flatnonzero(np.repeat(flat, 3)))
    hard_edges = np.concatenate(hard)
    if hard_edges.size == 0:
        return None
    touched = np.zeros(len(smooth_welded), dtype=bool)
    touched[start.take(hard_edges)] = True
    touched[end.take(hard_edges)] = True

    # a smooth edge with an end at a touched position joins its faces' corners there
    here, there = here.compress(smooth), there.compress(smooth)
    near = touched.take(start.take(here)) | touched.take(end.take(here))
    here, there = here.compress(near), there.compress(near)
    here_end = here + 1 - 3 * (here % 3 == 2)
    there_end = there + 1 - 3 * (there % 3 == 2)
    same_way = start.take(here) == start.take(there)
    joins_a = np.concatenate([here, here_end])
    joins_b = np.concatenate([np.where(same_way, there, there_end),
                              np.where(same_way, there_end, there)])

    at_crease = touched.take(start)
    nodes = np.flatnonzero(at_crease)
    node_of = np.full(n, -1, dtype=np.intp)
    node_of[nodes] = np.arange(len(nodes))
    keep = at_crease.take(joins_a)
    joins_a = node_of.take(joins_a.compress(keep))
    joins_b = node_of.take(joins_b.compress(keep))
    count, labels = connected_components(len(nodes), joins_a, joins_b)

    face_of = nodes // 3
    group_sum = np.empty((count, 3), dtype=np.float64)
    for c in range(3):
        group_sum[:, c] = np.bincount(labels, weights=cross[:, c].take(face_of),
                                      minlength=count)
    representative = np.empty(count, dtype=np.intp)
    representative[labels] = start.take(nodes)
    group_normal = unit_rows(group_sum, np.take(smooth_welded, representative, axis=0))

    # render vertices: untouched vertices as they are, then one per (vertex, group) pair
    vertex_count = len(welded_of)
    plain = np.flatnonzero(~touched.take(welded_of))
    remap = np.full(vertex_count, -1, dtype=np.intp)
    remap[plain] = np.arange(len(plain))
    render_of_corner = remap.take(corner_vertex)
    pair = labels.astype(np.int64) * vertex_count + corner_vertex.take(nodes)
    unique_pairs, inverse = np.unique(pair, return_inverse=True)
    render_of_corner[nodes] = len(plain) + inverse.ravel()
    from_vertex = np.concatenate([plain, unique_pairs % vertex_count]).astype(np.intp)
    normals = np.concatenate([np.take(smooth_welded, welded_of.take(plain), axis=0),
                              np.take(group_normal, unique_pairs // vertex_count, axis=0)])
    return render_of_corner, from_vertex, normals
