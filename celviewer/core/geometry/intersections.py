"""Where a mesh's surfaces cross without sharing an edge: the segments of intersection lines.

Found on the CPU once per mesh (see docs/lines.md for why not on the GPU): triangles are
binned into a uniform grid of cells about as large as a typical triangle, pairs of triangles
in one cell whose boxes overlap are candidates (each pair counted in one cell only, the one
holding the low corner of the boxes' overlap, so no sort removes duplicates), each must have
corners on both sides of the other's plane and share no vertex position, and an exact
triangle-triangle test (each triangle cut by the other's plane, the two cuts overlapped
along the planes' common line, after Moeller 1997) gives the segment. The faces are put in
grid order first, so a cell's triangles lie together in memory. All of it is vectorised
numpy, so the cost grows with the triangle count, not its square.
"""

from __future__ import annotations

import numpy as np

from celviewer.core.geometry.weld import weld_positions

#: Candidate pairs tested per block: bounds the memory of the exact test.
_PAIR_BLOCK = 1 << 20
#: A triangle spanning more cells than this per axis is binned once per cell it spans on a
#: coarser level instead; keeps one huge triangle from flooding the grid.
_MAX_SPAN = 8
#: Cell side over the median triangle extent.
_CELL_SCALE = 1.0


def _pairs_in_runs(starts: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every pair (i, j), i < j, of positions inside each run (``starts``, ``counts``) of a
    sorted array, built at once: position p pairs with the rest of its run after it."""
    total = int(counts.sum())
    if not total:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty
    end = np.repeat(starts + counts, counts)
    position = np.repeat(starts - (np.cumsum(counts) - counts), counts) + \
        np.arange(total, dtype=np.int64)
    after = end - position - 1
    count = int(after.sum())
    first = np.repeat(position, after)
    offset = np.arange(count, dtype=np.int64) - np.repeat(np.cumsum(after) - after, after)
    return first, first + 1 + offset


def _grid(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                           np.ndarray, np.ndarray, np.ndarray]:
    """Triangles binned into a uniform grid (cells as large as the median triangle): every
    cell their box touches. Returns the runs (starts, counts) of entries sorted by cell,
    each entry's triangle and (E, 3) cell, each triangle's low corner's cell and (F, 6)
    box, and which triangles are too big to bin (tested against every box they meet)."""
    low = triangles.min(axis=1).astype(np.float32)
    high = triangles.max(axis=1).astype(np.float32)
    extent = (high - low).max(axis=1)
    size = _CELL_SCALE * float(np.median(extent)) if len(extent) else 0.0
    if size <= 0.0:
        size = float(extent.max()) if len(extent) and extent.max() > 0 else 1.0
    origin = low.min(axis=0)
    first_cell = ((low - origin) / np.float32(size)).astype(np.int32)
    last_cell = ((high - origin) / np.float32(size)).astype(np.int32)
    span = (last_cell - first_cell + 1).astype(np.int64)
    dims = last_cell.max(axis=0).astype(np.int64) + 1
    big = (span > _MAX_SPAN).any(axis=1)
    small = np.flatnonzero(~big)
    # every cell of each small triangle's box (at most _MAX_SPAN^3, usually 1 to 8), made
    # at once: cell k of a box is (k mod sx, k // sx mod sy, k // (sx sy)) from its corner
    spans = span.take(small, axis=0)
    per_face = spans.prod(axis=1)
    owners = np.repeat(small, per_face)
    k = np.arange(len(owners), dtype=np.int64) - np.repeat(np.cumsum(per_face) - per_face,
                                                          per_face)
    sx, sy = np.repeat(spans[:, 0], per_face), np.repeat(spans[:, 1], per_face)
    cell = first_cell.take(owners, axis=0)
    cell[:, 0] += (k % sx).astype(np.int32)
    cell[:, 1] += ((k // sx) % sy).astype(np.int32)
    cell[:, 2] += (k // (sx * sy)).astype(np.int32)
    ids = (cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2]
    order = np.argsort(ids)
    ids = ids.take(order)
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
    counts = np.diff(np.r_[starts, len(ids)])
    busy = counts > 1
    return (starts.compress(busy), counts.compress(busy), owners.take(order),
            np.ascontiguousarray(cell.take(order, axis=0)), first_cell,
            np.ascontiguousarray(np.concatenate([low, high], axis=1)), big)


def _grid_order(triangles: np.ndarray) -> np.ndarray:
    """The faces sorted by the grid cell of their box's low corner (cells as ``_grid``)."""
    low = triangles.min(axis=1)
    extent = (triangles.max(axis=1) - low).max(axis=1)
    size = float(np.median(extent)) if len(extent) else 1.0
    cell = ((low - low.min(axis=0)) / (size if size > 0 else 1.0)).astype(np.int64)
    dims = cell.max(axis=0) + 1
    return np.argsort((cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2])


def _big_pairs(boxes: np.ndarray, big: np.ndarray) -> np.ndarray:
    """(P, 2) pairs of each big triangle with every other whose box meets its box."""
    pairs = [np.zeros((0, 2), dtype=np.int64)]
    low, high = boxes[:, :3], boxes[:, 3:]
    for face in np.flatnonzero(big):
        meets = np.flatnonzero(((low <= high[face]) & (high >= low[face])).all(axis=1))
        meets = meets[(meets != face) & (~big[meets] | (meets > face))]
        pairs.append(np.stack([np.minimum(meets, face), np.maximum(meets, face)], axis=1))
    return np.concatenate(pairs).astype(np.int64)


def candidate_pairs(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of triangles (indices into (F, 3, 3) ``triangles``) whose bounding boxes
    overlap, each pair once: two triangles of one grid cell whose boxes overlap, counted
    only in the cell holding the low corner of the boxes' overlap."""
    starts, counts, owners, cells, corner, boxes, big = _grid(triangles)
    i, j = _pairs_in_runs(starts, counts)
    keep = np.ones(len(i), dtype=bool)
    for axis in range(3):
        own = np.ascontiguousarray(corner.take(owners, axis=0)[:, axis])
        keep &= np.maximum(own.take(i), own.take(j)) == cells[:, axis].take(i)
    a, b = owners.take(i.compress(keep)), owners.take(j.compress(keep))
    box_a, box_b = boxes.take(a, axis=0), boxes.take(b, axis=0)
    apart = (box_a[:, :3] > box_b[:, 3:]) | (box_b[:, :3] > box_a[:, 3:])
    meets = ~(apart[:, 0] | apart[:, 1] | apart[:, 2])
    extra = _big_pairs(boxes, big)
    first = np.concatenate([np.minimum(a, b).compress(meets), extra[:, 0]])
    second = np.concatenate([np.maximum(a, b).compress(meets), extra[:, 1]])
    return first, second


def _crosses_plane(triangles: np.ndarray, normals: np.ndarray, offsets: np.ndarray,
                   points: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """Whether triangle ``points[i]`` has corners on both sides of triangle ``plane[i]``'s
    plane, as ``_cut`` decides it (a corner on the plane counts as above)."""
    side = np.einsum("pkj,pj->pk", triangles.take(points, axis=0),
                     normals.take(plane, axis=0)) - offsets.take(plane)[:, None]
    below = side < 0
    result: np.ndarray = (below[:, 0] | below[:, 1] | below[:, 2]) & \
        ~(below[:, 0] & below[:, 1] & below[:, 2])
    return result


def _cut(points: np.ndarray, distance: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where each triangle (P, 3, 3) crosses the other's plane (signed ``distance`` of its
    corners): two points per triangle, and whether it crosses at all."""
    sign = np.sign(distance)
    sign[sign == 0] = 1.0  # a corner on the plane counts as above: no double crossings
    crosses = (sign.min(axis=1) < 0) & (sign.max(axis=1) > 0)
    # the lone corner (whose sign differs from the other two) and its two edges
    lone = np.where(sign[:, 0] == sign[:, 1], 2, np.where(sign[:, 0] == sign[:, 2], 1, 0))
    rows = np.arange(len(points))
    ends = []
    for step in (1, 2):
        other = (lone + step) % 3
        d0, d1 = distance[rows, lone], distance[rows, other]
        t = d0 / np.where(d0 - d1 == 0, 1.0, d0 - d1)
        ends.append(points[rows, lone] + (points[rows, other] - points[rows, lone]) * t[:, None])
    return ends[0], ends[1], crosses


def triangle_segments(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """The (S, 2, 3) segments where triangles ``first[i]`` and ``second[i]`` (P, 3, 3) cross;
    coplanar and touching pairs give none."""
    segments, ok = _crossings(first, second)
    return segments.compress(ok, axis=0)


def _crossings(first: np.ndarray, second: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(P, 2, 3) segments of every pair and which pairs cross."""
    n1 = np.cross(first[:, 1] - first[:, 0], first[:, 2] - first[:, 0])
    n2 = np.cross(second[:, 1] - second[:, 0], second[:, 2] - second[:, 0])
    d_first = np.einsum("pkj,pj->pk", first - second[:, :1], n2)   # first's corners, plane 2
    d_second = np.einsum("pkj,pj->pk", second - first[:, :1], n1)  # second's corners, plane 1
    a1, b1, cross1 = _cut(first, d_first)
    a2, b2, cross2 = _cut(second, d_second)
    direction = np.cross(n1, n2)
    ok = cross1 & cross2 & (np.einsum("ij,ij->i", direction, direction) > 0)
    t = [np.einsum("ij,ij->i", p, direction) for p in (a1, b1, a2, b2)]
    swap1 = t[0] > t[1]
    lo1, hi1 = np.where(swap1, t[1], t[0]), np.where(swap1, t[0], t[1])
    p_lo1 = np.where(swap1[:, None], b1, a1)
    p_hi1 = np.where(swap1[:, None], a1, b1)
    swap2 = t[2] > t[3]
    lo2, hi2 = np.where(swap2, t[3], t[2]), np.where(swap2, t[2], t[3])
    p_lo2 = np.where(swap2[:, None], b2, a2)
    p_hi2 = np.where(swap2[:, None], a2, b2)
    start = np.where((lo1 >= lo2)[:, None], p_lo1, p_lo2)
    end = np.where((hi1 <= hi2)[:, None], p_hi1, p_hi2)
    ok &= np.maximum(lo1, lo2) < np.minimum(hi1, hi2)
    return np.stack([start, end], axis=1), ok


def intersection_segments(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(S, 2, 3) float32 segments where the mesh's triangles cross, leaving out pairs that
    share a vertex position (neighbours meet along their edge; that is not a crossing)."""
    return crossing_faces(positions, faces)[0]


def crossing_faces(positions: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``intersection_segments`` and the (S, 2) int64 pair of faces each segment lies on."""
    positions = np.asarray(positions, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    none = (np.zeros((0, 2, 3), dtype=np.float32), np.zeros((0, 2), dtype=np.int64))
    if not len(faces):
        return none
    # positions, welded exactly, so split copies of one corner count as shared
    welded_faces = weld_positions(positions)[0].astype(np.int64).take(faces)
    triangles = positions.take(faces, axis=0)
    # faces in grid order, so the triangles of one cell lie together in memory (the pair
    # loop reads them at random otherwise: measured 2x slower at 100k triangles)
    order = _grid_order(triangles)
    triangles, welded_faces = triangles.take(order, axis=0), welded_faces.take(order, axis=0)
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    offsets = np.einsum("ij,ij->i", normals, triangles[:, 0])
    first, second = candidate_pairs(triangles)
    pairs = np.stack([first, second], axis=1)
    blocks = []
    for begin in range(0, len(pairs), _PAIR_BLOCK):
        f, s = pairs[begin:begin + _PAIR_BLOCK, 0], pairs[begin:begin + _PAIR_BLOCK, 1]
        # most nearby pairs of a smooth surface lie wholly on one side of each other's plane
        # (a neighbour sharing a corner too, which lies on the plane): cheap tests first
        keep = _crosses_plane(triangles, normals, offsets, s, f)
        f, s = f.compress(keep), s.compress(keep)
        keep = _crosses_plane(triangles, normals, offsets, f, s)
        f, s = f.compress(keep), s.compress(keep)
        shared = (welded_faces.take(f, axis=0)[:, :, None] ==
                  welded_faces.take(s, axis=0)[:, None, :]).any(axis=(1, 2))
        blocks.append(np.stack([f.compress(~shared), s.compress(~shared)], axis=1))
    pairs = np.concatenate(blocks) if blocks else np.zeros((0, 2), dtype=np.int64)
    pieces, owners_found = [], []
    for begin in range(0, len(pairs), _PAIR_BLOCK):
        f, s = pairs[begin:begin + _PAIR_BLOCK, 0], pairs[begin:begin + _PAIR_BLOCK, 1]
        segments, ok = _crossings(triangles.take(f, axis=0), triangles.take(s, axis=0))
        pieces.append(segments.compress(ok, axis=0))
        owners_found.append(np.stack([order.take(f.compress(ok)), order.take(s.compress(ok))],
                                     axis=1))
    owners = owners_found
    if not pieces:
        return none
    return (np.ascontiguousarray(np.concatenate(pieces), dtype=np.float32),
            np.concatenate(owners).astype(np.int64))
