"""Golden images of multi-material assets the tests make themselves (materialfixtures.py):
each material's own texture and colour, a cut-out, a blended pane, a culled single-sided
face, and per-material overrides. Compared like test_golden's (imagecompare)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from materialfixtures import Quad, checker, solid, write_glb, write_two_material_obj

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.options import LINE_TYPES, Light, MaterialLook, Settings

from imagecompare import compare_to_baseline

SIZE = (160, 120)


def _stripes() -> np.ndarray:
    image = np.zeros((8, 8, 4), np.uint8)
    image[:] = (250, 210, 60, 255)
    image[::2] = (40, 120, 220, 255)
    return image


def _glb(folder: Path) -> Path:
    return write_glb(folder / "materials.glb", [
        Quad((-0.7, 0.0, 0.0), texture=_stripes(), name="stripes", double_sided=True),
        Quad((0.7, 0.0, 0.0), texture=checker(8, 4, on=(30, 200, 90, 255),
                                              off=(0, 0, 0, 0)),
             name="lace", alpha_mode="MASK", alpha_cutoff=0.5, double_sided=True),
        Quad((0.0, -0.3, 0.4), size=0.8, texture=solid((230, 60, 60, 110)), name="glass",
             alpha_mode="BLEND", double_sided=True),
        Quad((0.0, 0.8, -0.2), size=0.6, color=(0.8, 0.5, 1.0, 1.0), name="tinted",
             vertex_colors=(1.0, 1.0, 0.5, 1.0)),
        Quad((0.0, -0.9, -0.2), size=0.5, texture=solid((255, 255, 255, 255)), name="back",
             flip=True),  # single-sided and facing away: culled
    ])


def _settings(**outline) -> Settings:
    settings = Settings()
    settings.view.msaa = 0
    settings.shading.mode = "textured"
    settings.camera.azimuth = 20.0
    settings.camera.elevation = 10.0
    settings.lights = [Light(vector=(0.3, 0.5, 1.0))]
    for key, value in outline.items():
        setattr(settings.outline, key, value)
    return settings


CASES = {
    "materials-glb-silhouette": ("glb", {"method": "silhouette"}, {}),
    "materials-glb-hull-cel": ("glb", {"method": "hull"}, {}),
    "materials-obj-overrides": ("obj", {"method": "silhouette", "width": 2.0}, {
        "left": MaterialLook({"ramp.texels": [(0.3, 0.3, 0.4), (1.0, 1.0, 1.0)],
                              "ramp.stops": [], "outline.color": (0.9, 0.1, 0.6, 1.0),
                              "outline.width": 5.0}),
        "right": MaterialLook({"outline.enabled": False, "shading.shade_color": (
            0.2, 0.1, 0.5, 1.0), **{f"lines.{kind}": False for kind in LINE_TYPES}})}),
}


@pytest.mark.parametrize("name", list(CASES))
def test_golden_materials(renderer, tmp_path: Path, name: str) -> None:
    kind, outline, overrides = CASES[name]
    if kind == "glb":
        mesh = load_mesh(_glb(tmp_path))
    else:
        mesh = load_mesh(write_two_material_obj(tmp_path, _stripes(),
                                                checker(8, 2, on=(200, 80, 40, 255),
                                                        off=(240, 240, 230, 255))))
    settings = _settings(**outline)
    if name.endswith("-cel"):
        settings.shading.mode = "cel"
    settings.materials = dict(overrides)
    renderer.set_mesh(mesh)
    image = render_image(settings, None, SIZE, renderer=renderer)
    compare_to_baseline(name, image)
