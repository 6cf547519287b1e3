"""A huge mesh's upload spread over calls (issue 16): the buffers written slice by slice are
the ones the renderer draws from, with the same pixels as a plain upload."""

from __future__ import annotations

import numpy as np

from celviewer.core.io import load_mesh
from celviewer.core.render import staging
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.staging import StagedBuffers
from celviewer.options import Settings

from paths import DATA


def test_staged_buffers_draw_the_same_pixels(ctx, renderer, monkeypatch) -> None:
    monkeypatch.setattr(staging, "SLICE_BYTES", 4096)  # many slices, rows cut mid-way
    mesh = load_mesh(DATA / "golden" / "bunny.ply")
    target = OffscreenTarget(ctx, (160, 120))
    try:
        renderer.set_mesh(mesh)
        renderer.render(target.framebuffer, Settings(), (160, 120))
        plain = target.read()
        staged = StagedBuffers(ctx, mesh)
        assert staged.take(mesh.positions) is None  # nothing before it is all written
        steps = 1
        while not staged.step(0.0):  # one slice or one allocation per call
            steps += 1
        assert steps > 100
        expected = float(np.sqrt(np.einsum("ij,ij->i", mesh.positions, mesh.positions).max()))
        assert staged.radius == expected
        renderer.set_mesh(mesh, staged)
        assert staged._buffers == {}  # every staged buffer was taken
        renderer.render(target.framebuffer, Settings(), (160, 120))
        assert np.array_equal(target.read(), plain)
        staged.release()
    finally:
        target.release()


def test_an_array_the_renderer_converts_is_not_matched(ctx) -> None:
    mesh = load_mesh(DATA / "golden" / "bunny.ply")
    mesh.normals = mesh.normals.astype(np.float64)  # the renderer converts it on upload
    staged = StagedBuffers(ctx, mesh)
    while not staged.step(1.0):
        pass
    assert staged.take(np.ascontiguousarray(mesh.normals, dtype="f4")) is None
    assert staged.take(mesh.positions) is not None
    staged.release()


def test_normals_that_are_also_the_smooth_normals_come_staged_twice(ctx, renderer,
                                                                     monkeypatch) -> None:
    """The renderer keeps two buffers (smoothing rewrites the shading normals, not the hull's
    smooth normals): both are written ahead, none is left to upload in the handover frame."""
    mesh = load_mesh(DATA / "golden" / "bunny.ply")
    mesh.smooth_normals = mesh.normals
    staged = StagedBuffers(ctx, mesh)
    while not staged.step(1.0):
        pass
    uploaded = []
    make = type(ctx).buffer

    def counting(self, data=None, **kwargs):
        if data is not None:  # an array's upload; the per-frame shade buffer is a reserve
            uploaded.append(len(bytes(memoryview(data).cast("B"))))
        return make(self, data, **kwargs)

    monkeypatch.setattr(type(ctx), "buffer", counting)
    renderer.set_mesh(mesh, staged)
    assert uploaded == []
    assert staged._buffers == {}
    attributes = renderer.drawn().attributes
    assert attributes["in_normal"][0] is not attributes["in_smooth_normal"][0]
    staged.release()
