"""Where a mesh's surfaces cross without sharing an edge: the segments of intersection lines.

Found on the CPU once per mesh (see docs/lines.md for why not on the GPU), in vectorised
numpy whose cost grows with the triangle count, not its square:

1. A uniform grid over the triangles' boxes, cells 1.25 times the median triangle (fewer
   entries per triangle for a few more pairs per cell: the least work, measured); a
   triangle larger than twice that goes to a coarser level (cells twice as large per level)
   where every smaller triangle is a guest, so one big face neither floods the fine grid nor
   is tested against everything. Each triangle is an entry in every cell its box touches.
2. Candidate pairs: two entries of one cell whose boxes both touch it, each pair in one cell
   only (the cell of the low corner of their boxes' overlap). Sorting a cell's entries by
   which axes it is their box's first cell on (``MASK_ORDER``) makes every entry's partners
   one run of the entries after it, so the pairs are made directly, never filtered for
   duplicates. A large level is searched in two halves that share no cell, one per thread.
3. Tests in blocks (bounded memory, a few MB: cache-sized), cheapest first: boxes overlap
   (one 64-bit addition per pair, ``boxes_meet``); no shared vertex position (neighbours
   meet along their edges, which is not a crossing); corners on both sides of each other's
   plane, both ways (float32 with an error margin, from one row per triangle); then the exact
   triangle-triangle test in float64 (each triangle cut by the other's plane, the cuts
   overlapped along the planes' common line, after Moeller 1997).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from celviewer.core.geometry.sorting import bits_for, sort_packed
from celviewer.core.geometry.weld import weld_positions

#: Candidate pairs made and tested per block: bounds the memory of the tests.
_PAIR_BLOCK = 1 << 18
#: Threads searching parts of the grid at once.
_WORKERS = min(4, os.cpu_count() or 1)
#: Cell side over the median triangle extent.
_CELL_SCALE = 1.25

#: The eight masks of an entry (bit k: its cell is its box's first cell on axis k) in the order
#: that makes each entry's partners after it in its cell one run of masks: a pair is counted
#: in the cell where, on every axis, one of the two boxes starts (masks whose union is 7);
#: then 7 pairs with every entry after it, 4 with 3, 3 with 5 and 6, 5 with 6 and 2, 6 with 1.
MASK_ORDER = (7, 4, 3, 5, 6, 2, 1, 0)
#: Entry types: a mask's rank in MASK_ORDER for a triangle of the level, 8 + it for a guest.
_TYPES = 16


def _pairs_with(first: int, second: int) -> bool:
    """Whether entries of types ``first`` and ``second`` in one cell make a pair there."""
    masks = MASK_ORDER[first % 8] | MASK_ORDER[second % 8]
    return (first < 8 or second < 8) and masks == 7


def _partner_runs() -> tuple[tuple[tuple[bool, int, int], ...], ...]:
    """Per entry type: the runs of later types in its cell it pairs with, as (from the entry
    itself, first type, last type + 1). Natives take one run among natives (MASK_ORDER's
    point) and up to three among guests."""
    rules = []
    for kind in range(_TYPES):
        runs: list[tuple[bool, int, int]] = []
        if _pairs_with(kind, kind):
            runs.append((True, kind, kind + 1))
        for other in range(kind + 1, _TYPES):
            if _pairs_with(kind, other):
                if runs and runs[-1][2] == other:
                    runs[-1] = (runs[-1][0], runs[-1][1], other + 1)
                else:
                    runs.append((False, other, other + 1))
        rules.append(tuple(runs))
    return tuple(rules)


_PARTNER_RUNS = _partner_runs()


#: Sub-cell steps of an entry's box (7 bits per bound, so a byte's top bit is free, below).
_STEPS = 127
_TOP_BITS = np.uint32(0x808080)
#: Per entry code (type << 3 | "last" bits, bit k: the cell is the box's last on axis k):
#: the bytes of the box's low corner that hold (on the other axes the cell is not the box's
#: first, so its low side is the cell's own, step 0), and the bytes of its high corner raised
#: to the cell's end (on the axes where the box goes on past the cell).
_LOW_KEPT = np.array([sum(0xFF << 8 * k for k in range(3) if MASK_ORDER[code >> 3 & 7] >> k & 1)
                      for code in range(_TYPES * 8)], dtype=np.uint32)
_HIGH_RAISED = np.array([sum(_STEPS << 8 * k for k in range(3) if not code >> k & 1)
                         for code in range(_TYPES * 8)], dtype=np.uint32)


#: ``_TOP_BITS`` in both halves of a uint64.
_TOP_BITS2 = np.uint64(0x808080_00808080)


def box_first(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """A packed box as the first of a pair: (high | 128) << 32 - low, as uint64."""
    result: np.ndarray = (high | _TOP_BITS).astype(np.uint64) << np.uint64(32)
    result -= low.astype(np.uint64)
    return result


def box_second(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """A packed box as the second of a pair: (high | 128) - low << 32, as uint64."""
    result: np.ndarray = (high | _TOP_BITS).astype(np.uint64)
    result -= low.astype(np.uint64) << np.uint64(32)
    return result


def boxes_meet(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Whether packed boxes of one cell (``_Level``), as ``box_first`` and ``box_second``,
    overlap on all three axes: per byte, (high | 128) - low keeps its top bit exactly when
    high >= low (7-bit values never borrow from the next byte), and the two packings' sum
    (modulo 2^64) is ((high_a | 128) - low_b) << 32 | ((high_b | 128) - low_a) exactly, both
    halves being differences in [0, 2^32), so one addition makes both halves of the test.
    ``first`` is overwritten."""
    first += second
    first &= _TOP_BITS2
    result: np.ndarray = first == _TOP_BITS2
    return result


