"""Analytic anti-aliasing of the screen-space lines (``view.window_aa = "analytic"``).

A cel picture's edges are nearly all lines this renderer draws itself: the outline's quads
(``outline_edge.glsl``) and the line types' (``lines.geom``), which also cover the fill's
silhouette under them. Their coverage of a pixel follows from the pixel's distance to the
quad's two long sides, so the quads are widened by half a pixel each side and
``outline.frag`` computes it. On llvmpipe this costs two draws of the few thousand outline
faces instead of MSAA 4's 2.7x of the whole frame (docs/benchmarks.md); band edges stay
hard, as MSAA leaves them.

Overlapping quads (every joint, and short edges on curved silhouettes) must not blend a line
twice, so the coverage goes through the alpha channel in two passes: pass 1 keeps the
smallest uncovered share per pixel (MIN blend, colour channels masked), pass 2 mixes the line
colour in by it and sets alpha back to 1, after which further quads over that pixel change
nothing. This needs an opaque picture under the lines (alpha 1 everywhere): a transparent or
translucent background draws lines without anti-aliasing (:func:`applies`).

The half pixel of a line over its own fill takes the depth of the edge's triangle (at a
silhouette that surface is much nearer the camera than the edge, and MSAA resolves those
pixels per sample). Where a contour's outer side is hidden by a nearer surface but its own
fill is seen, that strip still draws: a faint trace (measured: 33 pixels of 76,800 on the
bunny, at most 74/255 darker).
"""

from __future__ import annotations

from collections.abc import Iterator

import moderngl

from celviewer.core.render.shader_constants import AaPass
from celviewer.options import Settings


def applies(settings: Settings) -> bool:
    """Whether the two-pass coverage can run: every pixel's alpha is 1 before the lines."""
    return not settings.view.transparent and float(settings.view.background[3]) >= 1.0


def coverage_passes(ctx: moderngl.Context, target: moderngl.Framebuffer,
                    enabled: bool) -> Iterator[AaPass]:
    """The values of ``u_aa_pass`` to draw the lines with, with the GL state of each set:
    ``OFF`` alone without anti-aliasing, else ``COVERAGE`` then ``COLOUR``."""
    if not enabled:
        yield AaPass.OFF
        return
    ctx.enable(moderngl.BLEND)
    # moderngl applies a framebuffer's colour mask when it is bound (and in clears)
    target.color_mask = (False, False, False, True)
    target.use()
    ctx.blend_equation = (moderngl.MIN, moderngl.MIN)
    try:
        yield AaPass.COVERAGE
        target.color_mask = (True, True, True, True)
        target.use()
        ctx.blend_equation = (moderngl.FUNC_ADD, moderngl.FUNC_ADD)
        # colour: mix(picture, line, 1 - alpha); alpha: the line's 1 (nothing left to cover);
        # moderngl's stubs type blend_func as a pair, it takes the four factors too
        ctx.blend_func = (moderngl.ONE_MINUS_DST_ALPHA,  # type: ignore[assignment]
                          moderngl.DST_ALPHA, moderngl.ONE, moderngl.ZERO)
        yield AaPass.COLOUR
    finally:
        target.color_mask = (True, True, True, True)
        target.use()
        ctx.blend_equation = (moderngl.FUNC_ADD, moderngl.FUNC_ADD)
        ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA)  # the default
        ctx.disable(moderngl.BLEND)
