"""Render passes for compositing (``render --passes``, the window's screenshot passes): the
picture split into layers another program recombines, and the buffers behind it.

- ``color``: the picture, as ``render`` writes it without passes.
- ``fills``: the frame without its outline and lines (``frame.FrameLayer(lines=False)``).
- ``lines``: the outline and lines alone on transparent, hidden where the mesh is in front of
  them. Drawn twice, over black and over white fills (``FrameLayer.fills_under``): a pixel's
  coverage is one minus the difference, its colour the black frame's divided by it. This
  holds for every way lines are drawn (analytic coverage, multisampling, hulls, screen
  edges), since each mixes a line's colour over what is under it by its coverage.
  So ``color = lines.rgb * lines.a + fills.rgb * (1 - lines.a)`` (docs/passes.md).
- ``material-id``: a flat colour per material (``material_colour``) from the fill's material
  buffer drawn at one sample a pixel (never a multisample-resolved blend of two materials),
  transparent where nothing is drawn; the PNG's text chunk names each colour's material.
- ``depth``: 16-bit grey, the view depth linear between the mesh's own near and far planes
  (its nearest and farthest point along the view axis): 0 the near plane, 65534 the far
  one, 65535 nothing drawn; the planes' distances are in the PNG's text chunk.
- ``normal``: the view-space normal of the surface seen (the face's plane, as the
  screen-space edges read it), ``rgb = n * 0.5 + 0.5``, transparent where nothing is drawn.
"""

from __future__ import annotations

import colorsys
import json
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from celviewer.core.render.frame import ALL_LAYERS, Frame, FrameLayer
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.options import RENDER_PASSES, Settings

if TYPE_CHECKING:
    from celviewer.core.render.renderer import Renderer

#: The depth pass's value where nothing is drawn; the mesh spans 0 .. DEPTH_FAR.
DEPTH_BACKGROUND = 65535
DEPTH_FAR = 65534
#: The passes drawn from the fill's buffers, in one frame.
BUFFER_PASSES = ("material-id", "depth", "normal")


@dataclass
class PassImage:
    """One pass's pixels, top row first: (H, W, 4) uint8 RGBA, or (H, W) uint16 for the
    depth; ``text`` goes into the PNG's text chunks; ``alpha`` False writes RGB."""

    pixels: np.ndarray
    text: dict[str, str] = field(default_factory=dict)
    alpha: bool = True


def material_colour(index: int) -> tuple[int, int, int]:
    """The material-ID pass's colour of material ``index`` (from 0, in the mesh's order):
    hues a golden angle apart, so neighbours in the list differ clearly."""
    hue = (index * 0.618033988749895) % 1.0
    red, green, blue = colorsys.hsv_to_rgb(hue, 0.7, 0.95)
    return round(red * 255), round(green * 255), round(blue * 255)


def render_passes(renderer: Renderer, settings: Settings, size: tuple[int, int],
                  passes: list[str], **options: Any) -> dict[str, PassImage]:
    """Each pass named (``options.RENDER_PASSES``) of the frame ``settings`` describe, drawn
    by ``renderer`` (which holds the mesh) at ``size``; ``options`` go to ``Renderer.draw``
    as for the picture."""
    unknown = [name for name in passes if name not in RENDER_PASSES]
    if unknown:
        raise ValueError(f"unknown render pass {unknown[0]!r}")
    target = OffscreenTarget(renderer.ctx, size)
    keep_alpha = bool(settings.view.transparent)
    found: dict[str, PassImage] = {}
    try:
        def draw(layer: FrameLayer = ALL_LAYERS, drawn: Settings = settings) -> Frame:
            return renderer.draw(target.framebuffer, drawn, size, layer=layer, **options)

        if "color" in passes:
            draw()
            found["color"] = PassImage(target.read(), alpha=keep_alpha)
        if "fills" in passes:
            draw(FrameLayer(lines=False))
            found["fills"] = PassImage(target.read(), alpha=keep_alpha)
        if "lines" in passes:
            draw(FrameLayer(fills_under=(0.0, 0.0, 0.0, 1.0)))
            over_black = target.read()
            draw(FrameLayer(fills_under=(1.0, 1.0, 1.0, 1.0)))
            found["lines"] = PassImage(lines_from(over_black, target.read()))
        if any(name in passes for name in BUFFER_PASSES):
            single = settings.copy()
            single.view = replace(single.view, msaa=0)  # buffers of one sample a pixel
            frame = draw(FrameLayer(lines=False, buffers=True), single)
            found.update(_buffer_passes(frame, passes))
    finally:
        target.release()
    return {name: found[name] for name in passes}


