"""Vector output: ``render -o OUT.svg`` writes the picture's visible strokes as SVG paths.

The strokes are the renderer's own (``core/render/strokes.py``: each line type's edges from
this view, chained, with their widths, tapers and colours), in the PNG's pixel frame, one
group per line type (``<g id="outline">``, ``<g id="crease">``...). Visibility is the PNG's
rule: the frame is drawn (fill only, no anti-aliasing) and its depth buffer read; each edge
is cut into pieces about a pixel long, and a piece is kept where its depth, pulled toward
the camera as the line pass pulls its quads, is not behind the farthest surface within a
pixel of it (a silhouette's pixel neighbours the background). Kept pieces that follow one
another make one path, so a stroke splits where it goes behind something.

A stroke of one width is a ``<path>`` with that stroke width; a tapered one or one with a
width curve is a filled outline of its varying width; the silhouette and open edges are
drawn outside the surface, as the PNG draws them (the filled band from the edge outward).

Fills (``--svg-fills``): the picture drawn without lines is a band image (cel shading gives
each band one flat colour); each colour becomes one path of the pixel rows it covers,
merged where rows repeat (exact regions, no triangles), under the strokes.
"""

from __future__ import annotations

import copy
from typing import TYPE_CHECKING

import numpy as np

from celviewer.core.geometry.strokes import Chains, clip_points, to_screen
from celviewer.core.render.lines import LINE_DEPTH_BIAS, SLOPES, depth_per_pixel
from celviewer.core.render.strokes import STROKE_KINDS, FrameStrokes, StrokeInputs, frame_strokes
from celviewer.options import LINE_TYPES, Settings

if TYPE_CHECKING:
    from celviewer.core.render.renderer import Renderer

#: Pieces per pixel of an edge's length when testing visibility.
_PIECES_PER_PIXEL = 1.0
_MOST_PIECES = 4096
#: The silhouette's pull (outline_pass.OUTLINE_DEPTH_BIAS) and a floor for every line.
_OUTLINE_PULL = 2e-5


def _hex(colour: tuple[float, ...]) -> str:
    return "#" + "".join(f"{round(min(max(c, 0.0), 1.0) * 255):02x}" for c in colour[:3])


def _number(value: float) -> str:
    return f"{value:.2f}".rstrip("0").rstrip(".") or "0"


def _depth_settings(settings: Settings) -> Settings:
    """The settings of the picture whose depth decides visibility: the fill alone."""
    plain = copy.deepcopy(settings)
    plain.view.msaa = 0
    plain.outline.enabled = False
    for kind in LINE_TYPES:
        setattr(plain.lines, kind, False)
    return plain


