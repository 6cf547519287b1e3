"""Half-edges and their pairing across welded edges (who is whose neighbour)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from celviewer.core.geometry.sorting import (
    bits_for,
    group_pairs,
    key_starts,
    pair_keys,
    sort_packed,
)


@dataclass(frozen=True)
class HalfEdges:
    """The half-edges of a mesh over welded vertex ids, and how they pair up.

    Half-edge ``h = 3 f + k`` runs from corner k to corner k + 1 of face f. ``here[i]`` and
    ``there[i]`` are neighbouring half-edges on one welded edge; ``non_manifold`` lists the
    half-edges on edges shared by three faces or more.
    """

    start: np.ndarray
    end: np.ndarray
    here: np.ndarray
    there: np.ndarray
    non_manifold: np.ndarray


def half_edges(welded_faces: np.ndarray, welded_count: int) -> HalfEdges:
    """The half-edges of (F, 3) uint32 faces over ``welded_count`` welded vertex ids, paired."""
    start = welded_faces.ravel()
    end = np.empty_like(welded_faces)
    end[:, :2] = welded_faces[:, 1:]
    end[:, 2] = welded_faces[:, 0]
    end = end.ravel()
    here, there, non_manifold = pair_half_edges(start, end, welded_count)
    return HalfEdges(start, end, here, there, non_manifold)


def pair_half_edges(start: np.ndarray, end: np.ndarray,
                    nw: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pair the half-edges across welded edges.

    Half-edge ``h = 3 f + k`` runs from corner k to corner k + 1 of face f; ``start``/``end``
    are its welded vertex ids (uint32). Exactly two half-edges on one welded edge are
    neighbours; an edge with one (boundary) or three or more (non-manifold) has none, nor has an
    edge whose ends weld together (a degenerate face) or a face folded onto itself.

    Returns the neighbouring pairs as two arrays of half-edges, and the non-manifold half-edges.
    """
    proper = start != end
    subset = None if proper.all() else np.flatnonzero(proper)
    if subset is not None:
        start, end = start.take(subset), end.take(subset)
    keys = pair_keys(start, end, bits_for(nw))
    if keys is not None:  # exact: one sort of the packed keys (group_pairs' first branch)
        order, keys = sort_packed(keys)
        new = key_starts(keys)
        del keys
    else:
        low = np.minimum(start, end)
        delta = np.maximum(start, end)
        delta -= low
        order, new = group_pairs(low, delta, bits_for(nw))
        del low, delta
    if subset is not None:
        order = subset.take(order)
    # same[j]: key j equals key j - 1; a pair is a run of exactly two
    same = ~new
    same = np.append(same, False)
    pair_at = np.flatnonzero(same[1:-1] & ~same[:-2] & ~same[2:])
    a, b = order.take(pair_at).astype(np.intp), order.take(pair_at + 1).astype(np.intp)
    if subset is not None:  # only a face with two corners welded together can fold onto itself
        different_faces = a // 3 != b // 3
        a, b = a.compress(different_faces), b.compress(different_faces)
    if (same[1:-1] & same[:-2]).any():  # runs of three or more: non-manifold edges
        run_starts = np.flatnonzero(new)
        lengths = np.diff(np.append(run_starts, len(order)))
        non_manifold = order.compress(np.repeat(lengths > 2, lengths)).astype(np.intp)
    else:
        non_manifold = np.zeros(0, dtype=np.intp)
    return a, b, non_manifold
