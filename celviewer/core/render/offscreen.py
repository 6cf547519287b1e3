"""Offscreen rendering: a standalone EGL context and images from the renderer.

Used by headless export (``celviewer render``), by the window's "screenshot at
a chosen size", and by the tests.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from celviewer.core.errors import RenderError, first_line
from celviewer.core.render.renderer import Renderer
from celviewer.core.render.targets import park_framebuffer
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.core.meshdata import RenderMesh

#: Geometry shaders and texelFetch need OpenGL 3.3 core.
REQUIRED_GL = 330


def create_context() -> moderngl.Context:
    """A standalone OpenGL context without any display (EGL, e.g. Mesa llvmpipe)."""
    wanted = f"{REQUIRED_GL // 100}.{REQUIRED_GL // 10 % 10}"
    try:
        # moderngl's stubs type each keyword setting as a dict
        return moderngl.create_standalone_context(
            backend="egl", require=REQUIRED_GL)  # type: ignore[arg-type]
    except Exception as error:  # glcontext raises plain Exceptions with driver text
        reason = first_line(error)
    # Is EGL there at all, with an OpenGL too old for the shaders? Then say so.
    try:
        probe = moderngl.create_standalone_context(backend="egl")  # type: ignore[arg-type]
    except Exception:
        probe = None
    if probe is not None:
        version = probe.version_code
        renderer = str(probe.info.get("GL_RENDERER", "this driver"))
        probe.release()
        if version < REQUIRED_GL:
            raise RenderError(f"celviewer needs OpenGL {wanted} (geometry shaders, texelFetch), "
                              f"but {renderer} offers only OpenGL {version // 100}."
                              f"{version // 10 % 10}; update the graphics driver, or use Mesa's "
                              "llvmpipe (Debian: libgl1-mesa-dri).")
    raise RenderError(f"no offscreen OpenGL {wanted} context could be created through EGL "
                      f"({reason}); install Mesa's EGL driver (Debian: libegl1 "
                      "libgl1-mesa-dri).")


class OffscreenTarget:
    """A colour + depth framebuffer of one size, read back as RGBA rows top-first."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int]) -> None:
        self.ctx = ctx
        self.size = size
        self._color = ctx.renderbuffer(size, 4)
        self._depth = ctx.depth_renderbuffer(size)
        self.framebuffer = ctx.framebuffer(color_attachments=[self._color],
                                           depth_attachment=self._depth)

    def read(self) -> np.ndarray:
        data = self.framebuffer.read(components=4, alignment=1)
        image = np.frombuffer(data, dtype=np.uint8).reshape(self.size[1], self.size[0], 4)
        return np.ascontiguousarray(np.flipud(image))

    def release(self) -> None:
        park_framebuffer(self.ctx)
        self.framebuffer.release()
        self._color.release()
        self._depth.release()


def render_image(settings: Settings, mesh: RenderMesh | None, size: tuple[int, int],
                 ctx: moderngl.Context | None = None,
                 renderer: Renderer | None = None, **options: Any) -> np.ndarray:
    """Render ``mesh`` as ``settings`` describe it into an (H, W, 4) uint8 image.

    Pass a ``renderer`` that already holds ``mesh`` to avoid uploading it again
    (the window does this for screenshots at a chosen size). ``options`` go to
    ``Renderer.render`` (``reduced``, ``analytic``, ``fxaa``).
    """
    if renderer is None:
        ctx = ctx or create_context()
        owned = Renderer(ctx)
        owned.set_mesh(mesh)
    else:
        owned = None
        ctx = renderer.ctx
    active = renderer or owned
    assert active is not None
    try:
        target = OffscreenTarget(ctx, size)
    except moderngl.Error as error:
        if owned is not None:
            owned.release()
        raise RenderError(f"a {size[0]}x{size[1]} image cannot be rendered on this GPU "
                          f"({first_line(error)}).") from None
    try:
        active.render(target.framebuffer, settings, size, **options)
        return target.read()
    except moderngl.Error as error:
        raise RenderError(f"rendering a {size[0]}x{size[1]} image failed "
                          f"({first_line(error)}).") from None
    finally:
        target.release()
        if owned is not None:
            owned.release()