def read_frame(renderer: Renderer, settings: Settings,
               size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """The fill's colour (H, W, 4) uint8 and NDC depth (H, W) in -1..1, rows bottom-first."""
    ctx = renderer.ctx
    colour = ctx.renderbuffer(size, 4)
    depth = ctx.depth_renderbuffer(size)
    framebuffer = ctx.framebuffer(color_attachments=[colour], depth_attachment=depth)
    try:
        renderer.render(framebuffer, _depth_settings(settings), size)
        pixels = np.frombuffer(framebuffer.read(components=4, alignment=1), dtype=np.uint8)
        window = np.frombuffer(framebuffer.read(components=1, attachment=-1, dtype="f4",
                                                alignment=1),
                               dtype=np.float32)
    finally:
        from celviewer.core.render.targets import park_framebuffer

        park_framebuffer(ctx)
        framebuffer.release()
        colour.release()
        depth.release()
    height, width = size[1], size[0]
    return (pixels.reshape(height, width, 4).copy(),
            window.reshape(height, width).astype(np.float64) * 2.0 - 1.0)


def _farthest_near(depth: np.ndarray) -> np.ndarray:
    """Each pixel's farthest depth among itself and its 8 neighbours."""
    padded = np.pad(depth, 1, mode="edge")
    height, width = depth.shape
    result: np.ndarray = np.max([padded[y:y + height, x:x + width]
                                 for y in range(3) for x in range(3)], axis=0)
    return result


def visible_pieces(strokes: FrameStrokes, view_projection: np.ndarray, size: tuple[int, int],
                   depth: np.ndarray, pull: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, Chains, np.ndarray]:
    """The strokes cut into pieces of about a pixel, and which are visible: the piece's
    owner edge, its (P, 2) fractions along it, its (P, 2, 2) screen points, its chains and a
    visibility mask. ``pull`` (S,) is each edge's depth pull in NDC."""
    lengths = np.linalg.norm(strokes.screen[:, 1] - strokes.screen[:, 0], axis=1)
    pieces = np.clip(np.ceil(lengths * _PIECES_PER_PIXEL), 1, _MOST_PIECES).astype(np.int64)
    owner, fractions, chains = strokes.chains.subdivide(lengths, pieces)
    ends = strokes.edges.points.take(owner, axis=0)
    points = ends[:, :1] + (ends[:, 1:] - ends[:, :1]) * fractions[:, :, None]
    clip = clip_points(points, view_projection)
    middle = clip.mean(axis=1)
    ahead = middle[:, 3] > 0
    w = np.where(ahead, middle[:, 3], 1.0)
    ndc_depth = middle[:, 2] / w
    pixel = to_screen(middle, size)
    column = np.clip(np.floor(pixel[:, 0]).astype(np.int64), 0, size[0] - 1)
    row = np.clip(np.floor(pixel[:, 1]).astype(np.int64), 0, size[1] - 1)
    inside = (pixel[:, 0] >= 0) & (pixel[:, 0] < size[0]) & (pixel[:, 1] >= 0) & \
        (pixel[:, 1] < size[1])
    visible = ahead & inside & (ndc_depth - pull.take(owner) <= depth[row, column] + 1e-7)
    return owner, fractions, to_screen(clip, size), chains, visible


def _runs(chains: Chains, visible: np.ndarray) -> list[np.ndarray]:
    """Indices of the visible pieces, in stroke order, one array per unbroken run."""
    order = np.lexsort((chains.position, chains.stroke))
    kept = visible.take(order)
    stroke = chains.stroke.take(order)
    run = np.cumsum(np.r_[True, (stroke[1:] != stroke[:-1]) | (kept[1:] != kept[:-1])])
    runs = []
    for piece in np.split(order, np.flatnonzero(np.diff(run)) + 1):
        if visible[piece[0]]:
            runs.append(piece)
    return runs


def _outward(points: np.ndarray, inside: np.ndarray | None) -> np.ndarray:
    """(N, 2) unit normals of a polyline (N, 2) at its points, averaged over the segments
    beside each, pointing away from ``inside`` (N - 1, 2) where given."""
    along = np.diff(points, axis=0)
    norm = np.linalg.norm(along, axis=1, keepdims=True)
    along = along / np.where(norm > 0, norm, 1.0)
    normal = np.stack([-along[:, 1], along[:, 0]], axis=1)
    if inside is not None:
        middle = (points[1:] + points[:-1]) / 2
        flip = np.einsum("ij,ij->i", normal, inside - middle) > 0
        normal[flip] *= -1
    at = np.zeros_like(points)
    at[:-1] += normal
    at[1:] += normal
    length = np.linalg.norm(at, axis=1, keepdims=True)
    result: np.ndarray = at / np.where(length > 0, length, 1.0)
    return result


def _path(points: np.ndarray, close: bool = False) -> str:
    text = " ".join(f"{_number(x)},{_number(y)}" for x, y in points)
    return f"M{text}{' Z' if close else ''}"


def stroke_elements(strokes: FrameStrokes, renderer: Renderer, settings: Settings,
                    size: tuple[int, int], depth: np.ndarray) -> list[str]:
    """The SVG elements of one kind's visible strokes."""
    frame_vp = renderer.frame(settings, size).camera.view_projection
    per_pixel = depth_per_pixel(settings, frame_vp, size[1])
    widest = strokes.widths.max(axis=1)
    if strokes.kind == "outline":
        pull = np.full(len(widest), _OUTLINE_PULL)
    elif strokes.kind == "boundary":
        pull = np.full(len(widest), 2e-5)
    else:
        pull = np.maximum(LINE_DEPTH_BIAS, SLOPES[strokes.kind] * 0.5 * widest * per_pixel)
    owner, fractions, screen, chains, visible = visible_pieces(strokes, frame_vp, size,
                                                               depth, pull)
    height = size[1]
    elements = []
    inside_screen = None
    if strokes.one_sided and strokes.edges.inside is not None:
        inside_screen = to_screen(clip_points(strokes.edges.inside, frame_vp), size)
    for run in _runs(chains, visible):
        forward = chains.forward.take(run)
        ends = screen.take(run, axis=0)
        ends[~forward] = ends[~forward][:, ::-1]
        line = np.concatenate([ends[:, 0], ends[-1:, 1]])
        edge = owner.take(run)
        at = fractions.take(run, axis=0)
        at[~forward] = at[~forward][:, ::-1]
        start_width = strokes.widths[edge, 0] + (strokes.widths[edge, 1] -
                                                 strokes.widths[edge, 0]) * at[:, 0]
        end_width = strokes.widths[edge, 0] + (strokes.widths[edge, 1] -
                                               strokes.widths[edge, 0]) * at[:, 1]
        widths = np.concatenate([start_width, end_width[-1:]])
        if widths.max() <= 0:
            continue
        look = strokes.looks[int(strokes.labels[edge[0]])]
        assert look is not None
        colour, opacity = _hex(look.colour), float(look.colour[3])
        alpha = f' opacity="{_number(opacity)}"' if opacity < 1.0 else ""
        flipped = line.copy()
        flipped[:, 1] = height - flipped[:, 1]
        if inside_screen is not None:
            inside = inside_screen.take(edge, axis=0).copy()
            inside[:, 1] = height - inside[:, 1]
            normal = _outward(flipped, inside)
            outer = flipped + normal * widths[:, None]
            ribbon = np.concatenate([flipped, outer[::-1]])
            elements.append(f'<path d="{_path(ribbon, True)}" fill="{colour}"{alpha}/>')
        elif float(widths.max() - widths.min()) < 1e-3:
            elements.append(f'<path d="{_path(flipped)}" fill="none" stroke="{colour}" '
                            f'stroke-width="{_number(float(widths[0]))}"{alpha}/>')
        else:
            normal = _outward(flipped, None)
            half = widths[:, None] / 2
            ribbon = np.concatenate([flipped + normal * half, (flipped - normal * half)[::-1]])
            elements.append(f'<path d="{_path(ribbon, True)}" fill="{colour}"{alpha}/>')
    return elements


def fill_elements(colour: np.ndarray, background: tuple[float, ...] | None) -> list[str]:
    """The band image (H, W, 4) uint8, rows bottom-first, as one path per colour: each row's
    runs of that colour, merged down while the same run repeats."""
    image = np.flipud(colour)
    height, width = image.shape[:2]
    packed = image.astype(np.uint32) @ np.array([1 << 24, 1 << 16, 1 << 8, 1], dtype=np.uint32)
    skip = None
    if background is not None:
        skip = int(np.dot(np.round(np.asarray(background[:4]) * 255).astype(np.uint32),
                          [1 << 24, 1 << 16, 1 << 8, 1]))
    # runs: (row, start, end, value)
    change = np.ones((height, width), dtype=bool)
    change[:, 1:] = packed[:, 1:] != packed[:, :-1]
    rows, starts = np.nonzero(change)
    ends = np.r_[starts[1:], 0]
    ends = np.asarray(np.where(np.r_[rows[1:] != rows[:-1], True], width, ends))
    values = np.asarray(packed[rows, starts])
    runs = sorted(zip(values.tolist(), starts.tolist(), ends.tolist(), rows.tolist(),
                      strict=True))
    paths: dict[int, list[str]] = {}
    index = 0
    while index < len(runs):
        value, start, end, row = runs[index]
        tall = 1
        while (index + tall < len(runs) and runs[index + tall][:3] == (value, start, end)
               and runs[index + tall][3] == row + tall):
            tall += 1
        index += tall
        if value == skip:
            continue
        paths.setdefault(value, []).append(f"M{start},{row}h{end - start}v{tall}h{start - end}z")
    elements = []
    for value, parts in paths.items():
        rgba = [(value >> shift) & 255 for shift in (24, 16, 8, 0)]
        alpha = f' fill-opacity="{_number(rgba[3] / 255)}"' if rgba[3] < 255 else ""
        elements.append(f'<path d="{"".join(parts)}" fill="#{rgba[0]:02x}{rgba[1]:02x}'
                        f'{rgba[2]:02x}"{alpha}/>')
    return elements


def render_svg(renderer: Renderer, settings: Settings, size: tuple[int, int],
               fills: bool = False, inputs: StrokeInputs | None = None) -> str:
    """The SVG text of the visible strokes of ``settings``' picture (and with ``fills``, the
    shading bands under them), ``size`` pixels, in the PNG's pixel frame."""
    inputs = inputs or StrokeInputs()
    colour, depth = read_frame(renderer, settings, size)
    depth = _farthest_near(depth)
    width, height = size
    view = settings.view
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
             f'viewBox="0 0 {width} {height}">']
    if not view.transparent:
        parts.append(f'<rect id="background" width="{width}" height="{height}" '
                     f'fill="{_hex(view.background)}"/>')
    if fills:
        background = None if view.transparent else tuple(view.background)
        if view.transparent:
            background = (view.background[0], view.background[1], view.background[2], 0.0)
        parts.append('<g id="fills" shape-rendering="crispEdges">')
        parts.extend(fill_elements(colour, background))
        parts.append("</g>")
    frame = renderer.frame(settings, size)
    for kind in STROKE_KINDS:
        strokes = frame_strokes(frame, kind, inputs)
        if strokes is None or not len(strokes.edges):
            continue
        elements = stroke_elements(strokes, renderer, settings, size, depth)
        if elements:
            label = "silhouette" if kind == "outline" else f"{kind} lines"
            parts.append(f'<g id="{kind}" class="{label}" stroke-linecap="round" '
                         f'stroke-linejoin="round">')
            parts.extend(elements)
            parts.append("</g>")
    parts.append("</svg>")
    return "\n".join(parts) + "\n"

