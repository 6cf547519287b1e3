"""A light drag's frames lay the outline and lines drawn once over the fills relit from kept
surfaces (kept_lines.py): each such frame must be the picture a whole moving frame of the
same settings makes."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from celviewer.app.viewport.kept_lines import KeptLines
from celviewer.app.viewport.motion import FrameQuality
from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.options import Light, Settings

SIZE = (200, 150)


def _settings() -> Settings:
    settings = Settings()
    settings.shading.mode = "textured"
    settings.outline.width = 3.0
    settings.lights = [Light(kind="point", vector=[0.9, 0.7, 1.4], radius=4.0)]
    return replace(settings, view=replace(settings.view, msaa=0))


def test_a_light_drag_draws_the_lines_once_and_every_frame_is_the_whole_moving_frame(
        ctx, renderer, data_dir):
    # Flight Helmet: six textured materials, one of them blended, outline on every one
    renderer.set_mesh(load_mesh(data_dir / "gltf" / "flighthelmet" / "FlightHelmet.gltf"))
    kept, target, whole = KeptLines(ctx), OffscreenTarget(ctx, SIZE), OffscreenTarget(ctx, SIZE)
    settings = _settings()
    try:
        def frame() -> tuple[np.ndarray, np.ndarray]:
            kept.render(renderer, target.framebuffer, SIZE,
                        FrameQuality(settings, 0, None, moving=True), (1, 0), 0.0)
            renderer.render(whole.framebuffer, settings, SIZE, moving=True)
            return target.read(), whole.read()

        for step in range(4):  # a light drag: the lights alone change
            settings.lights[0].vector = [0.9 - 0.4 * step, 0.7, 1.4 - 0.2 * step]
            laid, expected = frame()
            assert np.array_equal(laid, expected), f"light drag frame {step}"
        # the first frame is whole; the second draws the layer; all but the first lay it,
        # over fills relit from the surfaces the second kept (exactly: no band edge blends)
        assert (kept.layers_drawn, kept.layers_laid, kept.frames_relit) == (1, 3, 3)
        # the outline is there at all: the layer is not empty
        no_outline = replace(settings, outline=replace(settings.outline, enabled=False))
        renderer.render(whole.framebuffer, no_outline, SIZE, moving=True)
        assert (whole.read() != expected).any()

        settings.camera.azimuth += 25.0  # an orbit's frame: whole again, nothing kept
        laid, expected = frame()
        assert np.array_equal(laid, expected) and kept.layers_laid == 3
        settings.outline.width = 5.0  # the look changed with the view kept: a new layer
        frame()
        settings.lights[0].vector = [0.1, 1.2, 0.8]
        laid, expected = frame()
        assert np.array_equal(laid, expected)
        assert kept.layers_drawn == 2
        kept.forget()  # a still frame in between: the next moving frame is whole
        frame()
        assert kept.layers_laid == 4
    finally:
        kept.release()
        target.release()
        whole.release()
