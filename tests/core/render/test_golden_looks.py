"""Golden images of the look terms: every look preset on Suzanne, and the terms per vertex,
in textured mode and with coloured lights (same size and tolerance as test_golden)."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest
from test_golden import SIZE

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.look import LOOK_PRESETS, apply_look
from celviewer.options import Light, Settings

from imagecompare import compare_to_baseline

RED_AND_BLUE = (Light(vector=(-1.0, 0.3, 0.6), color=(1.0, 0.35, 0.3)),
                Light(kind="point", vector=(0.9, 0.2, 0.9), radius=1.8, color=(0.3, 0.5, 1.0),
                      intensity=0.8))


@dataclass(frozen=True)
class Case:
    name: str
    look: str
    mesh: str = "meshes/suzanne.obj"
    texture: str | None = None
    edits: dict = field(default_factory=dict)
    lights: tuple[Light, ...] = (Light(),)


CASES = [
    *(Case(f"look-{name}", name) for name in LOOK_PRESETS),
    Case("look-anime-vertex", "anime", edits={"shading.lighting": "vertex"}),
    Case("look-anime-textured-spot", "anime", "meshes/spot.obj", "meshes/spot_texture.png",
         edits={"shading.mode": "textured", "camera.azimuth": 35.0, "camera.elevation": 10.0}),
    Case("look-coloured-lights-max", "article", lights=RED_AND_BLUE),
    Case("look-coloured-lights-sum-vertex", "article", lights=RED_AND_BLUE,
         edits={"shading.combine": "sum", "shading.lighting": "vertex"}),
    Case("look-mtoon-soft-edges", "mtoon",
         edits={"rim.softness": 2.0, "highlight.size": 0.02, "highlight.softness": 1.5}),
    # cast shadows (issue 24): the brow, nose and ears shadow the face under a light from
    # above and aside, per pixel and per vertex; a positional light's soft edge; two
    # coloured lights merged, each casting
    Case("shadows-article", "article", lights=(Light(vector=(-0.85, 0.35, 0.4)),),
         edits={"shadows.enabled": True}),
    Case("shadows-article-vertex", "article", lights=(Light(vector=(-0.85, 0.35, 0.4)),),
         edits={"shadows.enabled": True, "shading.lighting": "vertex"}),
    Case("shadows-point-soft-mtoon", "mtoon",
         lights=(Light(kind="point", vector=(0.5, 0.9, 0.9), radius=3.0),),
         edits={"shadows.enabled": True, "shadows.softness": 2.0}),
    Case("shadows-coloured-lights-merged", "article", lights=RED_AND_BLUE,
         edits={"shadows.enabled": True, "shading.combine": "merged"}),
]


def case_settings(case: Case) -> Settings:
    settings = apply_look(Settings(), LOOK_PRESETS[case.look], case.look)
    settings.view.msaa = 0
    settings.lights = list(case.lights)
    for path, value in case.edits.items():
        section, name = path.split(".")
        setattr(getattr(settings, section), name, value)
    return settings


@pytest.mark.parametrize("case", CASES, ids=[case.name for case in CASES])
def test_golden_look(renderer, data_dir, case):
    texture = data_dir / case.texture if case.texture else None
    renderer.set_mesh(load_mesh(data_dir / case.mesh, texture=texture))
    image = render_image(case_settings(case), None, SIZE, renderer=renderer)
    compare_to_baseline(case.name, image)
