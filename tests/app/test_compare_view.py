"""The window's Compare view: the current look left of the split line and the saved one
right of it (or the two side by side), of the same scene, on real pixels."""

from __future__ import annotations

import numpy as np
import pytest

from celviewer.app.viewport.compare import CompareView, compose, saved_look_seen_now
from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import OffscreenTarget, render_image
from celviewer.options import Settings

pytestmark = pytest.mark.gl
SIZE = (80, 60)


def test_compose_split_and_side_by_side():
    a = np.zeros((4, 10, 4), np.uint8)
    b = np.full((4, 10, 4), 200, np.uint8)
    split = compose(a, b, "split", 0.5)
    assert split.shape == a.shape
    assert (split[:, :4] == 0).all() and (split[:, 6:] == 200).all()
    assert (split[:, 4:6] == 255).all()  # the divider
    assert compose(a, b, "side by side", 0.5).shape == (4, 20, 4)


def test_the_saved_look_is_seen_on_the_current_scene():
    saved, current = Settings(), Settings()
    saved.rim.width = 0.2
    saved.shading.mode = "flat"  # the scene's, not the look's
    current.camera.azimuth = 40.0
    look = saved_look_seen_now(saved, current)
    assert look.rim.width == 0.2 and look.camera.azimuth == 40.0
    assert look.shading.mode == "cel"


@pytest.mark.parametrize("mode", ["split", "side by side"])
def test_compare_view_pixels(ctx, renderer, meshes_dir, mode):
    renderer.set_mesh(load_mesh(meshes_dir / "suzanne.obj"))
    current = Settings()
    current.view.msaa = 0
    saved = current.copy()
    saved.view.background = (1.0, 0.0, 0.0, 1.0)
    saved.outline.enabled = False
    target = OffscreenTarget(ctx, SIZE)
    view = CompareView(ctx)
    try:
        view.render(renderer, target.framebuffer, current, saved, SIZE, mode, 0.5)
        picture = target.read()
    finally:
        view.release()
        target.release()
    if mode == "split":
        alone = render_image(current, None, SIZE, renderer=renderer)
        other = render_image(saved, None, SIZE, renderer=renderer)
        assert np.array_equal(picture[:, :39], alone[:, :39])
        assert np.array_equal(picture[:, 41:], other[:, 41:])
    else:
        alone = render_image(current, None, (40, 60), renderer=renderer)
        other = render_image(saved, None, (40, 60), renderer=renderer)
        assert np.array_equal(picture[:, :40], alone)
        assert np.array_equal(picture[:, 40:], other)
    assert tuple(picture[0, -1, :3]) == (255, 0, 0)
