"""A first picture without normals (``RenderMesh.face_normals``: each face lit by its own
plane, from the position's screen derivatives) draws like the full build, with either
lighting path, at no preparation cost."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from celviewer.core.geometry.simplify import preview_mesh
from celviewer.core.io import load_mesh, read_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.options import Settings

pytestmark = pytest.mark.gl

SIZE = (320, 240)


def settings() -> Settings:
    result = Settings()
    result.outline.enabled = False
    result.lines.boundary = False
    result.view.msaa = 0
    result.camera.azimuth = 20.0
    return result


def test_faces_lit_by_their_planes_draw_like_the_built_normals(renderer, data_dir) -> None:
    path = data_dir / "golden" / "bunny.ply"
    renderer.set_mesh(load_mesh(path))
    full = render_image(settings(), None, SIZE, renderer=renderer).astype(int)
    renderer.set_mesh(preview_mesh(read_mesh(path)))
    first = render_image(settings(), None, SIZE, renderer=renderer).astype(int)
    mesh = (full != full[0, 0]).any(axis=-1)
    assert mesh.sum() > 10_000
    assert np.array_equal(mesh, (first != first[0, 0]).any(axis=-1))  # same coverage
    same = (np.abs(full - first).max(axis=-1) <= 2)[mesh].mean()
    assert same > 0.9, same  # the same bands, but on faces instead of smooth normals
    vertex_lit = replace(settings(), shading=replace(settings().shading, lighting="vertex"))
    assert np.array_equal(render_image(vertex_lit, None, SIZE, renderer=renderer), first)
