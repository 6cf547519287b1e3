"""Offscreen pictures the size of (part of) the viewport, and the pass that draws one back.

The scene's kept picture (``scene.py``) is one framebuffer remade only when the viewport's
size changes, copied to the window by a blit. Two moving-frame shortcuts draw into one of
their own and lay its colour over the window's with a full-screen triangle that samples it:
an orbit's half-resolution frame, filtered up (``reduced_resolution.py``), and a light drag's
kept lines, laid over the fills (``kept_lines.py``).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import moderngl

from celviewer.core.render.glsl import compile_program, shader_source
from celviewer.core.render.uniforms import UniformValue, set_uniforms


class SizedFramebuffer:
    """A colour + depth framebuffer of the size last asked for, remade (the old one released
    first) only when the size changes. ``sampled``: its colour is a texture a pass can read;
    else a renderbuffer, which only a blit reads (the scene's kept picture)."""

    def __init__(self, ctx: moderngl.Context, *, sampled: bool) -> None:
        self.ctx = ctx
        self._sampled = sampled
        self._colour: moderngl.Texture | moderngl.Renderbuffer | None = None
        self._depth: moderngl.Renderbuffer | None = None
        #: The framebuffer last made (None before the first and after a release).
        self.current: moderngl.Framebuffer | None = None

    def framebuffer(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        """The framebuffer of ``size`` pixels (the last one, or a new one in its place)."""
        if self.current is None or self.current.size != size:
            self._release_target()
            self._colour = self._texture(size) if self._sampled \
                else self.ctx.renderbuffer(size, 4)
            self._depth = self.ctx.depth_renderbuffer(size)
            self.current = self.ctx.framebuffer([self._colour], self._depth)
        return self.current

    def _texture(self, size: tuple[int, int]) -> moderngl.Texture:
        texture = self.ctx.texture(size, 4)
        # the upscale samples between texels and must not wrap round at the edges; a shader
        # that reads with texelFetch (the kept lines) ignores both
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        texture.repeat_x = texture.repeat_y = False
        return texture

    @property
    def texture(self) -> moderngl.Texture:
        """The colour drawn into the framebuffer (a sampled one's, after ``framebuffer``)."""
        assert isinstance(self._colour, moderngl.Texture)
        return self._colour

    def _release_target(self) -> None:
        for resource in (self.current, self._colour, self._depth):
            if resource is not None:
                resource.release()
        self._colour = self._depth = self.current = None

    def release(self) -> None:
        self._release_target()


class ScreenTarget(SizedFramebuffer):
    """A sampled framebuffer and the program (``fullscreen.vert`` and ``fragment``) that
    draws its colour back over another, bound as ``sampler``."""

    def __init__(self, ctx: moderngl.Context, name: str, fragment: Path, sampler: str) -> None:
        super().__init__(ctx, sampled=True)
        self._sampler = sampler
        self._program = compile_program(ctx, name, {
            "vertex_shader": ("fullscreen.vert", shader_source("fullscreen.vert")),
            "geometry_shader": None,
            "fragment_shader": (fragment.name, fragment.read_text(encoding="utf-8"))})
        self._vao = ctx.vertex_array(self._program, [])

    def draw_back(self, uniforms: Mapping[str, UniformValue] | None = None) -> None:
        """Draw the texture over the bound framebuffer's viewport, as the caller's state
        (scissor, blending, depth test) says, with ``uniforms`` beside the sampler."""
        self.texture.use(0)
        set_uniforms(self._program, {self._sampler: 0, **(uniforms or {})})
        self._vao.render(moderngl.TRIANGLES, vertices=3)

    def release(self) -> None:
        super().release()
        self._vao.release()
        self._program.release()
