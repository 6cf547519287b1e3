"""The simplified copy for moving frames (issue 16): made from the real mesh with the
outline data a full mesh has, drawn only when asked for, never in screenshots or
exports (``render_image`` draws what ``set_mesh`` holds)."""

from __future__ import annotations

import numpy as np
import pytest

from celviewer.core.geometry.simplify import reduced_mesh, reduced_source
from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import create_context, render_image
from celviewer.core.render.renderer import Renderer
from celviewer.options import Settings

from paths import DATA

BUNNY = DATA / "golden" / "bunny.ply"
SIZE = (160, 120)

pytestmark = pytest.mark.gl


@pytest.fixture(scope="module")
def bunny():
    return load_mesh(str(BUNNY))


def test_the_copy_keeps_the_budget_and_the_shape(bunny):
    copy = reduced_mesh(bunny.source, 60.0, target=10_000)
    assert copy is not None
    assert 5_000 <= copy.triangle_count <= 10_000
    assert copy.adjacency.shape == (copy.triangle_count, 6)  # outlines draw from it
    extent = np.ptp(bunny.positions, axis=0)
    assert np.allclose(np.ptp(copy.positions, axis=0), extent, rtol=0.05)


def test_meshes_within_the_budget_get_no_copy(bunny):
    assert reduced_source(bunny.source, target=len(bunny.faces)) is None


def test_exports_draw_the_full_mesh_and_only_a_moving_frame_the_copy(bunny):
    ctx = create_context()
    renderer = Renderer(ctx)
    settings = Settings()
    settings.view.msaa = 0
    try:
        renderer.set_mesh(bunny)
        alone = render_image(settings, bunny, SIZE, renderer=renderer)
        renderer.set_reduced_mesh(reduced_mesh(bunny.source, 60.0, target=2_000))
        assert renderer.reduced_mesh is not None
        assert np.array_equal(render_image(settings, bunny, SIZE, renderer=renderer), alone)

        target = ctx.simple_framebuffer(SIZE)
        renderer.render(target, settings, SIZE, reduced=True)
        moving = np.frombuffer(target.read(components=4), np.uint8).reshape(SIZE[1], SIZE[0], 4)
        moving = np.flipud(moving)
        assert not np.array_equal(moving, alone)
        # the same silhouette, give or take the simplified edge
        assert np.mean(np.any(moving != alone, axis=-1)) < 0.2
        renderer.set_mesh(bunny)  # a new mesh drops the old copy
        assert renderer.reduced_mesh is None
    finally:
        renderer.release()


def _moving_frame(ctx, renderer: Renderer, settings: Settings, level: int) -> np.ndarray:
    target = ctx.simple_framebuffer(SIZE)
    try:
        renderer.render(target, settings, SIZE, reduced=level)
        pixels = np.frombuffer(target.read(components=4), np.uint8)
        return np.flipud(pixels.reshape(SIZE[1], SIZE[0], 4))
    finally:
        target.release()


def test_each_copy_level_draws_its_own_mesh_and_a_missing_level_the_full_mesh(bunny):
    ctx = create_context()
    renderer = Renderer(ctx)
    settings = Settings()
    settings.view.msaa = 0
    fine = reduced_mesh(bunny.source, 60.0, target=8_000)
    coarse = reduced_mesh(fine.source, 60.0, target=300)
    try:
        renderer.set_mesh(bunny)
        full = _moving_frame(ctx, renderer, settings, 0)
        assert np.array_equal(_moving_frame(ctx, renderer, settings, 2), full)  # no copy yet
        renderer.set_reduced_mesh(fine)
        renderer.set_reduced_mesh(coarse, 2)
        assert renderer.copy_mesh(1) is fine and renderer.coarse_mesh is coarse
        first, second = (_moving_frame(ctx, renderer, settings, level) for level in (1, 2))
        assert np.array_equal(first, _moving_frame(ctx, renderer, settings, True))
        # 300 triangles leave a visibly coarser silhouette than 8,000
        off_first = np.mean(np.any(first != full, axis=-1))
        off_second = np.mean(np.any(second != full, axis=-1))
        assert off_second > 2 * off_first
        renderer.set_reduced_mesh(None, 2)  # one level replaced, the other kept
        assert renderer.coarse_mesh is None and renderer.reduced_mesh is fine
        renderer.set_reduced_mesh(coarse, 2)
        renderer.set_mesh(bunny)  # a new mesh drops every copy
        assert renderer.reduced_mesh is None and renderer.coarse_mesh is None
    finally:
        renderer.release()