class _Cells:
    """Where the boxes of some faces lie at one level: each box's first cell and span per
    axis, and its low and high corner within its first and last cell in ``_STEPS`` steps
    (rounded outwards), one byte per axis of a uint32."""

    def __init__(self, low: np.ndarray, high: np.ndarray, origin: np.ndarray, size: float,
                 dims: np.ndarray, faces: np.ndarray) -> None:
        self.faces = faces
        self.first, self.span = [], []
        self.low_steps = np.zeros(len(faces), dtype=np.uint32)
        self.high_steps = np.zeros(len(faces), dtype=np.uint32)
        for k in range(3):
            # in float64: the steps round outwards even 2^17 cells from the origin
            start = (low[:, k].take(faces) - np.float64(origin[k])) / size
            end = (high[:, k].take(faces) - np.float64(origin[k])) / size
            first = np.clip(np.floor(start), 0, dims[k] - 1)
            last = np.clip(np.floor(end), first, dims[k] - 1)
            self.low_steps |= np.clip(np.floor((start - first) * _STEPS), 0, _STEPS) \
                .astype(np.uint32) << np.uint32(8 * k)
            self.high_steps |= np.clip(np.ceil((end - last) * _STEPS), 0, _STEPS) \
                .astype(np.uint32) << np.uint32(8 * k)
            self.first.append(first.astype(np.int64))
            self.span.append((last - first).astype(np.int64))
        self.base = (self.first[0] * dims[1] + self.first[1]) * dims[2] + self.first[2]

    def entries(self, dims: np.ndarray, guest: bool,
                only: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(owner, key) of an entry per cell each box touches (``only``: of those sorted cell
        keys); key = cell << 7 | type << 3 | the "last" bits. Faces are grouped by their span
        (at most three cells per axis), so each (span, offset) is one slice of them."""
        code = (self.span[0] * 3 + self.span[1]) * 3 + self.span[2]
        by_span = np.argsort(code.astype(np.int8), kind="stable")
        ends = np.cumsum(np.bincount(code, minlength=27))
        owners_sorted, base_sorted = self.faces.take(by_span), self.base.take(by_span)
        owners, keys = [], []
        for group in range(27):
            begin = int(ends[group - 1]) if group else 0
            if ends[group] == begin:
                continue
            span = (group // 9, group // 3 % 3, group % 3)
            group_owners = owners_sorted[begin:ends[group]]
            group_base = base_sorted[begin:ends[group]]
            for dx in range(span[0] + 1):
                for dy in range(span[1] + 1):
                    for dz in range(span[2] + 1):
                        mask = int(dx == 0) | int(dy == 0) << 1 | int(dz == 0) << 2
                        last = int(dx == span[0]) | int(dy == span[1]) << 1 | \
                            int(dz == span[2]) << 2
                        kind = MASK_ORDER.index(mask) + (8 if guest else 0)
                        cell = group_base + ((dx * dims[1] + dy) * dims[2] + dz)
                        mine = group_owners
                        if only is not None:
                            hit = np.searchsorted(only, cell).clip(0, len(only) - 1)
                            inside = only.take(hit) == cell
                            cell, mine = cell.compress(inside), mine.compress(inside)
                        keys.append((cell << 7) | (kind << 3 | last))
                        owners.append(mine)
        if not keys:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        return np.concatenate(owners), np.concatenate(keys)


class _Level:
    """One level of the grid: its entries sorted by (cell, type), each entry's box packed
    within its cell (``boxes_meet``), and each entry's partners after it in its cell as runs
    (``runs``: entry, first partner, count), found from where each type's entries start in
    each cell (one count over (cell, type) in the entries' own order).

    Two entries of a cell whose boxes overlap there have overlapping boxes, and the reverse
    holds in the one cell a pair is made in (where their overlap starts), so the packed
    boxes decide the box test."""

    def __init__(self, owners: np.ndarray, keys: np.ndarray, low_steps: np.ndarray,
                 high_steps: np.ndarray) -> None:
        """``owners`` and ``keys`` sorted by key (``sort_entries``); ``keys`` is changed."""
        n = len(owners)
        self.owners = owners
        code = (keys & 127).astype(np.int16)
        low = low_steps.take(self.owners)
        low &= _LOW_KEPT.take(code)
        high = high_steps.take(self.owners)
        high |= _HIGH_RAISED.take(code)
        self.first, self.second = box_first(low, high), box_second(low, high)
        del low, high
        kinds = (code >> 3).astype(np.int8)
        del code
        keys >>= 7
        new = np.ones(n, dtype=bool)
        np.not_equal(keys[1:], keys[:-1], out=new[1:])
        del keys
        cell = np.cumsum(new, dtype=np.int32)
        del new
        cell -= 1
        present = np.bincount(kinds, minlength=_TYPES) > 0
        stride = _TYPES if present[8:].any() else 8
        group = cell.astype(np.int64) * stride
        group += kinds
        counts = np.bincount(group, minlength=(int(cell[-1]) + 1) * stride if n else 0)
        del group
        bounds = np.zeros(len(counts) + 1, dtype=np.int32)
        np.cumsum(counts, out=bounds[1:])
        del counts
        self.runs = self._runs(kinds, cell, bounds, present, stride)

    @staticmethod
    def _runs(kinds: np.ndarray, cell: np.ndarray, bounds: np.ndarray, present: np.ndarray,
              stride: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every entry's partner runs: (entry, first partner, partner count) int32 arrays."""
        entries, starts, counts = [], [], []
        for kind in range(_TYPES):
            if not present[kind]:
                continue
            mine = np.flatnonzero(kinds == kind).astype(np.int32)
            group = cell.take(mine) * np.int32(stride)
            for from_self, first, last in _PARTNER_RUNS[kind]:
                if not present[first:last].any():
                    continue
                start = mine + np.int32(1) if from_self else bounds.take(group + first)
                count = bounds.take(group + min(last, stride)) - start
                keep = count > 0
                entries.append(mine.compress(keep))
                starts.append(start.compress(keep))
                counts.append(count.compress(keep))
        if not entries:
            empty = np.zeros(0, dtype=np.int32)
            return empty, empty, empty
        return np.concatenate(entries), np.concatenate(starts), np.concatenate(counts)

    def blocks(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """The runs in slices of about ``_PAIR_BLOCK`` pairs each."""
        entries, starts, counts = self.runs
        ends = np.cumsum(counts, dtype=np.int64)
        if not len(ends):
            return []
        cuts = np.searchsorted(ends, np.arange(_PAIR_BLOCK, int(ends[-1]), _PAIR_BLOCK))
        bounds = np.unique(np.r_[0, cuts + 1, len(counts)].clip(0, len(counts)))
        return [(entries[a:b], starts[a:b], counts[a:b])
                for a, b in zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True)
                if b > a]

    def pairs(self, entries: np.ndarray, starts: np.ndarray, counts: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
        """The triangles of the runs' pairs whose boxes overlap."""
        total = int(counts.sum(dtype=np.int64))
        second = np.repeat(starts - (np.cumsum(counts, dtype=np.int32) - counts), counts)
        second += np.arange(total, dtype=np.int32)
        first = np.repeat(entries, counts)
        meet = boxes_meet(self.first.take(first), self.second.take(second))
        return self.owners.take(first.compress(meet)), self.owners.take(second.compress(meet))


def sort_entries(owners: np.ndarray, keys: np.ndarray,
                 faces: int) -> tuple[np.ndarray, np.ndarray]:
    """Entries sorted by key (cell, type): int32 owners, int64 keys."""
    owner_bits = bits_for(faces)
    top = int(keys.max()) if len(keys) else 0
    if bits_for(top + 1) + owner_bits <= 64:
        # owner and key in one uint64: one plain sort, nothing gathered after it
        packed = keys.view(np.uint64)
        packed <<= np.uint64(owner_bits)
        packed |= owners.view(np.uint64)
        del owners
        packed.sort()
        sorted_owners = (packed & np.uint64((1 << owner_bits) - 1)).astype(np.int32)
        packed >>= np.uint64(owner_bits)
        return sorted_owners, packed.view(np.int64)
    order = np.argsort(keys, kind="stable")
    return owners.take(order).astype(np.int32), keys.take(order)


def _column_min(values: np.ndarray) -> np.ndarray:
    """The least of each row of (N, 3): three columns compared, several times faster than a
    reduction over a short axis."""
    result: np.ndarray = np.minimum(np.minimum(values[:, 0], values[:, 1]), values[:, 2])
    return result


def _column_max(values: np.ndarray) -> np.ndarray:
    result: np.ndarray = np.maximum(np.maximum(values[:, 0], values[:, 1]), values[:, 2])
    return result


class _Sizes:
    """The grid's geometry: its origin, level 0's cell (the median triangle's extent) and
    each triangle's level: the first where it is at most two cells wide, so its box spans
    at most three cells per axis (each level's cells twice the last's)."""

    def __init__(self, low: np.ndarray, high: np.ndarray) -> None:
        extent = _column_max(high - low)
        positive = extent.compress(extent > 0)
        size = _CELL_SCALE * float(np.median(positive)) if len(positive) else 1.0
        self.origin = np.array([low[:, k].min() for k in range(3)], dtype=np.float32)
        self.top = np.array([high[:, k].max() for k in range(3)], dtype=np.float32)
        # cell keys and the entry index share a 64-bit sort key (sort_packed): at most 2^17
        # cells per axis
        self.size = max(size, float((self.top - self.origin).max()) / float(1 << 16), 1e-30)
        level = np.zeros(len(extent), dtype=np.int64)
        big = np.flatnonzero(extent > 2.0 * self.size)
        level[big] = np.ceil(np.log2(extent.take(big) / (2.0 * self.size)))
        # rounding may leave one just over two cells: one level up
        level[big] += extent.take(big) > 2.0 * self.size * np.exp2(level.take(big))
        self.level = level

    def cell(self, level: int) -> float:
        return self.size * 2.0 ** level

    def dims(self, level: int) -> np.ndarray:
        return ((self.top - self.origin) / np.float32(self.cell(level))).astype(np.int64) + 1

    def order(self, low: np.ndarray) -> np.ndarray:
        """The faces sorted by the level-0 cell of their box's low corner, so the triangles
        of a cell lie together in memory (the tests read them at random otherwise)."""
        dims = self.dims(0).astype(np.uint64)
        cell = [((low[:, k] - self.origin[k]) / np.float32(self.size)).astype(np.uint64)
                for k in range(3)]
        keys = (cell[0] * dims[1] + cell[1]) * dims[2] + cell[2]
        return sort_packed(keys)[0]


#: A level with more entries than this is searched in two halves (by cell), one per thread.
_SPLIT_ENTRIES = 1 << 20


def _levels(low: np.ndarray, high: np.ndarray,
            sizes: _Sizes) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """The grid's levels that hold triangles of their own (natives), each with the smaller
    triangles as guests in the natives' cells (paired with natives only), as the entries
    ``_Level`` takes: (owners, keys, low steps, high steps), a large level in two parts that
    share no cell (so each makes its own pairs, on a thread of its own)."""
    parts = []
    for level in range(int(sizes.level.max()) + 1 if len(sizes.level) else 0):
        natives = np.flatnonzero(sizes.level == level)
        if not len(natives):
            continue
        low_steps = np.zeros(len(low), dtype=np.uint32)
        high_steps = np.zeros(len(low), dtype=np.uint32)
        cell, dims = sizes.cell(level), sizes.dims(level)
        cells = _Cells(low, high, sizes.origin, cell, dims, natives)
        owners, keys = cells.entries(dims, guest=False)
        low_steps[natives], high_steps[natives] = cells.low_steps, cells.high_steps
        guests = np.flatnonzero(sizes.level < level)
        if len(guests):
            cells = _Cells(low, high, sizes.origin, cell, dims, guests)
            more_owners, more_keys = cells.entries(dims, guest=True,
                                                   only=np.unique(keys >> 7))
            owners, keys = np.concatenate([owners, more_owners]), np.concatenate([keys, more_keys])
            low_steps[guests], high_steps[guests] = cells.low_steps, cells.high_steps
        owners, keys = sort_entries(owners, keys, len(low))
        # a large level in two halves that share no cell, split where a cell starts
        middle = len(keys) // 2 if len(keys) > _SPLIT_ENTRIES and _WORKERS > 1 else 0
        if middle:
            middle = int(np.searchsorted(keys, keys[middle] >> 7 << 7))
        for begin, end in ((0, middle), (middle, len(keys))):
            if end > begin:
                parts.append((owners[begin:end], keys[begin:end], low_steps, high_steps))
    return parts


class _Faces:
    """What the tests read per triangle, in the grid's order: its welded corners (F, 3), and
    one float32 row per triangle holding all the plane test reads (``_RECORD``), so a pair's
    side of it is one gather."""

    def __init__(self, triangles: np.ndarray, welded: np.ndarray, low: np.ndarray,
                 high: np.ndarray) -> None:
        self.welded = welded  # (F, 3) int32
        record = np.empty((len(triangles), _RECORD), dtype=np.float32)
        record[:, :9] = triangles.reshape(-1, 9)
        e1 = [record[:, 3 + k] - record[:, k] for k in range(3)]
        e2 = [record[:, 6 + k] - record[:, k] for k in range(3)]
        for k in range(3):  # the cross product, as np.cross does it, a column at a time
            i, j = (k + 1) % 3, (k + 2) % 3
            np.subtract(e1[i] * e2[j], e1[j] * e2[i], out=record[:, 9 + k])
        # float32 distances to a plane are off by a few roundings of |e1| |e2| |v - p0| (the
        # cross product's terms times the corner's offset from the plane's first corner, at
        # most the two boxes' extents when they overlap): a corner nearer its plane than this
        # goes to the exact float64 test, whatever side float32 put it on
        np.sqrt((e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]) *
                (e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]), out=record[:, 12])
        record[:, 12] *= np.float32(16.0 * np.finfo(np.float32).eps)
        record[:, 13] = _column_max(high - low)
        self.record = record

    def unshared(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Whether pairs share no corner position: nine comparisons, in place."""
        corners_a, corners_b = self.welded.take(a, axis=0), self.welded.take(b, axis=0)
        shared = np.zeros(len(a), dtype=bool)
        same = np.empty(len(a), dtype=bool)
        for i in range(3):
            for j in range(3):
                np.equal(corners_a[:, i], corners_b[:, j], out=same)
                shared |= same
        return ~shared

    def straddle(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The pairs whose corners may lie on both sides of the other's plane, both ways (as
        the exact test decides it: a corner on the plane counts as above), and their rows."""
        first, second = self.record.take(a, axis=0), self.record.take(b, axis=0)
        keep = _straddles(second, first)
        keep &= _straddles(first, second)
        return keep, first, second


#: A triangle's row in ``_Faces.record``: its corners (9), its plane's normal (3), the
#: normal's error bound per unit of distance (1) and its box's extent (1).
_RECORD = 14


def _straddles(points: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """Whether the corners of rows ``points`` may lie on both sides of rows ``plane``'s
    planes (float32, with the error margin of ``_Faces``)."""
    margin = plane[:, 13] + points[:, 13]
    margin *= plane[:, 12]
    below = np.zeros(len(points), dtype=bool)
    above = np.zeros(len(points), dtype=bool)
    for k in range(3):
        side = (points[:, 3 * k] - plane[:, 0]) * plane[:, 9]
        side += (points[:, 3 * k + 1] - plane[:, 1]) * plane[:, 10]
        side += (points[:, 3 * k + 2] - plane[:, 2]) * plane[:, 11]
        below |= side < margin
        side += margin
        above |= side >= 0
    result: np.ndarray = below & above
    return result


def _candidates(faces: _Faces, a: np.ndarray, b: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The pairs of a block whose boxes overlap that pass the other cheap tests, and their
    triangles (P, 3, 3) in float64 for the exact test."""
    keep = faces.unshared(a, b)
    a, b = a.compress(keep), b.compress(keep)
    keep, first, second = faces.straddle(a, b)
    triangles = [rows.compress(keep, axis=0)[:, :9].astype(np.float64).reshape(-1, 3, 3)
                 for rows in (first, second)]
    return a.compress(keep), b.compress(keep), triangles[0], triangles[1]


def _cut(distance: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                        np.ndarray, np.ndarray]:
    """Where each triangle crosses the other's plane, from the signed ``distance`` (P, 3) of
    its corners: whether it does, its lone corner (on the other side from the other two), the
    far ends of the lone corner's two edges, and how far along each edge the cuts are."""
    below = distance < 0  # a corner on the plane counts as above: no double crossings
    crosses = (below[:, 0] | below[:, 1] | below[:, 2]) & ~(below[:, 0] & below[:, 1] & below[:, 2])
    lone = np.where(below[:, 0] == below[:, 1], 2, np.where(below[:, 0] == below[:, 2], 1, 0))
    rows = np.arange(len(distance))
    ends, fractions = [], []
    for step in (1, 2):
        other = (lone + step) % 3
        d0, d1 = distance[rows, lone], distance[rows, other]
        fractions.append(d0 / np.where(d0 - d1 == 0, 1.0, d0 - d1))
        ends.append(other)
    return crosses, lone, ends[0], ends[1], fractions[0], fractions[1]


def _along(values: np.ndarray, lone: np.ndarray, other: np.ndarray,
           fraction: np.ndarray) -> np.ndarray:
    """The cut on edge (lone, other) of per-corner ``values`` (P, 3) or (P, 3, 3)."""
    rows = np.arange(len(values))
    start, end = values[rows, lone], values[rows, other]
    if values.ndim == 3:
        fraction = fraction[:, None]
    result: np.ndarray = start + (end - start) * fraction
    return result


def triangle_segments(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """The (S, 2, 3) segments where triangles ``first[i]`` and ``second[i]`` (P, 3, 3) cross;
    coplanar and touching pairs give none."""
    return _crossings(first, second)[0]


def _crossings(first: np.ndarray, second: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(S, 2, 3) segments of the pairs that cross, and which pairs (P,) those are. The cuts'
    overlap is found on their positions along the planes' common line (the corners projected
    on it); only the pairs that cross get points."""
    n1 = np.cross(first[:, 1] - first[:, 0], first[:, 2] - first[:, 0])
    n2 = np.cross(second[:, 1] - second[:, 0], second[:, 2] - second[:, 0])
    d_first = np.einsum("pkj,pj->pk", first - second[:, :1], n2)   # first's corners, plane 2
    d_second = np.einsum("pkj,pj->pk", second - first[:, :1], n1)  # second's corners, plane 1
    full1, full2 = _cut(d_first), _cut(d_second)
    direction = np.cross(n1, n2)
    ok = full1[0] & full2[0] & (np.einsum("ij,ij->i", direction, direction) > 0)
    where = np.flatnonzero(ok)
    first, second, direction = first.take(where, axis=0), second.take(where, axis=0), \
        direction.take(where, axis=0)
    # (lone corner, its edges' far ends, the cuts' fractions) of the pairs that cross
    cut1 = tuple(part.take(where) for part in full1[1:])
    cut2 = tuple(part.take(where) for part in full2[1:])
    along = []
    for triangle, (lone, end1, end2, t1, t2) in ((first, cut1), (second, cut2)):
        height = np.einsum("pkj,pj->pk", triangle, direction)
        along.append((_along(height, lone, end1, t1), _along(height, lone, end2, t2)))
    (a1, b1), (a2, b2) = along
    lo1, hi1 = np.minimum(a1, b1), np.maximum(a1, b1)
    lo2, hi2 = np.minimum(a2, b2), np.maximum(a2, b2)
    meets = np.maximum(lo1, lo2) < np.minimum(hi1, hi2)
    ok[where] = meets
    keep = np.flatnonzero(meets)

    def point(triangle: np.ndarray, cut: tuple[np.ndarray, ...], end: int) -> np.ndarray:
        lone, other, fraction = cut[0], cut[1 + end], cut[3 + end]
        return _along(triangle.take(keep, axis=0), lone.take(keep), other.take(keep),
                      fraction.take(keep))

    a1, b1, a2, b2 = a1.take(keep), b1.take(keep), a2.take(keep), b2.take(keep)
    points1 = (point(first, cut1, 0), point(first, cut1, 1))
    points2 = (point(second, cut2, 0), point(second, cut2, 1))
    swap1, swap2 = a1 > b1, a2 > b2
    lo1, hi1 = np.where(swap1, b1, a1), np.where(swap1, a1, b1)
    lo2, hi2 = np.where(swap2, b2, a2), np.where(swap2, a2, b2)
    p_lo1 = np.where(swap1[:, None], points1[1], points1[0])
    p_hi1 = np.where(swap1[:, None], points1[0], points1[1])
    p_lo2 = np.where(swap2[:, None], points2[1], points2[0])
    p_hi2 = np.where(swap2[:, None], points2[0], points2[1])
    start = np.where((lo1 >= lo2)[:, None], p_lo1, p_lo2)
    end = np.where((hi1 <= hi2)[:, None], p_hi1, p_hi2)
    # two triangles that touch at a point (edges crossing in a mirror plane) may overlap by
    # a rounding along the line: a segment of no length is no crossing
    length = (start != end).any(axis=1)
    ok[where.take(keep)] = length
    return np.stack([start, end], axis=1).compress(length, axis=0), ok


def intersection_segments(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(S, 2, 3) float32 segments where the mesh's triangles cross, leaving out pairs that
    share a vertex position (neighbours meet along their edge; that is not a crossing)."""
    return crossing_faces(positions, faces)[0]


def crossing_faces(positions: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``intersection_segments`` and the (S, 2) int64 pair of faces each segment lies on."""
    faces = np.asarray(faces, dtype=np.int64)
    none = (np.zeros((0, 2, 3), dtype=np.float32), np.zeros((0, 2), dtype=np.int64))
    if not len(faces):
        return none
    positions32 = np.ascontiguousarray(positions, dtype=np.float32)
    # positions welded exactly, so split copies of one corner count as shared
    welded = weld_positions(positions32)[0].astype(np.int32).take(faces)
    triangles = positions32.take(faces, axis=0)
    low, high = _column_min(triangles), _column_max(triangles)
    sizes = _Sizes(low, high)
    order = sizes.order(low)
    sizes.level = sizes.level.take(order)
    low, high = low.take(order, axis=0), high.take(order, axis=0)
    grid = _Faces(triangles.take(order, axis=0), welded.take(order, axis=0), low, high)

    def search(owners: np.ndarray, keys: np.ndarray, low_steps: np.ndarray,
               high_steps: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        level = _Level(owners, keys, low_steps, high_steps)
        del owners, keys
        found = []
        for runs in level.blocks():
            a, b, first, second = _candidates(grid, *level.pairs(*runs))
            segments, ok = _crossings(first, second)
            found.append((segments.astype(np.float32),
                          np.stack([a.compress(ok), b.compress(ok)], axis=1)))
        return found

    # numpy lets go of the GIL in its loops: parts on every core (the answer's order is the
    # parts', whatever thread ends first)
    parts = _levels(low, high, sizes)
    with ThreadPoolExecutor(max_workers=_WORKERS) as pool:
        futures = [pool.submit(search, *part) for part in parts]
        del parts
        results = [found for future in futures for found in future.result()]
    if not results:
        return none
    pairs = order.take(np.concatenate([found for _, found in results]))
    pairs.sort(axis=1)
    return np.ascontiguousarray(np.concatenate([segments for segments, _ in results])), \
        pairs.astype(np.int64)
