"""The viewport's controller: where the viewport is in the window, the camera seen through
it, and what the pointer does in it.

The window hands it the pointer's events after ImGui has seen them; a press inside the
viewport that ImGui does not want starts a drag of :class:`~.input.ViewportInput` (orbit,
pan, zoom, or a light's gizmo), and the wheel zooms or scales a held light's radius.
Alt+click finds the material under the pointer and shows it in the Materials panel.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from imgui_bundle import imgui

from celviewer.app.viewport.input import BUTTON_NAMES, Viewport, ViewportView
from celviewer.app.viewport.motion import MotionQuality
from celviewer.core.geometry.picking import face_material, first_face
from celviewer.core.io.opening import Opening, apply_opening
from celviewer.core.render import camera as camera_math

if TYPE_CHECKING:
    from celviewer.app.gui.imgui_platform import ImGuiPlatform
    from celviewer.app.state import UiState
    from celviewer.core.meshdata import RenderMesh
    from celviewer.options import MaterialLook


#: How long the Materials panel highlights a material found by Alt+click.
PICK_HIGHLIGHT_SECONDS = 1.5
#: moderngl-window's left button.
LEFT_BUTTON = 1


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

    def first_view(self, mesh: RenderMesh, opening: Opening, from_first: bool,
                   own: Mapping[str, MaterialLook] | None = None) -> list[str]:
        """What ``opening`` leaves to a newly opened ``mesh`` (its look, ``own``'s material
        looks over a file's own, its framing, the key light from the camera:
        ``core.io.opening``), seen from the first view where
        ``from_first`` (a file opened in the window) or from the camera as it is (the view
        the command line asked for)."""
        settings = self.state.settings
        if from_first:
            camera_math.reset(settings.camera, self.aspect())
        named = apply_opening(settings, mesh, self.aspect(), opening, own=own)
        if opening.key_light:
            self.state.selected = None
        return named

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
        if button == LEFT_BUTTON and modifiers.alt:
            self.pick_material(x, y)
            return
        self._drag_button = button
        self.state.viewport_input.press(self.state.settings, self.view(), self.rect.local(x, y),
                                        BUTTON_NAMES[button], shift=bool(modifiers.shift),
                                        ctrl=bool(modifiers.ctrl), gizmos=self.state.show_gizmos)

    def pick_material(self, x: float, y: float) -> str | None:
        """The material drawn at window pixel (x, y): selected in the Materials panel (its
        tab shown, scrolled to, its look opened) and highlighted for a moment."""
        state, mesh = self.state, self.state.mesh
        if mesh is None:
            return None
        origin, direction = self.view().ray(self.rect.local(x, y))
        face = first_face(mesh.positions, mesh.faces, origin, direction)
        if face is None:
            state.messages.info("No material there: Alt+click on the model", topic="pick")
            return None
        name = face_material(mesh.source, face).name
        state.picked_material, state.picked_shown = name, False
        state.picked_until = time.monotonic() + PICK_HIGHLIGHT_SECONDS
        state.show_panel, state.open_section = True, "Materials"
        state.messages.info(f"Material {name}", topic="pick")
        return name

    def highlight_in(self) -> float | None:
        """Seconds until a picked material's highlight ends (a frame is due then)."""
        left = self.state.picked_until - time.monotonic()
        return left if left > 0 else None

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
