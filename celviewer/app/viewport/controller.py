"""The viewport's controller: where the viewport is in the window, the camera seen through
it, and what the pointer does in it.

The window hands it the pointer's events after ImGui has seen them; a press inside the
viewport that ImGui does not want starts a drag of :class:`~.input.ViewportInput` (orbit,
pan, zoom, or a light's gizmo), and the wheel zooms or scales a held light's radius.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from imgui_bundle import imgui

from celviewer.app.viewport.input import BUTTON_NAMES, Viewport, ViewportView
from celviewer.app.viewport.motion import MotionQuality
from celviewer.core.render import camera as camera_math
from celviewer.options import Light

if TYPE_CHECKING:
    from celviewer.app.gui.imgui_platform import ImGuiPlatform
    from celviewer.app.state import UiState


def pixel_ratio(wnd: Any) -> float:
    """Device pixels per logical pixel: above 1 where the framebuffer is larger than the
    window (macOS)."""
    width = wnd.size[0]
    return float(wnd.buffer_size[0] / width) if width else 1.0


class ViewportController:
    """``rect`` is the viewport in the window's logical pixels, laid out by the panels each
    frame; ``motion`` decides how the frames drawn while it moves are reduced."""

    def __init__(self, state: UiState, wnd: Any, platform: ImGuiPlatform) -> None:
        self.state = state
        self.wnd = wnd
        self.platform = platform
        self.rect = Viewport(0, 0, *wnd.size)
        self.motion = MotionQuality()
        self._drag_button: int | None = None
        self._pointer = (-1.0, -1.0)  # where it is now: ImGui's hover state is a frame old

    # --- the camera seen through it ----------------------------------------------------------

    def pixels(self) -> tuple[int, int]:
        """The viewport's size in device pixels (the scene's framebuffer, screenshots)."""
        ratio = pixel_ratio(self.wnd)
        return (max(round(self.rect.width * ratio), 1),
                max(round(self.rect.height * ratio), 1))

    def view(self) -> ViewportView:
        return ViewportView.of(self.state.settings.camera, self.rect.size)

    def aspect(self) -> float:
        return self.rect.width / max(self.rect.height, 1.0)

    def first_view(self) -> None:
        """A newly opened mesh's first view, lit by the key light from that view."""
        settings = self.state.settings
        camera_math.reset(settings.camera, self.aspect())
        settings.lights = [Light(vector=camera_math.key_light_vector(settings.camera))]
        self.state.selected = None

    # --- the pointer ---------------------------------------------------------------------------

    @property
    def dragging(self) -> bool:
        return self.state.viewport_input.drag_mode is not None

    def pointer_moved(self, x: float, y: float) -> None:
        self._pointer = (x, y)

    def press(self, x: float, y: float, button: int) -> None:
        """A drag starts where the panels and ImGui's windows are not."""
        self._pointer = (x, y)
        if self.platform.wants_mouse or not self.rect.contains(x, y):
            return
        if button not in BUTTON_NAMES or self.dragging:
            return
        modifiers = self.wnd.modifiers
        self._drag_button = button
        self.state.viewport_input.press(self.state.settings, self.view(), self.rect.local(x, y),
                                        BUTTON_NAMES[button], shift=bool(modifiers.shift),
                                        ctrl=bool(modifiers.ctrl), gizmos=self.state.show_gizmos)

    def drag(self, x: float, y: float) -> None:
        self._pointer = (x, y)
        if self.dragging:
            self.state.viewport_input.move(self.state.settings, self.view(),
                                           self.rect.local(x, y),
                                           ctrl=bool(self.wnd.modifiers.ctrl))

    def release(self, x: float, y: float, button: int) -> None:
        self._pointer = (x, y)
        if self.dragging and button == self._drag_button:
            self.state.viewport_input.release()
            self._drag_button = None

    def scroll(self, x_offset: float, y_offset: float) -> None:
        """The wheel zooms over the viewport (or scales a held light's radius); over the
        panels it is ImGui's."""
        held = self.state.viewport_input.holding_light
        # Decided by where the pointer is now: ImGui's hover state is a frame old, so a notch
        # right after the pointer crossed into the panel (or out of it) went the wrong way.
        # Over the viewport only an open menu or combo list takes the wheel.
        popup = imgui.is_popup_open("", imgui.PopupFlags_.any_popup)
        over_gui = popup or not self.rect.contains(*self._pointer)
        if over_gui and not held:
            self.platform.mouse_wheel(x_offset, y_offset)
            return
        self.state.viewport_input.wheel(self.state.settings, y_offset)
        self.motion.wheel_turned()
