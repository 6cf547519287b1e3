"""A huge mesh's first picture: vertex clustering down to about the triangle budget.

The first picture has to be cheap twice: to make (it is on the way to the first frame) and
to draw (while the full build runs, every UI frame may redraw it, and a frame of 4M
triangles takes seconds on llvmpipe). Clustering snaps every vertex to a cell of a uniform
grid, merges the vertices of a cell at their mean and drops the faces that collapse: a few
numpy passes over the parsed arrays (about a tenth of meshoptimizer's sloppy simplifier on
4M triangles), coarse but faithful to the silhouette at the grid's resolution. The
meshoptimizer copy (``simplify.reduced_mesh``) replaces it for moving frames once the full
mesh is in.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from celviewer.core.meshdata import SourceMesh

#: The grid of the first count of occupied cells, which sizes the real grid.
_PROBE_GRID = 32


def _cell_ids(positions: np.ndarray, low: np.ndarray, extent: float, grid: int) -> np.ndarray:
    scale = (grid - 1e-3) / extent
    cells = ((positions - low) * scale).astype(np.int32 if grid ** 3 < 2 ** 31 else np.int64)
    ids: np.ndarray = (cells[:, 0] * grid + cells[:, 1]) * grid + cells[:, 2]
    return ids


def _grid_for(positions: np.ndarray, low: np.ndarray, extent: float, target: int) -> int:
    """A grid whose occupied cells number about ``target / 2`` (a closed surface has about
    two triangles per vertex): occupied cells grow with the square of the grid on a
    surface, so one count on a coarse grid sizes it."""
    occupied = int(np.count_nonzero(np.bincount(_cell_ids(positions, low, extent, _PROBE_GRID),
                                                minlength=_PROBE_GRID ** 3)))
    grid = _PROBE_GRID * np.sqrt(max(target, 2) / 2 / max(occupied, 1))
    return int(np.clip(grid, 2, 2 ** 20))


#: Grids up to this many cells number the occupied ones through a table of every cell.
_DENSE_CELLS = 1 << 24


def _compact(ids: np.ndarray, cells: int) -> tuple[np.ndarray, int]:
    """Each id's rank among the distinct ids, and their number: ``np.unique``'s inverse,
    through a table of every cell where the grid is small enough (a count and a running
    sum over the cells instead of a sort of the vertices)."""
    if cells > _DENSE_CELLS:
        distinct, inverse = np.unique(ids, return_inverse=True)
        return inverse.reshape(-1), len(distinct)
    occupied = np.bincount(ids, minlength=cells).astype(bool)
    rank = np.cumsum(occupied, dtype=np.int32) - 1
    return rank[ids], int(rank[-1]) + 1 if cells else 0


def clustered_source(source: SourceMesh, target: int) -> SourceMesh:
    """``source`` with about ``target`` triangles by vertex clustering (see the module).

    Vertex colours are averaged per cell and material runs are kept; UVs, textures and file
    normals are dropped (the first picture is cel-shaded from its own vertex normals)."""
    positions = np.asarray(source.positions, dtype=np.float32)
    faces = np.asarray(source.faces)
    if len(faces) <= target or len(positions) == 0:
        return source
    # per column: axis-0 reductions of (n, 3) are twenty times slower (23 ms at 650k vertices)
    low = np.array([positions[:, c].min() for c in range(3)], dtype=np.float32)
    high = np.array([positions[:, c].max() for c in range(3)], dtype=np.float32)
    extent = float((high - low).max()) or 1.0
    grid = _grid_for(positions, low, extent, target)
    inverse, count = _compact(_cell_ids(positions, low, extent, grid), grid ** 3)
    weight = np.bincount(inverse, minlength=count).astype(np.float64)[:, None]

    def mean(rows: np.ndarray) -> np.ndarray:
        sums = np.stack([np.bincount(inverse, weights=rows[:, k], minlength=count)
                         for k in range(rows.shape[1])], axis=1)
        return (sums / weight).astype(np.float32)

    mapped = inverse[faces]
    kept = (mapped[:, 0] != mapped[:, 1]) & (mapped[:, 1] != mapped[:, 2]) \
        & (mapped[:, 0] != mapped[:, 2])
    spans = []
    if source.material_spans:
        running = np.concatenate([[0], np.cumsum(kept)])
        first_kept = 0
        for material, first, run in source.material_spans:
            kept_here = int(running[first + run] - running[first])
            spans.append((material, first_kept, kept_here))
            first_kept += kept_here
    colors = None if source.colors is None else mean(np.asarray(source.colors, np.float32))
    materials = [replace(m, texture=None, texture_name=None) for m in source.materials]
    return replace(source, positions=mean(positions), faces=mapped[kept].astype(np.uint32),
                   normals=None, uvs=None, colors=colors, texture=None, texture_name=None,
                   materials=materials, material_spans=spans, warnings=[])
