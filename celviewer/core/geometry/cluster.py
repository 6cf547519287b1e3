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
    cells = ((positions - low) * scale).astype(np.int64)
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


def clustered_source(source: SourceMesh, target: int) -> SourceMesh:
    """``source`` with about ``target`` triangles by vertex clustering (see the module).

    Vertex colours are averaged per cell and material runs are kept; UVs, textures and file
    normals are dropped (the first picture is cel-shaded from its own vertex normals)."""
    positions = np.asarray(source.positions, dtype=np.float32)
    faces = np.asarray(source.faces)
    if len(faces) <= target or len(positions) == 0:
        return source
    low = positions.min(axis=0)
    extent = float((positions.max(axis=0) - low).max()) or 1.0
    grid = _grid_for(positions, low, extent, target)
    _cells, inverse = np.unique(_cell_ids(positions, low, extent, grid), return_inverse=True)
    inverse = inverse.reshape(-1)
    count = len(_cells)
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
