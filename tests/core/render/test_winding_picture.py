"""A mesh wound against its own normals is drawn as its normals say (geometry/winding.py):
the reversed Suzanne's picture is the original's, within the golden tolerance."""

from __future__ import annotations

from dataclasses import replace

from celviewer.core.io import build_render_mesh, read_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.options import Settings

from imagecompare import allowed_bad_pixels, compare_images


def test_reversed_suzanne_is_drawn_as_the_original(renderer, meshes_dir):
    settings = Settings()
    settings.view.msaa = 0
    suzanne = read_mesh(meshes_dir / "suzanne.obj")
    reversed_ = replace(suzanne, faces=suzanne.faces[:, ::-1].copy(), warnings=[])
    pictures = []
    for source in (suzanne, reversed_):
        renderer.set_mesh(build_render_mesh(source))
        pictures.append(render_image(settings, None, (160, 120), renderer=renderer))
    _, bad, mesh_pixels = compare_images(*pictures)
    # the golden tolerance (tests/imagecompare.py): the outlines and the lit side included
    assert mesh_pixels > 3000
    assert bad <= allowed_bad_pixels(mesh_pixels), f"{bad} of {mesh_pixels} pixels differ"
    assert len(reversed_.warnings) == 1
