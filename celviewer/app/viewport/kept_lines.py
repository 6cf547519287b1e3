"""A light drag draws the outline, the lines and the surfaces once, not every frame.

The outline and the line types depend on the view, the mesh and the look, never on the
lights; a light drag changes only the lights. So while the lights alone change from one
moving frame to the next, the lines are drawn once into a layer of their own (over the fills'
depth, their colour erased to transparent black: ``FrameLayer.fills_under``), and each
following frame draws the fills alone and lays that layer over them with alpha blending,
over the box its lines cover (read back once). On Flight Helmet's coarse copy that saves the
outline's geometry shader, about 10 ms of a 35-45 ms moving frame on llvmpipe, for about
2 ms of laying. The fills themselves are relit: the frame that draws the layer also keeps
the surfaces seen (``Renderer.keep_surfaces``, core/render/relight.py), and each following
frame lights them again in one pass per material over its pixels (``Renderer.relight``)
instead of drawing the mesh; where the look is one the relight does not reproduce (casting
lights, per-vertex lighting, maps sampled at the uvs, FXAA, multisampling) the fills are
drawn forward as before. Only moving frames take this path: the frame after the release
is drawn whole, so a still picture is the renderer's own. Lines drawn with their own
anti-aliasing or blended lines come out the same to within their coverage; opaque lines
exactly; relit fills exactly but for band and soft edges at a surface's border (relight.py).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from celviewer.app.viewport.screen_target import ScreenTarget
from celviewer.core.render.frame import ALL_LAYERS, FrameLayer

if TYPE_CHECKING:
    from celviewer.app.viewport.motion import FrameQuality
    from celviewer.core.render.renderer import Renderer

FRAGMENT = Path(__file__).resolve().parent / "shaders" / "kept_lines.frag"
#: The lines pass of the layer: the fills keep their depth, their colour is erased.
LINES_ALONE = FrameLayer(fills_under=(0.0, 0.0, 0.0, 0.0))
#: The fills without the lines.
FILLS_ALONE = FrameLayer(lines=False)


class KeptLines:
    """The lines layer of the last view a moving frame drew, and what it was drawn for."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._layer_target = ScreenTarget(ctx, "kept lines", FRAGMENT, sampler="u_layer")
        #: The view of the last moving frame (everything but the lights), and of the layer.
        self._last: tuple | None = None
        self._layer: tuple | None = None
        #: The pixels the layer's lines cover, (x, y, width, height), None where none: the
        #: layer is laid over that box alone (a whole viewport's pass cost about 7 ms).
        self._box: tuple[int, int, int, int] | None = None
        #: How many frames drew the layer and laid it (tests: a light drag draws it once).
        self.layers_drawn = 0
        self.layers_laid = 0
        #: Frames whose fills were relit from kept surfaces, and why the last drag's were not.
        self.frames_relit = 0
        self.not_relit: str | None = None
        self._renderer: Renderer | None = None

    @staticmethod
    def view_key(quality: FrameQuality, size: tuple[int, int], generation: tuple,
                 elapsed: float) -> tuple:
        """Everything the lines are drawn from: the frame's settings but its lights."""
        settings = replace(quality.settings, lights=[])
        return (repr(settings), size, generation, elapsed, quality.reduced_mesh,
                quality.fxaa, quality.analytic)

    def render(self, renderer: Renderer, target: moderngl.Framebuffer,
               size: tuple[int, int], quality: FrameQuality, generation: tuple,
               elapsed: float) -> None:
        """Draw a moving frame into ``target``: whole, or, when its view is the last moving
        frame's (a light drag), the fills and the kept lines over them."""
        settings = quality.settings
        key = self.view_key(quality, size, generation, elapsed)
        same_view, self._last = key == self._last, key

        def draw(into: moderngl.Framebuffer, layer: FrameLayer = ALL_LAYERS) -> None:
            renderer.draw(into, settings, size, reduced=quality.reduced_mesh, fxaa=quality.fxaa,
                          analytic=quality.analytic, moving=True, elapsed=elapsed, layer=layer)

        if not same_view or settings.outline.method == "screen":
            self._layer = None  # an orbit's frame: nothing to keep
            draw(target)
            return
        if key != self._layer:
            layer = self._layer_target.framebuffer(size)
            layer.clear(0.0, 0.0, 0.0, 0.0)
            draw(layer, LINES_ALONE)
            self._layer, self._box = key, self._covered(size)
            self.layers_drawn += 1
            self._renderer = renderer
            self.not_relit = "FXAA" if quality.fxaa else renderer.keep_surfaces(
                settings, size, key, reduced=quality.reduced_mesh, analytic=quality.analytic,
                elapsed=elapsed)
        self.not_relit = self.not_relit or renderer.relight(
            target, settings, size, key, reduced=quality.reduced_mesh,
            analytic=quality.analytic, elapsed=elapsed)
        if self.not_relit is None:
            self.frames_relit += 1
        else:
            draw(target, FILLS_ALONE)
        if self._box is not None:
            self._lay(target, size, self._box)

    def _covered(self, size: tuple[int, int]) -> tuple[int, int, int, int] | None:
        """The box of the layer's pixels with any coverage (read back once a drag)."""
        alpha = np.frombuffer(self._layer_target.texture.read(), dtype=np.uint8).reshape(
            size[1], size[0], 4)[..., 3]
        rows, columns = np.flatnonzero(alpha.any(axis=1)), np.flatnonzero(alpha.any(axis=0))
        if not len(rows):
            return None
        return (int(columns[0]), int(rows[0]), int(columns[-1] - columns[0] + 1),
                int(rows[-1] - rows[0] + 1))

    def _lay(self, target: moderngl.Framebuffer, size: tuple[int, int],
             box: tuple[int, int, int, int]) -> None:
        ctx = self.ctx
        kept_scissor = target.scissor
        target.scissor = box
        target.use()
        ctx.viewport = (0, 0, *size)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        # the layer's colour is premultiplied: lines blended over transparent black
        ctx.blend_func = (moderngl.ONE,  # type: ignore[assignment]  # (stubs: 2 factors)
                          moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE,
                          moderngl.ONE_MINUS_SRC_ALPHA)
        self._layer_target.draw_back()
        ctx.disable(moderngl.BLEND)
        target.scissor = kept_scissor
        target.use()
        self.layers_laid += 1

    def forget(self) -> None:
        """A still frame was drawn: the next moving frame starts again."""
        self._last = self._layer = None
        if self._renderer is not None:
            self._renderer.relighter.forget()
            self._renderer = None

    def release(self) -> None:
        self._layer_target.release()
