"""A running clock (the window's) plays MToon's UV animation as ``--time`` fixes it: a frame
drawn ``elapsed`` seconds into the clock is the still at ``export.time + elapsed``; and the
renderer says which looks move with time, so the window draws frames only for those."""

from __future__ import annotations

import numpy as np

from celviewer.core.io import load_mesh
from celviewer.core.io.opening import opening_look
from celviewer.core.render.offscreen import render_image
from celviewer.options import Settings

from paths import DATA

UV_TEST = DATA / "vrm" / "vrmspec_mtoon_uv_animation_test" / \
    "VRMC_materials_mtoon_UV_Animation_Test.vrm"
SIZE = (160, 120)


def _draw(renderer, settings: Settings, elapsed: float) -> np.ndarray:
    return render_image(settings, renderer.mesh, SIZE, renderer=renderer,
                        elapsed=elapsed).astype(int)


def test_the_clock_adds_to_the_still_time_and_only_uv_animation_moves(renderer) -> None:
    mesh = load_mesh(UV_TEST)
    settings = opening_look(Settings(), mesh.source)
    settings.camera.azimuth, settings.camera.elevation = 0.0, 0.0
    settings.view.msaa = 0
    renderer.set_mesh(mesh)
    assert renderer.animated(settings)
    settings.export.time = 0.2
    playing = _draw(renderer, settings, 0.5)
    still = settings.copy()
    still.export.time = 0.7
    assert np.array_equal(playing, _draw(renderer, still, 0.0))
    assert (np.abs(playing - _draw(renderer, settings, 0.0)).max(axis=2) > 8).sum() > 50
    for name in list(settings.materials):
        for key in ("scroll_x", "scroll_y", "rotation"):
            settings.materials[name].set(f"uv_animation.{key}", 0.0)
    assert not renderer.animated(settings)
