"""Post-process anti-aliasing: FXAA as one full-screen pass over the finished frame.

On llvmpipe MSAA 4 multiplies the cost of the whole frame (about 2.7x at 1.3M
triangles, issue 16); FXAA costs one pass over the pixels whatever the mesh. The
scene is drawn into this pass's texture, then ``apply`` writes the anti-aliased
picture into the real target. Pixels that are not on an edge are copied exactly
(``shaders/fxaa.frag``).
"""

from __future__ import annotations

from collections.abc import Callable

import moderngl

from celviewer.core.render.glsl import compile_program, shader_source

SHADERS = ("fullscreen.vert", "fxaa.frag")


class FxaaPass:
    """Owns the program and a colour texture + depth buffer the scene is drawn into."""

    def __init__(self, ctx: moderngl.Context,
                 park: Callable[[moderngl.Context], None]) -> None:
        self.ctx = ctx
        #: Binds a framebuffer that outlives ours before ours is released (the renderer's
        #: ``park_framebuffer``).
        self._park = park
        self.program = compile_program(ctx, "fxaa", {
            "vertex_shader": (SHADERS[0], shader_source(SHADERS[0])),
            "geometry_shader": None,
            "fragment_shader": (SHADERS[1], shader_source(SHADERS[1]))})
        self._vao = ctx.vertex_array(self.program, [])
        self._source: tuple[tuple[int, int], moderngl.Texture, moderngl.Renderbuffer,
                            moderngl.Framebuffer] | None = None

    def source(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        """The framebuffer to draw the scene into (reused while the size stays)."""
        if self._source is not None and self._source[0] == size:
            return self._source[3]
        self._release_source()
        colour = self.ctx.texture(size, 4)
        # linear: the blend samples between texels along the edge
        colour.filter = (moderngl.LINEAR, moderngl.LINEAR)
        colour.repeat_x = colour.repeat_y = False
        depth = self.ctx.depth_renderbuffer(size)
        self._source = (size, colour, depth, self.ctx.framebuffer([colour], depth))
        return self._source[3]

    def apply(self, target: moderngl.Framebuffer) -> None:
        """Write the anti-aliased picture of ``source()`` into ``target``."""
        assert self._source is not None
        size, colour = self._source[0], self._source[1]
        target.use()
        target.viewport = (0, 0, *size)
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND)
        colour.use(0)
        self.program["u_image"] = 0
        self._vao.render(moderngl.TRIANGLES, vertices=3)

    def _release_source(self) -> None:
        if self._source is None:
            return
        self._park(self.ctx)
        for item in reversed(self._source[1:]):
            item.release()
        self._source = None

    def release(self) -> None:
        self._release_source()
        self._vao.release()
        self.program.release()
