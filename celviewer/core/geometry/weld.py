"""Welding: vertices at bit-identical positions share one id."""

from __future__ import annotations

import numpy as np

from celviewer.core.geometry.sorting import group_hashed


def weld_positions(positions: np.ndarray) -> tuple[np.ndarray, int, np.ndarray]:
    """Welded id per vertex (bit-identical positions share one), the number of ids, and the
    first vertex of each id.

    Ids are numbered in order of first appearance, so a mesh without duplicates gets the
    identity and later gathers keep the file's memory locality.
    """
    nv = len(positions)
    bits = np.ascontiguousarray(positions, dtype=np.float32).view(np.uint32).astype(np.uint64)
    high = (bits[:, 0] << np.uint64(32)) | bits[:, 1]
    low = bits[:, 2]
    del bits
    mixed = (high * np.uint64(0x9E3779B97F4A7C15)) ^ (low * np.uint64(0xC2B2AE3D27D4EB4F))
    mixed ^= mixed >> np.uint64(31)
    mixed *= np.uint64(0xBF58476D1CE4E5B9)
    order, new = group_hashed(mixed, (high, low))
    count = int(new.sum())
    if count == nv:
        identity = np.arange(nv, dtype=np.intp)
        return identity, nv, identity
    first = order.compress(new)  # one vertex per group, in hash order
    is_first = np.zeros(nv, dtype=bool)
    is_first[first] = True
    rank = np.cumsum(is_first) - 1
    labels = np.empty(nv, dtype=np.intp)
    labels[order] = rank.take(first).take(np.cumsum(new) - 1)
    return labels, count, np.flatnonzero(is_first)
