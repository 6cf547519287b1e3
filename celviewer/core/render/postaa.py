"""Post-process anti-aliasing: FXAA as one full-screen pass over the finished frame.

On llvmpipe MSAA 4 multiplies the cost of the whole frame (about 2.7x at 1.3M
triangles, issue 16); FXAA costs one pass over the pixels whatever the mesh. The
scene is drawn into a sampled target (``post``), then this pass writes the
anti-aliased picture into the output. Pixels that are not on an edge are copied
exactly (``shaders/fxaa.frag``).
"""

from __future__ import annotations

import moderngl

from celviewer.core.render.frame import Frame
from celviewer.core.render.glsl import compile_program, shader_source
from celviewer.core.render.uniforms import set_uniforms

SHADERS = ("fullscreen.vert", "fxaa.frag")


class FxaaPass:
    """Reads the colour texture of target ``source``, writes target ``target``."""

    name = "fxaa"

    def __init__(self, ctx: moderngl.Context, source: str = "post",
                 target: str = "output") -> None:
        self.ctx = ctx
        self.source, self.target = source, target
        self.reads = (f"{source}.color",)
        self.writes = (f"{target}.color",)
        self.program = compile_program(ctx, "fxaa", {
            "vertex_shader": (SHADERS[0], shader_source(SHADERS[0])),
            "geometry_shader": None,
            "fragment_shader": (SHADERS[1], shader_source(SHADERS[1]))})
        self._vao = ctx.vertex_array(self.program, [])

    def run(self, frame: Frame) -> None:
        target = frame.target(self.target)
        target.use()
        target.viewport = (0, 0, *frame.size)
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND)
        frame.texture(self.source).use(0)
        set_uniforms(self.program, {"u_image": 0})
        self._vao.render(moderngl.TRIANGLES, vertices=3)

    def release(self) -> None:
        self._vao.release()
        self.program.release()
