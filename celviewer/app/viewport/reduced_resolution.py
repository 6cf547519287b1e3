"""An orbit's frames of the coarsest copy drawn at half the viewport's resolution.

Flight Helmet's coarse copy in the 1280x800 window: its fills cost about 27 ms of CPU a
frame at 920x780 on llvmpipe, 15 ms at 460x390 (the outline's geometry shader, about 11 ms,
does not depend on the pixels). A frame in which the camera moves and the coarsest copy
stands in for the mesh (its finer level missed the moving-frame goal) is drawn at half the
resolution, its line widths halved with it, and filtered up to the viewport (one textured
pass over the box the mesh and its lines can cover, the rest of the viewport cleared to the
background: the filter cost 6.6 ms of CPU over the whole 920x780 viewport); the gizmos are
drawn over it at full resolution. A light drag is not: its view stands
still, and its frames keep the lines drawn once (``kept_lines.py``). The frame after the
motion is the full one, as every still frame.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import moderngl
import numpy as np

from celviewer.app.viewport.screen_target import ScreenTarget
from celviewer.options import Settings

FRAGMENT = Path(__file__).resolve().parent / "shaders" / "upscale.frag"
#: The share of the viewport's width and height such a frame is drawn at.
SCALE = 0.5
#: The copy level that is drawn so (``MotionQuality``: the coarsest).
COARSEST = 2


def reduced_size(size: tuple[int, int]) -> tuple[int, int]:
    return max(round(size[0] * SCALE), 1), max(round(size[1] * SCALE), 1)


def reduced_settings(settings: Settings, height: int) -> Settings:
    """The settings of a frame drawn at ``SCALE`` of a viewport ``height`` pixels tall: its
    lines as wide on screen as at full resolution (``lines.reference_height``)."""
    if settings.lines.reference_height > 0:
        return settings  # widths already follow the image's height
    return replace(settings, lines=replace(settings.lines, reference_height=float(height)))


def line_margin(settings: Settings, height: int) -> float:
    """Pixels the outline and the lines can reach beyond the mesh's own, at full resolution."""
    lines = settings.lines
    widths = [settings.outline.width, *(getattr(lines, f"{kind}_width") or 0.0
                                        for kind in ("crease", "boundary", "material",
                                                     "intersection"))]
    scale = height / lines.reference_height if lines.reference_height > 0 else 1.0
    return 4.0 + 2.0 * max(widths) * scale


def covered_box(low: np.ndarray, high: np.ndarray, view_projection: np.ndarray,
                size: tuple[int, int], margin: float, reach: float = 0.0
                ) -> tuple[int, int, int, int] | None:
    """The viewport's pixels (GL's x, y, width, height) a box of the world from ``low`` to
    ``high``, grown by ``reach`` world units, can cover seen through ``view_projection``,
    ``margin`` pixels around; None when part of it is behind the eye (all of them)."""
    low, high = np.asarray(low, dtype=float) - reach, np.asarray(high, dtype=float) + reach
    corners = np.array([[x, y, z, 1.0] for x in (low[0], high[0]) for y in (low[1], high[1])
                        for z in (low[2], high[2])])
    clip = corners @ view_projection.T
    if (clip[:, 3] <= 1e-6).any():
        return None
    ndc = clip[:, :2] / clip[:, 3:]
    pixels = (ndc * 0.5 + 0.5) * np.asarray(size, dtype=float)
    x0 = max(math.floor(pixels[:, 0].min() - margin), 0)
    y0 = max(math.floor(pixels[:, 1].min() - margin), 0)
    x1 = min(math.ceil(pixels[:, 0].max() + margin), size[0])
    y1 = min(math.ceil(pixels[:, 1].max() + margin), size[1])
    return (x0, y0, max(x1 - x0, 0), max(y1 - y0, 0))


class ReducedResolution:
    """The small frame's framebuffer and the pass that filters it up."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._small = ScreenTarget(ctx, "upscale", FRAGMENT, sampler="u_frame")
        #: Frames drawn so (tests: an orbit draws them, the still frame after it does not).
        self.frames = 0

    def target(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        return self._small.framebuffer(size)

    def upscale(self, screen: moderngl.Framebuffer, size: tuple[int, int],
                box: tuple[int, int, int, int] | None,
                background: tuple[float, float, float, float]) -> None:
        """Filter the small frame up over ``screen``'s bottom-left ``size`` pixels: within
        ``box`` (None: all of them), the rest of them cleared to ``background``."""
        ctx = self.ctx
        kept_scissor = screen.scissor
        if box is not None:
            screen.clear(*background, viewport=(0, 0, *size))
        screen.scissor = box if box is not None else (0, 0, *size)
        screen.use()
        kept_viewport = ctx.viewport
        ctx.viewport = (0, 0, *size)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        self._small.draw_back({"u_size": (float(size[0]), float(size[1]))})
        ctx.viewport = kept_viewport
        screen.scissor = kept_scissor
        screen.use()
        self.frames += 1

    def release(self) -> None:
        self._small.release()
