"""Golden images: one or more per section of the article, on real meshes.

Rendered small (160x120) on llvmpipe and compared with ``tests/baselines`` with
the tolerance stated in ``imagecompare`` (at most 0.4 % of pixels off by more
than 8/255).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.core.shading.ramp import PRESETS
from celviewer.options import Light, Settings

from imagecompare import compare_to_baseline

SIZE = (160, 120)
FANDISK_VIEW = {"camera.azimuth": -50.0, "camera.elevation": 30.0}


@dataclass(frozen=True)
class Case:
    name: str
    mesh: str
    texture: str | None = None
    edits: dict = field(default_factory=dict)
    lights: tuple[Light, ...] = (Light(),)


CASES = [
    # 2.1: lighting and blending off, the painted vertex colours as they are.
    Case("2.1-flat-vertex-colours", "golden/suzanne-painted.ply",
         edits={"shading.mode": "flat", "outline.enabled": False}),
    # 2.2: one directional light through the sharp lighting map, per pixel and per vertex.
    Case("2.2-cel-directional-pixel", "meshes/suzanne.obj", edits={"outline.enabled": False}),
    Case("2.2-cel-directional-vertex", "meshes/suzanne.obj",
         edits={"outline.enabled": False, "shading.lighting": "vertex"}),
    Case("2.2-cel-vertex-colours", "golden/suzanne-painted.ply",
         edits={"outline.enabled": False}),
    # 2.3: a positional light whose radius leaves the far side unlit.
    Case("2.3-positional-radius", "meshes/fandisk.obj",
         edits={"outline.enabled": False, **FANDISK_VIEW},
         lights=(Light(kind="point", vector=(0.6, 0.5, 0.9), radius=1.3),)),
    Case("2.3-positional-radius-vertex", "meshes/fandisk.obj",
         edits={"outline.enabled": False, "shading.lighting": "vertex", **FANDISK_VIEW},
         lights=(Light(kind="point", vector=(0.6, 0.5, 0.9), radius=1.3),)),
    # 2.4: outlines and highlights, each method, on a CAD part and a scan.
    Case("2.4-outline-backface-fandisk", "meshes/fandisk.obj",
         edits={"outline.method": "backface", **FANDISK_VIEW}),
    Case("2.4-outline-silhouette-fandisk", "meshes/fandisk.obj",
         edits={"outline.method": "silhouette", **FANDISK_VIEW}),
    Case("2.4-outline-hull-fandisk", "meshes/fandisk.obj",
         edits={"outline.method": "hull", **FANDISK_VIEW}),
    Case("2.4-crease-off-fandisk", "meshes/fandisk.obj",
         edits={"mesh.crease_angle": 0.0, **FANDISK_VIEW}),
    Case("2.4-outline-backface-bunny", "golden/bunny.ply",
         edits={"outline.method": "backface", "camera.azimuth": 20.0}),
    Case("2.4-outline-silhouette-bunny", "golden/bunny.ply", edits={"camera.azimuth": 20.0}),
    Case("2.4-outline-thick-suzanne", "meshes/suzanne.obj",
         edits={"outline.width": 6.0, "outline.color": (0.1, 0.1, 0.4, 1.0)}),
    # 3.1: the ramp value modulates the real texture.
    Case("3.1-textured-spot", "meshes/spot.obj", "meshes/spot_texture.png",
         edits={"shading.mode": "textured", "camera.azimuth": 35.0, "camera.elevation": 10.0}),
    Case("3.1-textured-spot-msaa", "meshes/spot.obj", "meshes/spot_texture.png",
         edits={"shading.mode": "textured", "view.msaa": 4, "camera.azimuth": 35.0}),
    # 6: several lights, the brightest wins; and the alternative, sum then quantise.
    Case("6-two-lights-max", "meshes/suzanne.obj",
         lights=(Light(vector=(-1.0, 0.3, 0.4)), Light(kind="point", vector=(0.9, -0.2, 0.9),
                                                        radius=1.6))),
    Case("6-two-lights-sum", "meshes/suzanne.obj", edits={"shading.combine": "sum"},
         lights=(Light(vector=(-1.0, 0.3, 0.4)), Light(kind="point", vector=(0.9, -0.2, 0.9),
                                                        radius=1.6))),
    # Ramp presets an artist would pick, RGB included.
    Case("ramp-warm-cool", "meshes/suzanne.obj", edits={"ramp.texels": "warm-cool"}),
    Case("ramp-nehe-transparent", "meshes/suzanne.obj",
         edits={"ramp.texels": "nehe", "view.transparent": True}),
]


def case_settings(case: Case) -> Settings:
    settings = Settings()
    settings.view.msaa = 0
    settings.lights = list(case.lights)
    for path, value in case.edits.items():
        section, name = path.split(".")
        if path == "ramp.texels":
            value = PRESETS[value].to_settings()
        setattr(getattr(settings, section), name, value)
    return settings


_meshes: dict[tuple, object] = {}


def case_mesh(data_dir, case: Case):
    key = (case.mesh, case.texture, case_settings(case).mesh.crease_angle)
    if key not in _meshes:
        texture = data_dir / case.texture if case.texture else None
        _meshes[key] = load_mesh(data_dir / case.mesh, texture=texture,
                                 crease_angle=case_settings(case).mesh.crease_angle)
    return _meshes[key]


@pytest.mark.parametrize("case", CASES, ids=[case.name for case in CASES])
def test_golden(renderer, data_dir, case):
    renderer.set_mesh(case_mesh(data_dir, case))
    image = render_image(case_settings(case), None, SIZE, renderer=renderer)
    compare_to_baseline(case.name, image)
