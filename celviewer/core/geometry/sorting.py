"""Sort and grouping kernels: put equal keys next to each other, fast, on millions of rows.

The welder and the half-edge pairing are built on these; they pack key and index into one
uint64 and use ``np.sort``, several times faster than ``np.argsort``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def bits_for(count: int) -> int:
    """Bits needed for the numbers 0 .. count - 1."""
    return max(1, (count - 1).bit_length())


_INDEX_BLOCK = 1 << 20  # indices packed per block in sort_packed


def sort_packed(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Argsort of uint64 keys that leave room for the element index in their top bits.

    Key and index are packed into one uint64 and sorted with ``np.sort``, several times faster
    than ``np.argsort`` on millions of elements; equal keys come out in index order.
    Returns the order and the sorted keys, which are ``keys`` itself, overwritten: packing in
    place (and the index a block at a time) keeps the largest arrays of a build from doubling.
    """
    n = len(keys)
    shift = np.uint64(bits_for(n))
    packed = keys
    packed <<= shift
    for begin in range(0, n, _INDEX_BLOCK):
        packed[begin:begin + _INDEX_BLOCK] |= np.arange(begin, min(begin + _INDEX_BLOCK, n),
                                                        dtype=np.uint64)
    packed.sort()
    # the order a block at a time, as int32 where it fits: half the largest array of a build
    order = np.empty(n, dtype=np.int32 if n < 2**31 else np.intp)
    mask = (np.uint64(1) << shift) - np.uint64(1)
    for begin in range(0, n, _INDEX_BLOCK):
        order[begin:begin + _INDEX_BLOCK] = packed[begin:begin + _INDEX_BLOCK] & mask
    packed >>= shift
    return order, packed


def key_starts(*sorted_columns: np.ndarray) -> np.ndarray:
    """True where a sorted key differs from the one before it."""
    n = len(sorted_columns[0])
    new = np.ones(n, dtype=bool)
    if n > 1:
        same = np.ones(n - 1, dtype=bool)
        for column in sorted_columns:
            same &= column[1:] == column[:-1]
        new[1:] = ~same
    return new


def group_hashed(hashes: np.ndarray, exact: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """An order that puts equal keys next to each other, and where each new key starts.

    For keys too wide to pack with an index (``exact`` are the key's columns, ``hashes`` a uint64
    hash of them): the top bits of the hash are sorted instead. Hash collisions show up as equal
    hashes with different keys side by side; only those runs are re-sorted exactly.
    """
    n = len(hashes)
    if n == 0:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=bool)
    bits = bits_for(n)
    order, truncated = sort_packed(hashes >> np.uint64(bits))
    new = key_starts(*(column.take(order) for column in exact))
    new_hash = key_starts(truncated)
    collided = new & ~new_hash
    if collided.any():
        run = np.cumsum(new_hash) - 1
        bad_run = np.zeros(int(run[-1]) + 1, dtype=bool)
        bad_run[run[collided]] = True
        where = np.flatnonzero(bad_run[run])
        sub = order[where]
        # lexsort's last key is primary: runs stay in place and are sorted by key inside
        keys = [column[sub] for column in reversed(exact)] + [run[where]]
        resorted = np.lexsort(keys)
        order[where] = sub.take(resorted)
        # only those runs change; each starts a new hash, so what is before it does not matter
        new[where] = new_hash.take(where) | key_starts(*(key.take(resorted) for key in keys[:-1]))
    return order, new


def pair_keys(start: np.ndarray, end: np.ndarray, bits: int) -> np.ndarray | None:
    """``group_pairs``' packed keys of the edges (start, end) when they fit exactly (the
    common case: a mesh whose vertex order has any locality), made a block at a time so that
    no full-size ``low`` or ``delta`` is needed; None when they do not fit."""
    n = len(start)
    kept = 64 - bits_for(n) - bits
    largest = 0
    for begin in range(0, n, _INDEX_BLOCK):
        a, b = start[begin:begin + _INDEX_BLOCK], end[begin:begin + _INDEX_BLOCK]
        largest = max(largest, int((np.maximum(a, b) - np.minimum(a, b)).max(initial=0)))
    if largest >= 1 << kept:
        return None
    keys = np.empty(n, dtype=np.uint64)
    for begin in range(0, n, _INDEX_BLOCK):
        a, b = start[begin:begin + _INDEX_BLOCK], end[begin:begin + _INDEX_BLOCK]
        low = np.minimum(a, b)
        block = keys[begin:begin + _INDEX_BLOCK]
        block[:] = low
        block <<= np.uint64(kept)
        block |= np.maximum(a, b) - low
    return keys


def group_pairs(low: np.ndarray, delta: np.ndarray,
                bits: int) -> tuple[np.ndarray, np.ndarray]:
    """An order that puts equal (low, high) pairs next to each other, and where each new pair
    starts; ``low`` and ``delta = high - low`` are uint32, ``high`` is below ``2**bits``.

    One sort of (low, delta, index) packed into a uint64. On a mesh whose vertex order has
    any locality the differences are small enough to fit and the order is exactly by (low, high);
    when they are not (a shuffled mesh of millions of triangles) only their low bits are sorted and
    the rare runs where that puts different pairs together are sorted exactly (``group_hashed``).
    Either way the order follows ``low``, so the gathers that follow stay local. This is about
    three times faster than two exact passes (a radix sort) over the half-edges.
    """
    n = len(low)
    if n == 0:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=bool)
    index_bits = bits_for(n)
    kept = 64 - index_bits - bits  # bits left for delta (bits and index_bits are <= 32)
    exact = int(delta.max()) < 1 << kept
    keys = low.astype(np.uint64)
    keys <<= np.uint64(kept)
    if exact:
        keys |= delta
        order, keys = sort_packed(keys)
        return order, key_starts(keys)
    keys |= delta & np.uint32((1 << kept) - 1)  # kept < 32 here, as delta < 2**32
    keys <<= np.uint64(index_bits)  # group_hashed sorts hashes >> index_bits
    return group_hashed(keys, (low, delta))
