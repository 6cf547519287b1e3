"""One mesh program per configuration: switching configurations, in any order and past the
program cache, draws what a fresh renderer draws (a cache test: the renderer against itself),
and a renderer that went through every configuration still draws the committed goldens."""

from __future__ import annotations

import numpy as np
import pytest

import celviewer.core.render.programs as programs_module
from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.core.render.programs import MeshVariant
from celviewer.core.render.renderer import Renderer
from celviewer.core.shading.lights import pack_lights
from celviewer.options import Light, Settings

SIZE = (96, 72)


def configurations() -> list[Settings]:
    """Settings that each need a different mesh program, and repeats with moved lights."""
    result = []
    for mode, lighting, lights in [
        ("cel", "pixel", [Light(vector=(0.3, 0.7, 0.6))]),
        ("cel", "pixel", [Light(vector=(0.3, 0.7, 0.6)), Light(vector=(-0.8, 0.1, 0.2))]),
        ("cel", "pixel", [Light(kind="point", vector=(0.6, 0.8, 1.2), radius=2.0)]),
        ("textured", "pixel", [Light(vector=(-0.5, 0.2, 0.8))]),
        ("cel", "vertex", [Light(kind="point", vector=(-0.6, 0.5, 1.0), radius=1.8)]),
        ("flat", "pixel", []),
        ("cel", "pixel", [Light(vector=(0.9, -0.2, 0.3))]),  # first program, other light
    ]:
        settings = Settings()
        settings.shading.mode = mode
        settings.shading.lighting = lighting
        settings.lights = lights
        settings.view.msaa = 0
        settings.camera.azimuth = 140.0
        result.append(settings)
    soft = Settings()
    soft.shading.band_softness = 1.5
    soft.view.msaa = 0
    result.append(soft)
    return result


@pytest.fixture(scope="module")
def spot(data_dir):
    return load_mesh(data_dir.parent.parent / "assets" / "spot.obj",
                     data_dir.parent.parent / "assets" / "spot_texture.png")


@pytest.mark.parametrize("cache_size", [programs_module.MESH_PROGRAM_CACHE, 2])
def test_switching_configurations_draws_what_a_fresh_renderer_draws(ctx, spot, monkeypatch,
                                                                     cache_size) -> None:
    monkeypatch.setattr(programs_module, "MESH_PROGRAM_CACHE", cache_size)
    settings_list = configurations()
    fresh = []
    for settings in settings_list:
        fresh.append(render_image(settings, spot, SIZE, ctx=ctx))
    shared = Renderer(ctx)
    shared.set_mesh(spot)
    try:
        for _ in range(2):  # the second pass meets every program compiled (or evicted)
            for settings, expected in zip(settings_list, fresh, strict=True):
                image = render_image(settings, None, SIZE, renderer=shared)
                assert np.array_equal(image, expected), settings.shading
        assert len(shared.programs) <= cache_size
    finally:
        shared.release()
    # the configurations really differ, so a renderer stuck on one program would fail above
    assert len({image.tobytes() for image in fresh}) == len(fresh)


def test_a_renderer_past_every_configuration_still_draws_the_goldens(ctx, spot, data_dir,
                                                                   monkeypatch) -> None:
    """After the switches above (and evictions), golden scenes match their baselines."""
    from test_golden import CASES, case_mesh, case_settings
    from test_golden import SIZE as GOLDEN_SIZE

    from imagecompare import compare_to_baseline

    monkeypatch.setattr(programs_module, "MESH_PROGRAM_CACHE", 2)
    shared = Renderer(ctx)
    try:
        shared.set_mesh(spot)
        for settings in configurations():
            render_image(settings, None, SIZE, renderer=shared)
        for case in CASES:
            if case.name in ("2.2-cel-directional-pixel", "2.3-positional-radius-vertex",
                             "3.1-textured-spot", "6-two-lights-sum"):
                shared.set_mesh(case_mesh(data_dir, case))
                image = render_image(case_settings(case), None, GOLDEN_SIZE, renderer=shared)
                compare_to_baseline(case.name, image)
    finally:
        shared.release()


def test_equal_pictures_share_a_program() -> None:
    one = pack_lights([Light(vector=(0, 1, 0))])
    two = pack_lights([Light(vector=(0, 1, 0)), Light(kind="point", vector=(1, 1, 1))])
    flat = [MeshVariant.of("flat", per_vertex=v, vertex_color=False, band_softness=s,
                           packed=p, combine=c)
            for v in (False, True) for s in (False, True) for p in (one, two)
            for c in ("max", "sum", "merged", "key")]
    assert len(set(flat)) == 1
    per_vertex = {MeshVariant.of("cel", per_vertex=True, vertex_color=False,
                                 band_softness=False, packed=p, combine=c)
                  for p in (one, two) for c in ("max", "sum", "key")}
    assert len(per_vertex) == 1
    # one light combines alike under every rule, and white lights key as they max
    assert len({MeshVariant.of("cel", False, False, False, one, c)
                for c in ("max", "sum", "merged", "key")}) == 1
    assert MeshVariant.of("cel", False, False, False, two, "key") == \
        MeshVariant.of("cel", False, False, False, two, "max")
    assert MeshVariant.of("cel", False, False, False, two, "sum").defines() == [
        "#define LIT", "#define COMBINE_SUM", "#define POSITION_VARYING",
        "#define DIRECTIONAL_LIGHTS 1", "#define POSITIONAL_LIGHTS 1", "#define CAST_LIGHTS 0"]
