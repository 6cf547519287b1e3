"""Per-face and per-vertex vector kernels: face cross products, sums over corners, unit rows."""

from __future__ import annotations

import numpy as np

# Squared lengths below this count as zero: above float32's smallest normal number, so making a
# unit vector stays accurate, and far below any real triangle of a mesh that fills the unit sphere.
TINY = 1e-30
Z_AXIS = np.array([0.0, 0.0, 1.0], dtype=np.float32)


def unit_rows(vectors: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Rows scaled to unit length as float32; zero-length rows take ``fallback`` (a row or one
    row per vector)."""
    squared = np.einsum("ij,ij->i", vectors, vectors)
    ok = squared > TINY
    inverse = np.zeros(len(vectors), dtype=vectors.dtype)
    np.sqrt(squared, out=inverse, where=ok)
    np.divide(1.0, inverse, out=inverse, where=ok)
    out: np.ndarray = (vectors * inverse[:, None]).astype(np.float32)
    if not ok.all():
        bad = ~ok
        out[bad] = fallback.compress(bad, axis=0) if fallback.ndim == 2 else fallback
    return out


def face_cross(positions: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Per face (p1 - p0) x (p2 - p0), with ``corners[k]`` the vertex of corner k of every face:
    the normal times twice the area, so sums of it are area-weighted. (``np.take`` and the cross
    product written out are about twice as fast as fancy indexing and ``np.cross``.)"""
    origin = np.take(positions, corners[0], axis=0)
    a = np.take(positions, corners[1], axis=0)
    a -= origin
    b = np.take(positions, corners[2], axis=0)
    b -= origin
    del origin
    out: np.ndarray = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def corner_sums(corner_ids: np.ndarray, rows: np.ndarray, count: int) -> np.ndarray:
    """``out[corner_ids[k, f]] += rows[f]`` for the three corners k of every face f, in float64.

    A weighted bincount per corner and component, corner 0's sums first: the sums of a sparse
    product of each corner's incidence matrix, to the bit, at 1.3x its time (48 against 37 ms
    at 1.3M faces) without importing scipy (0.3-0.5 s of a small mesh's start-up).
    ``np.add.at`` is an order of magnitude slower.
    """
    out = np.empty((count, 3), dtype=np.float64)
    for c in range(3):  # a column at a time: (F, 3) float64 would be 240 MB at 10M faces
        column = rows[:, c].astype(np.float64)
        total = np.bincount(corner_ids[0], weights=column, minlength=count)
        total += np.bincount(corner_ids[1], weights=column, minlength=count)
        total += np.bincount(corner_ids[2], weights=column, minlength=count)
        out[:, c] = total
    return out
