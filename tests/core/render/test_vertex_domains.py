"""The per-vertex path lights each vertex in its own material's ramp domain: a sphere whose
halves index their ramps differently (one half-Lambert, as an MToon material, one the
article's max(N.L, 0)) draws per vertex as it draws per pixel, each half in its domain."""

from __future__ import annotations

import numpy as np
import pytest
from materialfixtures import write_sphere_halves

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.options import Light, MaterialLook, Settings

SIZE = (160, 160)


@pytest.mark.parametrize("combine, colour", [("max", (1.0, 1.0, 1.0)),
                                             ("max", (1.0, 0.6, 0.6)), ("merged", None)])
def test_each_half_is_lit_per_vertex_in_its_own_domain(tmp_path, renderer, combine,
                                                       colour) -> None:
    path = write_sphere_halves(tmp_path / "halves.obj", ("article", "mtoon"), 48, 96, False)
    path.with_suffix(".mtl").write_text("newmtl article\nKd 0.8 0.8 0.8\n"
                                        "newmtl mtoon\nKd 0.8 0.8 0.8\n")
    mesh = load_mesh(path)
    renderer.set_mesh(mesh)
    settings = Settings()
    settings.view.msaa = 0
    settings.outline.enabled = False
    settings.lines.boundary = False
    settings.camera.azimuth, settings.camera.elevation = 0.0, 0.0
    settings.shading.combine = combine
    key = Light(vector=(0.0, 1.0, -0.5), color=colour or (1.0, 1.0, 1.0))
    settings.lights = [key] if colour else [key, Light(vector=(0.0, 1.0, -0.5),
                                                       color=(0.6, 0.6, 1.0))]
    settings.materials["mtoon"] = MaterialLook({"shading.ramp_domain": "half-lambert"})
    pictures = {}
    for lighting in ("pixel", "vertex"):
        settings.shading.lighting = lighting
        pictures[lighting] = render_image(settings, mesh, SIZE, renderer=renderer).astype(int)
    pixel, vertex = pictures["pixel"], pictures["vertex"]
    mesh_pixels = np.abs(pixel[..., :3] - pixel[0, 0, :3]).max(axis=2) > 0
    differ = (np.abs(pixel - vertex).max(axis=2) > 24) & mesh_pixels
    assert mesh_pixels.mean() > 0.3
    # only at a few band edges (30 % with the scene's domain for both halves)
    assert differ.sum() / mesh_pixels.sum() < 0.01, f"{differ.sum() / mesh_pixels.sum():.1%}"
