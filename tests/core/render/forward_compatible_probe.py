"""Run inside a real (forward-compatible) window context: outline widths.

Invoked by ``test_forward_compatible.py`` as a subprocess on a virtual display;
prints one JSON object: whether glLineWidth(3) failed there, and for each
outline method and width the outline runs measured on the sphere's equator.
"""

from __future__ import annotations

import json
import sys

import moderngl_window
import numpy as np
from moderngl_window.conf import settings as window_settings

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.renderer import Renderer
from celviewer.options import CameraSettings, Light, Settings

SIZE = (200, 200)


def main(mesh_path: str) -> None:
    window_settings.WINDOW["class"] = "moderngl_window.context.pyglet.Window"
    window_settings.WINDOW["gl_version"] = (3, 3)
    window_settings.WINDOW["size"] = SIZE
    window_settings.WINDOW["aspect_ratio"] = None
    window_settings.WINDOW["vsync"] = False
    window = moderngl_window.create_window_from_settings()
    ctx = window.ctx
    _ = ctx.error
    ctx.line_width = 3.0
    line_width_error = ctx.error
    ctx.line_width = 1.0
    _ = ctx.error

    renderer = Renderer(ctx)
    renderer.set_mesh(load_mesh(mesh_path))
    settings = Settings()
    settings.camera = CameraSettings(projection="orthographic", distance=3.6, fov=38.0)
    settings.view.msaa = 0
    settings.view.background = (0.0, 0.0, 1.0, 1.0)
    settings.shading.base_color = (0.0, 1.0, 0.0, 1.0)
    settings.ramp.texels = [(1.0, 1.0, 1.0)] * 4
    settings.lights = [Light(kind="directional", vector=(0.0, 0.0, 1.0))]
    settings.outline.color = (1.0, 0.0, 0.0, 1.0)
    target = OffscreenTarget(ctx, SIZE)
    runs: dict[str, dict[str, list[int]]] = {}
    for method in ("backface", "silhouette", "hull"):
        runs[method] = {}
        for width in (1, 3, 5, 8, 10):
            settings.outline.method = method
            settings.outline.width = float(width)
            renderer.render(target.framebuffer, settings, SIZE)
            image = target.read()
            runs[method][str(width)] = [outline_run(image, row)
                                        for row in (SIZE[1] // 2 - 1, SIZE[1] // 2)]
    print(json.dumps({"renderer": ctx.info["GL_RENDERER"], "line_width_error": line_width_error,
                      "gl_error": ctx.error, "runs": runs}))
    window.destroy()


def outline_run(image: np.ndarray, row: int) -> int:
    red = (image[row, :, 0] > 200) & (image[row, :, 1] < 60) & (image[row, :, 2] < 60)
    xs = np.flatnonzero(red[SIZE[0] // 2:])
    return int(xs.max() - xs.min() + 1) if len(xs) else 0


if __name__ == "__main__":
    main(sys.argv[1])
