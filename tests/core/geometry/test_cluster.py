"""A huge mesh's first picture (issue 16): vertex clustering to about the triangle budget,
material runs and vertex colours kept, the silhouette where the full mesh's is."""

from __future__ import annotations

import numpy as np

from celviewer.bench.meshes import displaced_sphere, source_mesh
from celviewer.core.geometry.cluster import clustered_source
from celviewer.core.meshdata import Material


def test_clustering_comes_near_the_budget_and_keeps_the_shape() -> None:
    source = source_mesh(displaced_sphere(200_000))
    for target in (5_000, 40_000):
        copy = clustered_source(source, target)
        assert 0.4 * target <= len(copy.faces) <= 1.5 * target
        assert copy.faces.max() < len(copy.positions) and copy.uvs is None
        # every clustered vertex lies near the full surface (within a grid cell)
        radius = np.linalg.norm(copy.positions, axis=1)
        full = np.linalg.norm(source.positions, axis=1)
        assert full.min() - 0.05 < radius.min() and radius.max() < full.max() + 0.01
    assert clustered_source(source, 10 ** 6) is source  # within the budget: as it is


def test_material_runs_and_colours_follow_the_kept_faces() -> None:
    source = source_mesh(displaced_sphere(50_000))
    half = len(source.faces) // 2
    source.materials = [Material("a", color=(1, 0, 0, 1)), Material("b", color=(0, 0, 1, 1))]
    source.material_spans = [(0, 0, half), (1, half, len(source.faces) - half)]
    source.colors = np.tile(np.float32([0.5, 0.25, 1.0, 1.0]), (len(source.positions), 1))
    copy = clustered_source(source, 5_000)
    spans = copy.material_spans
    assert [s[0] for s in spans] == [0, 1] and spans[0][1] == 0
    assert spans[0][2] + spans[1][2] == len(copy.faces) and spans[1][1] == spans[0][2]
    assert np.allclose(copy.colors, [0.5, 0.25, 1.0, 1.0])


def test_the_table_of_cells_numbers_them_as_a_sort_does(monkeypatch) -> None:
    """The occupied cells through a table of every cell (small grids) and through
    ``np.unique`` (grids too large for a table) give the same copy, to the bit."""
    from celviewer.core.geometry import cluster

    source = source_mesh(displaced_sphere(60_000))
    for target in (2_000, 20_000):
        table = clustered_source(source, target)
        monkeypatch.setattr(cluster, "_DENSE_CELLS", 0)
        sorted_ = clustered_source(source, target)
        monkeypatch.undo()
        assert table.positions.dtype == sorted_.positions.dtype == np.float32
        assert np.array_equal(table.positions, sorted_.positions)
        assert table.faces.dtype == sorted_.faces.dtype and np.array_equal(table.faces,
                                                                           sorted_.faces)
