"""A huge mesh shows early (issue 16): the loader hands over a first picture built from the
parsed arrays (clustered within the triangle budget), then the full mesh of the same job;
the preview has no outline data."""

from __future__ import annotations

import time

import numpy as np

from celviewer.app.loading.loader import MeshLoader
from celviewer.core.geometry.simplify import has_outline_data, preview_mesh
from celviewer.core.io import load_mesh, read_mesh

from paths import DATA

BUNNY = DATA / "golden" / "bunny.ply"


def _results(loader: MeshLoader, timeout: float = 60.0) -> list:
    seen = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and (loader.busy or not seen):
        result = loader.poll()
        if result is not None:
            seen.append(result)
        time.sleep(0.01)
    return seen


def test_a_mesh_above_the_budget_shows_a_preview_then_the_full_mesh():
    woken = []
    loader = MeshLoader(notify=lambda: woken.append(1), triangle_budget=20_000)
    loader.open(str(BUNNY), None, 60.0)
    results = _results(loader)
    assert [r.preview for r in results] == [True, False]
    preview, full = results[0].mesh, results[1].mesh
    # the first picture is a clustered copy within about a third of the budget, cheap to draw
    assert preview.triangle_count <= 0.5 * 20_000 < full.triangle_count == 69_451
    assert not has_outline_data(preview) and has_outline_data(full)
    assert len(woken) >= 2 and not loader.busy


def test_a_mesh_within_the_budget_has_no_preview():
    loader = MeshLoader(triangle_budget=1_000_000)
    loader.open(str(BUNNY), None, 60.0)
    assert [r.preview for r in _results(loader)] == [False]


def test_preview_normals_point_like_the_full_build():
    source = read_mesh(str(BUNNY))
    preview = preview_mesh(source)
    full = load_mesh(BUNNY, crease_angle=180.0)  # fully smooth, welded
    assert np.allclose(np.linalg.norm(preview.normals, axis=1), 1.0, atol=1e-4)
    # the mean normal of each face's corners agrees in direction with the full build's
    a = preview.normals[preview.faces].mean(axis=1)
    b = full.normals[full.faces].mean(axis=1)
    agree = np.einsum("ij,ij->i", a, b) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    assert np.median(agree) > 0.99
