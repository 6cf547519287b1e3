"""The frame's targets and the passes that only move pixels: clear, MSAA resolve.

:class:`TargetPool` makes the framebuffers a plan declares (``frame.TargetSpec``) and keeps
each while its spec and size stay, so a frame like the last one allocates nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from celviewer.core.render.frame import BUFFER_FORMATS, Frame, TargetSpec


def park_framebuffer(ctx: moderngl.Context) -> None:
    """Bind a framebuffer that outlives the one about to be released.

    moderngl rebinds the last used framebuffer after creating a new one; if that
    one was released meanwhile, GL reports GL_INVALID_OPERATION. Standalone
    contexts have no screen to fall back to, so they get a 1x1 one of their own.
    """
    if ctx.screen is not None:
        ctx.screen.use()
        return
    if not isinstance(ctx.extra, dict):
        ctx.extra = {}
    parked = ctx.extra.get("celviewer_parking_framebuffer")
    if parked is None:
        parked = ctx.framebuffer(color_attachments=[ctx.renderbuffer((1, 1), 4)])
        ctx.extra["celviewer_parking_framebuffer"] = parked
    parked.use()


@dataclass
class _Made:
    spec: TargetSpec
    size: tuple[int, int]
    framebuffer: moderngl.Framebuffer
    attachments: list[moderngl.Texture | moderngl.Renderbuffer]
    #: With buffers: the framebuffer of colour and buffers, and of the buffers alone.
    with_buffers: moderngl.Framebuffer | None = None
    buffers_only: moderngl.Framebuffer | None = None

    @property
    def texture(self) -> moderngl.Texture | None:
        colour = self.attachments[0]
        return colour if isinstance(colour, moderngl.Texture) else None

    def buffer(self, name: str) -> moderngl.Texture:
        found = self.attachments[2 + self.spec.buffers.index(name)]
        assert isinstance(found, moderngl.Texture)
        return found


class TargetPool:
    """Framebuffers by target name, made from their spec at a size, kept until either
    changes."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._made: dict[str, _Made] = {}

    def framebuffer(self, name: str, spec: TargetSpec,
                    size: tuple[int, int]) -> tuple[moderngl.Framebuffer, moderngl.Texture | None]:
        """Target ``name`` and, for a ``sampled`` spec, its colour texture."""
        made = self._made.get(name)
        if made is not None and (made.spec, made.size) == (spec, size):
            return made.framebuffer, made.texture
        self.drop(name)
        ctx = self.ctx
        colour: moderngl.Texture | moderngl.Renderbuffer
        if spec.sampled:
            colour = ctx.texture(size, 4)
            # linear: a post pass may sample between texels (FXAA blends along edges)
            colour.filter = (moderngl.LINEAR, moderngl.LINEAR)
            colour.repeat_x = colour.repeat_y = False
        else:
            colour = ctx.renderbuffer(size, 4, samples=spec.samples)
        samples = 0 if spec.sampled else spec.samples
        depth = ctx.depth_renderbuffer(size, samples=samples)
        made = _Made(spec, size, ctx.framebuffer(color_attachments=[colour],
                                                 depth_attachment=depth), [colour, depth])
        if spec.buffers:
            buffers = []
            for buffer in spec.buffers:
                components, dtype = BUFFER_FORMATS[buffer]
                texture = ctx.texture(size, components, dtype=dtype, samples=samples)
                if not samples:
                    texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
                buffers.append(texture)
            made.attachments.extend(buffers)
            made.with_buffers = ctx.framebuffer(color_attachments=[colour, *buffers],
                                                depth_attachment=depth)
            made.buffers_only = ctx.framebuffer(color_attachments=buffers)
        self._made[name] = made
        return made.framebuffer, made.texture

    def buffers(self, name: str) -> dict[str, moderngl.Framebuffer | moderngl.Texture]:
        """Target ``name``'s buffers (made by ``framebuffer``): ``NAME`` its framebuffer of
        colour and buffers, ``NAME.buffers`` of the buffers alone, ``NAME.B`` buffer B."""
        made = self._made[name]
        if made.with_buffers is None or made.buffers_only is None:
            return {}
        found: dict[str, moderngl.Framebuffer | moderngl.Texture] = {
            name: made.with_buffers, f"{name}.buffers": made.buffers_only}
        for buffer in made.spec.buffers:
            found[f"{name}.{buffer}"] = made.buffer(buffer)
        return found

    def drop(self, name: str) -> None:
        made = self._made.pop(name, None)
        if made is None:
            return
        park_framebuffer(self.ctx)
        made.framebuffer.release()
        for extra in (made.with_buffers, made.buffers_only):
            if extra is not None:
                extra.release()
        for attachment in made.attachments:
            attachment.release()

    def release(self) -> None:
        for name in list(self._made):
            self.drop(name)


class ClearPass:
    """The background: colour (alpha 0 for a transparent export) and depth 1."""

    name = "clear"
    reads: tuple[str, ...] = ()

    def __init__(self, target: str = "scene") -> None:
        self.target = target
        self.writes = (f"{target}.color", f"{target}.depth")

    def run(self, frame: Frame) -> None:
        target = frame.target(self.target)
        target.use()
        target.viewport = (0, 0, frame.width, frame.height)
        frame.ctx.disable(moderngl.BLEND)
        view = frame.settings.view
        alpha = 0.0 if view.transparent else view.background[3]
        target.clear(view.background[0], view.background[1], view.background[2], alpha,
                     depth=1.0)
        buffers = frame.buffers.get(f"{self.target}.buffers")
        if buffers is not None:  # nothing drawn: material 0
            buffers.clear(0.0, 0.0, 0.0, 0.0)
            target.use()


class ErasePass:
    """The target's colour replaced by one RGBA, its depth kept (``frame.FrameLayer``)."""

    name = "erase"

    def __init__(self, target: str, colour: tuple[float, float, float, float]) -> None:
        self.target, self.colour = target, colour
        self.reads = (f"{target}.color", f"{target}.depth")
        self.writes = (f"{target}.color",)

    def run(self, frame: Frame) -> None:
        target = frame.target(self.target)
        target.depth_mask = False  # moderngl's clear clears depth too, unless masked
        try:
            target.clear(*self.colour)
        finally:
            target.depth_mask = True
        target.use()


class ResolvePass:
    """A multisampled target resolved into a single-sample one (the MSAA picture)."""

    name = "resolve"

    def __init__(self, source: str, target: str) -> None:
        self.source, self.target = source, target
        self.reads = (f"{source}.color",)
        self.writes = (f"{target}.color",)

    def run(self, frame: Frame) -> None:
        target = frame.target(self.target)
        frame.ctx.copy_framebuffer(target, frame.target(self.source))
        target.use()
