"""The Compare view: the current look beside a saved one, split at a movable line or side
by side, both of the current scene (mesh, camera, lights, view options).

A look is what the options with the ``look`` role hold (``celviewer.options``: what a look
file carries), so Swap exchanges exactly that, and what the saved side shows is the saved
look on the current scene. The two pictures are rendered offscreen, put together on the
CPU (two reads and one upload of the viewport's pixels, a few milliseconds) and copied into
the scene framebuffer.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import moderngl
import numpy as np
from imgui_bundle import imgui

from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.options import Settings, apply_role_data, role_data

if TYPE_CHECKING:
    from celviewer.app.actions import Actions
    from celviewer.app.state import UiState
    from celviewer.app.viewport.input import Viewport
    from celviewer.core.render.renderer import Renderer

MODES = ("off", "split", "side by side")
DIVIDER = (255, 255, 255, 255)


def saved_look_seen_now(saved: Settings, current: Settings) -> Settings:
    """``saved``'s look on ``current``'s scene: its mesh, camera, lights and view."""
    return apply_role_data(current, role_data(saved, "look"), "look", check=False)


def swap_looks(state: UiState) -> None:
    """Edit the saved look; the current one is kept for comparing."""
    assert state.compare_saved is not None
    current = state.settings.copy()
    swapped = saved_look_seen_now(state.compare_saved, state.settings)
    for section in dataclasses.fields(Settings):  # in place: the window holds the settings
        setattr(state.settings, section.name, getattr(swapped, section.name))
    state.compare_saved = current
    state.ramp_replaced()


def compose(current: np.ndarray, saved: np.ndarray, mode: str, split: float) -> np.ndarray:
    """The two pictures (H, W, 4, rows top-first) as one: ``current`` left of the split
    line and ``saved`` right of it, or the two halves side by side."""
    if mode == "side by side":
        picture = np.concatenate([current, saved], axis=1)
    else:
        width = current.shape[1]
        column = round(min(max(split, 0.0), 1.0) * width)
        picture = saved.copy()
        picture[:, :column] = current[:, :column]
        picture[:, max(column - 1, 0):min(column + 1, width)] = DIVIDER
    return picture


def side_sizes(size: tuple[int, int], mode: str) -> tuple[tuple[int, int], tuple[int, int]]:
    if mode == "side by side":
        left = max(size[0] // 2, 1)
        return (left, size[1]), (max(size[0] - left, 1), size[1])
    return size, size


class CompareView:
    """Renders the comparison into the window's scene framebuffer."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._targets: dict[str, OffscreenTarget] = {}
        self._texture: moderngl.Texture | None = None
        self._framebuffer: moderngl.Framebuffer | None = None

    def _target(self, key: str, size: tuple[int, int]) -> OffscreenTarget:
        target = self._targets.get(key)
        if target is None or target.size != size:
            if target is not None:
                target.release()
            target = self._targets[key] = OffscreenTarget(self.ctx, size)
        return target

    def render(self, renderer: Renderer, target: moderngl.Framebuffer, current: Settings,
               saved: Settings, size: tuple[int, int], mode: str, split: float,
               elapsed: float = 0.0) -> None:
        """Both looks ``elapsed`` seconds into the window's clock (a UV animation plays on
        both sides at the same moment)."""
        pictures = []
        for key, settings, side in zip(("current", "saved"), (current, saved),
                                       side_sizes(size, mode), strict=True):
            offscreen = self._target(key, side)
            renderer.render(offscreen.framebuffer, settings, side, elapsed=elapsed)
            pictures.append(offscreen.read())
        picture = compose(pictures[0], pictures[1], mode, split)
        if self._texture is None or self._texture.size != size:
            self._release_upload()
            self._texture = self.ctx.texture(size, 4)
            self._framebuffer = self.ctx.framebuffer([self._texture])
        self._texture.write(np.ascontiguousarray(np.flipud(picture)).tobytes())
        assert self._framebuffer is not None
        self.ctx.copy_framebuffer(target, self._framebuffer)

    def _release_upload(self) -> None:
        for resource in (self._framebuffer, self._texture):
            if resource is not None:
                resource.release()
        self._texture = self._framebuffer = None

    def release(self) -> None:
        for target in self._targets.values():
            target.release()
        self._targets.clear()
        self._release_upload()


def comparing(state: UiState) -> bool:
    return state.compare_saved is not None and state.compare_mode != "off"


def draw_compare_section(state: UiState, actions: Actions) -> None:
    """Save the current look, then show it beside the look being edited."""
    if imgui.button("Save current look"):
        state.compare_saved = state.settings.copy()
        if state.compare_mode == "off":
            state.compare_mode = "split"
        state.messages.info("Saved the look for comparison")
    if state.compare_saved is None:
        imgui.text_disabled("save a look, change it, and compare the two here")
        return
    imgui.same_line()
    if imgui.button("Swap"):
        swap_looks(state)
    for k, mode in enumerate(MODES):
        if k:
            imgui.same_line()
        if imgui.radio_button(mode, state.compare_mode == mode):
            state.compare_mode = mode
    if state.compare_mode == "split":
        _, state.compare_split = imgui.slider_float("split", state.compare_split, 0.0, 1.0,
                                                    "%.2f")


def draw_compare_labels(state: UiState, viewport: Viewport) -> None:
    """"current" and "saved" over their sides of the viewport."""
    if not comparing(state):
        return
    draw = imgui.get_foreground_draw_list()
    middle = 0.5 if state.compare_mode == "side by side" else state.compare_split
    top = viewport.y + 8
    for text, x in (("current", viewport.x + 8),
                    ("saved", viewport.x + viewport.width * middle + 8)):
        draw.add_text(imgui.ImVec2(x, top), 0xFFFFFFFF, text)