def lines_from(over_black: np.ndarray, over_white: np.ndarray) -> np.ndarray:
    """The lines alone, RGBA with straight alpha, from the same lines drawn over black and
    over white: coverage ``1 - (white - black)``, colour ``black / coverage``."""
    black = over_black[..., :3].astype(np.float64)
    white = over_white[..., :3].astype(np.float64)
    coverage = np.clip(255.0 - (white - black).mean(axis=2), 0.0, 255.0)
    colour = np.where(coverage[..., None] > 0.0,
                      black * 255.0 / np.maximum(coverage[..., None], 1e-9), 0.0)
    out = np.empty((*over_black.shape[:2], 4), dtype=np.uint8)
    out[..., :3] = np.clip(np.rint(colour), 0, 255)
    out[..., 3] = np.rint(coverage)
    return out


def _buffer_passes(frame: Frame, passes: list[str]) -> dict[str, PassImage]:
    width, height = frame.size
    material = np.frombuffer(frame.texture("scene.material").read(), dtype=np.float32)
    index = np.flipud(np.rint(material.reshape(height, width)).astype(np.int64))
    drawn = index > 0
    found: dict[str, PassImage] = {}
    if "material-id" in passes:
        names = [draw.part.material.name for draw in frame.looks]
        palette = np.zeros((len(names) + 1, 4), dtype=np.uint8)
        legend = {}
        for k, name in enumerate(names):
            palette[k + 1] = (*material_colour(k), 255)
            legend[name or f"material {k}"] = "#{:02x}{:02x}{:02x}".format(*material_colour(k))
        found["material-id"] = PassImage(palette[np.clip(index, 0, len(names))], {
            "celviewer:materials": json.dumps(legend, ensure_ascii=False)})
    if "normal" in passes:
        normal = np.frombuffer(frame.texture("scene.normal").read(), dtype=np.float16)
        normal = np.flipud(normal.reshape(height, width, 4)[..., :3].astype(np.float64))
        pixels = np.zeros((height, width, 4), dtype=np.uint8)
        pixels[..., :3] = np.clip(np.rint((normal * 0.5 + 0.5) * 255.0), 0, 255)
        pixels[..., 3] = 255
        pixels[~drawn] = 0
        found["normal"] = PassImage(pixels, {
            "celviewer:normal": "view-space normal (x right, y up, z toward the eye) as "
                                "rgb = n * 0.5 + 0.5; alpha 0 where nothing is drawn"})
    if "depth" in passes:
        found["depth"] = _depth_pass(frame, drawn)
    return found


def mesh_depth_range(frame: Frame) -> tuple[float, float]:
    """The view depth of the mesh's nearest and farthest points (its near and far planes)."""
    assert frame.mesh is not None
    positions = np.asarray(frame.mesh.mesh.positions, dtype=np.float64)
    view = frame.camera.view
    depth = -(positions @ view[2, :3] + view[2, 3])
    near, far = float(depth.min()), float(depth.max())
    return near, max(far, near + 1e-6)


def _depth_pass(frame: Frame, drawn: np.ndarray) -> PassImage:
    width, height = frame.size
    window = np.frombuffer(frame.target("scene").read(attachment=-1, components=1,
                                                      dtype="f4"), dtype=np.float32)
    window = np.flipud(window.reshape(height, width)).astype(np.float64)
    # the window depth back to view depth: through the inverse projection, at each pixel
    xs = (np.arange(width) + 0.5) / width * 2.0 - 1.0
    ys = 1.0 - (np.arange(height) + 0.5) / height * 2.0
    ndc = np.stack([np.broadcast_to(xs, (height, width)),
                    np.broadcast_to(ys[:, None], (height, width)),
                    window * 2.0 - 1.0, np.ones((height, width))], axis=-1)
    inverse = np.linalg.inv(frame.camera.projection)
    view_z = (ndc @ inverse[2]) / (ndc @ inverse[3])
    near, far = mesh_depth_range(frame) if frame.mesh is not None else (0.0, 1.0)
    share = np.clip((-view_z - near) / (far - near), 0.0, 1.0)
    pixels = np.where(drawn, np.rint(share * DEPTH_FAR), DEPTH_BACKGROUND).astype(np.uint16)
    return PassImage(pixels, {
        "celviewer:depth": f"view depth linear between the mesh's near and far planes: "
                           f"0 = {near:.9g}, {DEPTH_FAR} = {far:.9g} scene units from the "
                           f"eye along the view axis, {DEPTH_BACKGROUND} = nothing drawn",
        "celviewer:depth-near": f"{near:.9g}", "celviewer:depth-far": f"{far:.9g}"})
