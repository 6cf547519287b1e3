"""Alpha-mask cut-outs take their shape from the texture's alpha in every mode: textured, cel
and flat (the colour may ignore the texture, the shape must not). Khronos's
AlphaBlendModeTest (tests/data/gltf/alphablend, CC BY 4.0) has MASK panels with cut-offs
0.25, 0.5 and 0.75 and the default in front of an opaque backdrop. In cel and flat modes
every material gets the same flat colour, so against the backdrop a cut panel cannot be
seen at all; drawn with the backdrop and the other panels left out, its shape must be the
same in every mode, and not the whole panel."""

from __future__ import annotations

import numpy as np
import pytest

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.options import Light, Settings

from paths import DATA

MASKS = ("MatCutoff25", "MatCutoff75", "MatCutoffDefault")


@pytest.fixture(scope="module")
def panels():
    """The asset with every material but the MASK panels cut away whole (alpha 0), and the
    same with the panels' texture alpha ignored (OPAQUE): what a mode that forgot the
    cut-out would draw."""
    mesh = load_mesh(DATA / "gltf" / "alphablend" / "AlphaBlendModeTest.glb")
    names = {material.name for material in mesh.source.materials}
    assert set(MASKS) <= names and {"MatBed", "MatOpaque", "MatBlend"} <= names
    for material in mesh.source.materials:
        if material.name not in MASKS:
            material.alpha_mode, material.color = "MASK", (*material.color[:3], 0.0)
    whole = load_mesh(DATA / "gltf" / "alphablend" / "AlphaBlendModeTest.glb")
    for material in whole.source.materials:
        if material.name in MASKS:
            material.alpha_mode = "OPAQUE"
        else:
            material.alpha_mode, material.color = "MASK", (*material.color[:3], 0.0)
    return mesh, whole


def _coverage(renderer, mesh, mode: str) -> np.ndarray:
    settings = Settings()
    settings.shading.mode = mode
    settings.view.msaa = 0
    settings.outline.enabled = False
    settings.lines.boundary = False
    settings.camera.azimuth, settings.camera.elevation = 0.0, 0.0
    settings.lights = [Light(vector=(0.2, 0.4, 1.0))]
    renderer.set_mesh(mesh)
    image = render_image(settings, None, (320, 240), renderer=renderer)
    return np.abs(image[..., :3].astype(int) - image[0, 0, :3].astype(int)).max(axis=-1) > 3


@pytest.mark.parametrize("mode", ["cel", "flat"])
def test_mask_panels_are_cut_by_the_texture_in_every_mode(renderer, panels, mode: str) -> None:
    mesh, whole = panels
    textured = _coverage(renderer, mesh, "textured")
    shape = _coverage(renderer, mesh, mode)
    uncut = _coverage(renderer, whole, mode)
    assert textured.sum() > 800
    # the same cut-out as textured mode draws (a pixel's difference at a few edges)
    assert (shape != textured).sum() < 0.01 * textured.sum(), (shape != textured).sum()
    # and not the whole panels: the texture's alpha removed a good part of them
    assert uncut.sum() > 1.3 * shape.sum(), (uncut.sum(), shape.sum())
