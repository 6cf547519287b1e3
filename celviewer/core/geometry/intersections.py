"""Where a mesh's surfaces cross without sharing an edge: the segments of intersection lines.

Found on the CPU once per mesh (see docs/lines.md for why not on the GPU): triangles are
binned into a uniform grid of cells about as large as a typical triangle, pairs of triangles
in one cell whose boxes overlap and who share no vertex position are candidates, and an
exact triangle-triangle test (each triangle cut by the other's plane, the two cuts
overlapped along the planes' common line, after Moeller 1997) gives the segment. All of it
is vectorised numpy over blocks of cells, so the cost grows with the triangle count, not
its square.
"""

from __future__ import annotations

import numpy as np

#: Candidate pairs tested per block: bounds the memory of the exact test.
_PAIR_BLOCK = 1 << 20
#: A triangle spanning more cells than this per axis is binned once per cell it spans on a
#: coarser level instead; keeps one huge triangle from flooding the grid.
_MAX_SPAN = 8


def _cell_pairs(cells: np.ndarray, owners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every pair of distinct owners that share a cell id (``cells[i]`` owned by
    ``owners[i]``), each pair once with the lower owner first (duplicates over cells kept)."""
    order = np.argsort(cells, kind="stable")
    cells, owners = cells.take(order), owners.take(order)
    starts = np.flatnonzero(np.r_[True, cells[1:] != cells[:-1]])
    counts = np.diff(np.r_[starts, len(cells)])
    firsts, seconds = [], []
    # pairs (i, i + d) inside each run, for each offset d up to the longest run
    for offset in range(1, int(counts.max()) if len(counts) else 1):
        runs = counts > offset
        if not runs.any():
            break
        run_start = starts.compress(runs)
        run_count = counts.compress(runs)
        length = run_count - offset
        index = np.repeat(run_start - np.r_[0, np.cumsum(length)[:-1]], length) + \
            np.arange(int(length.sum()))
        firsts.append(owners.take(index))
        seconds.append(owners.take(index + offset))
    if not firsts:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty
    first, second = np.concatenate(firsts), np.concatenate(seconds)
    low, high = np.minimum(first, second), np.maximum(first, second)
    keep = low != high
    return low.compress(keep), high.compress(keep)


def candidate_pairs(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of triangles (indices into (F, 3, 3) ``triangles``) whose bounding boxes
    overlap, each pair once."""
    low = triangles.min(axis=1)
    high = triangles.max(axis=1)
    extent = (high - low).max(axis=1)
    size = float(np.median(extent)) if len(extent) else 0.0
    if size <= 0.0:
        size = float(extent.max()) if len(extent) and extent.max() > 0 else 1.0
    origin = low.min(axis=0)
    first_cell = np.floor((low - origin) / size).astype(np.int64)
    last_cell = np.floor((high - origin) / size).astype(np.int64)
    span = last_cell - first_cell + 1
    dims = last_cell.max(axis=0) + 1
    owners_list, cells_list = [], []
    big = (span > _MAX_SPAN).any(axis=1)
    small = np.flatnonzero(~big)
    # every cell of each small triangle's box: at most _MAX_SPAN^3, usually 1 to 8
    reach = span.take(small, axis=0).max(axis=0) if len(small) else np.zeros(3, np.int64)
    for dx in range(int(reach[0])):
        for dy in range(int(reach[1])):
            for dz in range(int(reach[2])):
                fits = (span[small, 0] > dx) & (span[small, 1] > dy) & (span[small, 2] > dz)
                who = small.compress(fits)
                if not len(who):
                    continue
                cell = first_cell.take(who, axis=0) + np.array([dx, dy, dz])
                owners_list.append(who)
                cells_list.append((cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2])
    first, second = _cell_pairs(np.concatenate(cells_list) if cells_list else np.zeros(0, np.int64),
                                np.concatenate(owners_list) if owners_list else
                                np.zeros(0, np.int64))
    # big triangles: tested against every triangle whose box meets theirs
    extra_a, extra_b = [], []
    for face in np.flatnonzero(big):
        meets = np.flatnonzero(((low <= high[face]) & (high >= low[face])).all(axis=1))
        meets = meets[meets != face]
        extra_a.append(np.minimum(meets, face))
        extra_b.append(np.maximum(meets, face))
    if extra_a:
        first = np.concatenate([first, *extra_a])
        second = np.concatenate([second, *extra_b])
    if not len(first):
        return first, second
    overlap = ((low.take(first, axis=0) <= high.take(second, axis=0))
               & (high.take(first, axis=0) >= low.take(second, axis=0))).all(axis=1)
    key = first.compress(overlap).astype(np.int64) * len(triangles) + second.compress(overlap)
    # sorted, not np.unique: numpy 2's hashed unique took 12 s on 10 million keys here
    key.sort()
    key = key.compress(np.r_[True, key[1:] != key[:-1]]) if len(key) else key
    return key // len(triangles), key % len(triangles)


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
    _, welded = np.unique(positions, axis=0, return_inverse=True)
    welded_faces = welded.ravel().take(faces)
    triangles = positions.take(faces, axis=0)
    first, second = candidate_pairs(triangles)
    pieces, owners = [], []
    for begin in range(0, len(first), _PAIR_BLOCK):
        f = first[begin:begin + _PAIR_BLOCK]
        s = second[begin:begin + _PAIR_BLOCK]
        wf, ws = welded_faces.take(f, axis=0), welded_faces.take(s, axis=0)
        shared = (wf[:, :, None] == ws[:, None, :]).any(axis=(1, 2))
        f, s = f.compress(~shared), s.compress(~shared)
        # most nearby pairs of a smooth surface lie wholly on one side of each other's plane:
        # a cheap test before the exact one
        t1, t2 = triangles.take(f, axis=0), triangles.take(s, axis=0)
        normal = np.cross(t1[:, 1] - t1[:, 0], t1[:, 2] - t1[:, 0])
        side = np.einsum("pkj,pj->pk", t2 - t1[:, :1], normal)
        straddles = (side.min(axis=1) <= 0) & (side.max(axis=1) >= 0)
        f, s = f.compress(straddles), s.compress(straddles)
        segments, ok = _crossings(triangles.take(f, axis=0), triangles.take(s, axis=0))
        pieces.append(segments.compress(ok, axis=0))
        owners.append(np.stack([f.compress(ok), s.compress(ok)], axis=1))
    if not pieces:
        return none
    return (np.ascontiguousarray(np.concatenate(pieces), dtype=np.float32),
            np.concatenate(owners).astype(np.int64))
