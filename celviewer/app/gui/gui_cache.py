"""The GUI's pixels outside the viewport, kept from one frame to the next.

The side panel and the menu bar cover the window's pixels beside and above the scene, over
the window's background alone; ImGui's translucent panel background makes each of those
pixels a blend (about 280k of them for the panel at 1280x800), and llvmpipe paid about 7 ms
of CPU a frame to draw the GUI, orbit and light drag alike, although the panel rarely
changes while the user drags in the viewport. So each region outside the viewport (the strip
above it, the strip right of it) is drawn into a framebuffer of its own whenever what ImGui
draws there changes (the draw lists crossing it, by content; the textures; the region) and
copied onto the window with one blit, opaque, otherwise; the GUI's draw lists over the
viewport (light labels, messages, menus and popups reaching into it) are drawn every frame
over the scene, as before. The pixels are the same: those regions were drawn over the
background colour before too.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import moderngl

#: A box in framebuffer pixels, top-left origin: (x1, y1, x2, y2).
Box = tuple[int, int, int, int]


@dataclass(frozen=True)
class ListDraw:
    """One ImGui draw list as the renderer draws it: its content's hash and the box its
    vertices cover (framebuffer pixels, top-left origin)."""

    signature: int
    box: tuple[float, float, float, float]


def regions_outside(scene: tuple[int, int], size: tuple[int, int]) -> dict[str, Box]:
    """The window's boxes beside the scene, which is the framebuffer's bottom-left corner
    of ``scene`` pixels: the strip ``above`` it (the menu bar) and the strip ``beside`` it
    (the side panel)."""
    width, height = size
    scene_width, scene_height = min(scene[0], width), min(scene[1], height)
    boxes = {"above": (0, 0, width, height - scene_height),
             "beside": (scene_width, height - scene_height, width, height)}
    return {name: box for name, box in boxes.items() if box[2] > box[0] and box[3] > box[1]}


def overlaps(box: tuple[float, float, float, float], other: Box) -> bool:
    return box[0] < other[2] and other[0] < box[2] and box[1] < other[3] and other[1] < box[3]


class GuiCache:
    """The kept pixels of the regions outside the viewport, and what each was drawn from."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._colour: moderngl.Renderbuffer | None = None
        self._framebuffer: moderngl.Framebuffer | None = None
        self._keys: dict[str, tuple] = {}
        #: How often each region was drawn into the cache (the probe tells the tests).
        self.regions_drawn: dict[str, int] = {"above": 0, "beside": 0}

    def _target(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        if self._framebuffer is None or self._framebuffer.size != size:
            self.release()
            self._colour = self.ctx.renderbuffer(size, 4)
            self._framebuffer = self.ctx.framebuffer([self._colour])
        return self._framebuffer

    def draw(self, target: moderngl.Framebuffer, size: tuple[int, int],
             lists: Sequence[ListDraw], scene: tuple[int, int],
             background: tuple[float, float, float, float], textures: object,
             draw_lists: Callable[[moderngl.Framebuffer, Sequence[int], Box], None]) -> None:
        """Draw the lists over the ``scene`` corner into ``target`` (``size`` pixels), then
        bring the regions outside it from the cache, redrawing those whose content changed
        first. ``textures``: equal while the GUI's textures hold the same pixels;
        ``draw_lists(into, indices, limit)`` draws those lists as the window would, within
        ``limit`` (the panel's own list reaches a pixel into the viewport: unlimited, it
        would be drawn whole every frame)."""
        over_scene = (0, size[1] - min(scene[1], size[1]), min(scene[0], size[0]), size[1])
        above = [index for index, item in enumerate(lists) if overlaps(item.box, over_scene)]
        if above:
            draw_lists(target, above, over_scene)
        cache = self._target(size)
        regions = regions_outside(scene, size)
        for name, box in regions.items():
            crossing = [index for index, item in enumerate(lists) if overlaps(item.box, box)]
            key = (box, size, textures, background,
                   tuple(lists[index].signature for index in crossing))
            if self._keys.get(name) == key:
                continue
            cache.clear(*background, viewport=_gl_box(box, size[1]))
            draw_lists(cache, crossing, box)
            self._keys[name] = key
            self.regions_drawn[name] += 1
        kept_scissor = target.scissor
        for box in regions.values():
            target.scissor = _gl_box(box, size[1])
            target.use()
            self.ctx.copy_framebuffer(target, cache)
        target.scissor = kept_scissor
        target.use()

    def forget(self) -> None:
        """Draw every region again next frame."""
        self._keys.clear()

    def release(self) -> None:
        for resource in (self._framebuffer, self._colour):
            if resource is not None:
                resource.release()
        self._framebuffer = self._colour = None
        self._keys.clear()


def _gl_box(box: Box, height: int) -> tuple[int, int, int, int]:
    """A top-left box as GL's (x, y, width, height) from the bottom-left."""
    return (box[0], height - box[3], box[2] - box[0], box[3] - box[1])
