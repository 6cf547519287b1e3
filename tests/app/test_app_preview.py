"""A mesh shows early (issues 16, 29): the loader hands over a first picture built from the
parsed arrays (clustered within the triangle budget above it, the parsed mesh itself from
``PREVIEW_TRIANGLES`` up), then the full mesh of the same job; the preview has no outline
data."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from celviewer.app.loading.loader import MeshLoader
from celviewer.core.geometry import simplify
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


def test_a_mesh_within_the_budget_previews_itself(monkeypatch):
    loader = MeshLoader(triangle_budget=1_000_000)
    loader.open(str(BUNNY), None, 60.0)
    results = _results(loader)
    assert [r.preview for r in results] == [True, False]
    preview, full = results[0].mesh, results[1].mesh
    assert preview.triangle_count == full.triangle_count == 69_451
    assert np.array_equal(preview.positions, read_mesh(str(BUNNY)).positions)
    assert not has_outline_data(preview) and has_outline_data(full)


def test_a_small_mesh_has_no_preview(monkeypatch):
    monkeypatch.setattr(simplify, "PREVIEW_TRIANGLES", 70_000)  # the bunny builds quickly
    loader = MeshLoader(triangle_budget=1_000_000)
    loader.open(str(BUNNY), None, 60.0)
    assert [r.preview for r in _results(loader)] == [False]


def test_a_preview_keeps_the_files_normals_and_has_none_otherwise(tmp_path):
    source = read_mesh(str(BUNNY))  # no normals in the file: each face lit by its plane
    preview = preview_mesh(source)
    assert preview.face_normals and len(preview.normals) == 1
    with_normals = replace(source, normals=load_mesh(BUNNY).normals[:len(source.positions)])
    kept = preview_mesh(with_normals)
    assert not kept.face_normals
    assert np.allclose(kept.normals, with_normals.normals, atol=1e-6)
