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
