"""The band strip of the ramp editor: the baked ramp with its stops beneath it.

Press a stop's marker and drag to move a band edge; click a band to select it (its colour
is then one pick away); double-click to add a stop; right-click a marker, or press Delete
with a stop selected, to remove it. A ramp without stops (an explicit texel list) gets
constant stops at its band edges on the first stop edit. The edit maths at the top is pure,
so it is unit-tested without a window.
"""

from __future__ import annotations

from dataclasses import dataclass

from imgui_bundle import imgui

from celviewer.app.gui.widgets import ui_scale
from celviewer.core.shading.ramp import Ramp
from celviewer.core.shading.stops import sample_stops, set_stops, stops_of_ramp
from celviewer.options import Color3, RampSettings, RampStop

# --- stop edits ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class StripLayout:
    left: float
    width: float

    def x_of(self, position: float) -> float:
        return self.left + position * self.width

    def position_at(self, x: float) -> float:
        return min(max((x - self.left) / self.width, 0.0), 1.0)

    def stop_near(self, stops: list[RampStop], x: float, radius: float) -> int | None:
        """The stop whose marker is nearest to ``x`` within ``radius`` pixels."""
        near = [(abs(self.x_of(p) - x), k) for k, (p, _c) in enumerate(stops)]
        near = [entry for entry in near if entry[0] <= radius]
        return min(near)[1] if near else None


def band_at(stops: list[RampStop], position: float) -> int:
    """The stop whose band holds ``position``: the last one at or below it (Blender's
    constant rule), the first where none is."""
    index = 0
    for k, (p, _c) in enumerate(stops):
        if p <= position:
            index = k
    return index


def move_stop(stops: list[RampStop], index: int, position: float) -> tuple[list[RampStop], int]:
    """Stops with stop ``index`` moved to ``position``, re-sorted, and its new index."""
    moved = (min(max(round(position, 4), 0.0), 1.0), stops[index][1])
    rest = stops[:index] + stops[index + 1:]
    new_index = sum(1 for p, _c in rest if p <= moved[0])
    return [*rest[:new_index], moved, *rest[new_index:]], new_index


def add_stop(stops: list[RampStop], interpolation: str, position: float) \
        -> tuple[list[RampStop], int]:
    """A new stop at ``position`` with the colour the ramp has there (nothing changes until
    it is moved or coloured), and its index."""
    r, g, b = (round(float(c), 4) for c in sample_stops(stops, interpolation, [position])[0])
    new: RampStop = (round(position, 4), (r, g, b))
    index = sum(1 for p, _c in stops if p <= new[0])
    return [*stops[:index], new, *stops[index:]], index


def remove_stop(stops: list[RampStop], index: int) -> list[RampStop]:
    """Stops without stop ``index``; the last stop stays (a ramp needs a colour)."""
    if len(stops) <= 1:
        return list(stops)
    return stops[:index] + stops[index + 1:]


def recolour_stop(stops: list[RampStop], index: int, colour: Color3) -> list[RampStop]:
    return [(p, colour) if k == index else (p, c) for k, (p, c) in enumerate(stops)]


def ensure_stops(ramp: RampSettings) -> None:
    """Give an explicit texel list the constant stops that bake back to it."""
    if not ramp.stops:
        ramp.stops = stops_of_ramp(Ramp.from_settings(ramp.texels))
        ramp.interpolation = "constant"


# --- the widget ----------------------------------------------------------------------------------

_STRIP_HEIGHT = 22.0
_MARKER_HEIGHT = 10.0
_GRAB_RADIUS = 7.0


def _u32(r: float, g: float, b: float, a: float = 1.0) -> int:
    return imgui.color_convert_float4_to_u32(imgui.ImVec4(r, g, b, a))


class StopStrip:
    """The strip's interaction state; ``selected`` is the selected stop's index."""

    def __init__(self) -> None:
        self.selected: int | None = None
        self.dragging = False
        #: Whether Delete should remove the selected stop (the strip was clicked last).
        self.has_focus = False
        #: Strip rectangle in window pixels, as last drawn (tests drive it through this).
        self.rect: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)

    def delete_selected(self, ramp: RampSettings) -> bool:
        """Remove the selected stop (Delete); False when there is none to remove."""
        if not self.has_focus or self.selected is None or len(ramp.stops) <= 1:
            return False
        set_stops(ramp, remove_stop(ramp.stops, min(self.selected, len(ramp.stops) - 1)))
        self.selected = None
        return True

    def draw(self, ramp: RampSettings) -> None:
        scale = ui_scale()
        height = (_STRIP_HEIGHT + _MARKER_HEIGHT) * scale
        draw = imgui.get_window_draw_list()
        origin = imgui.get_cursor_screen_pos()
        width = max(imgui.get_content_region_avail().x, 1.0)
        imgui.invisible_button("##ramp_stops", (width, height),
                               imgui.ButtonFlags_.mouse_button_left
                               | imgui.ButtonFlags_.mouse_button_right)
        self.rect = (origin.x, origin.y, origin.x + width, origin.y + height)
        layout = StripLayout(origin.x, width)
        self._interact(ramp, layout, _GRAB_RADIUS * scale)
        texels = ramp.texels
        band_bottom = origin.y + _STRIP_HEIGHT * scale
        for index, texel in enumerate(texels):
            x0 = layout.left + index * width / len(texels)
            x1 = layout.left + (index + 1) * width / len(texels)
            draw.add_rect_filled((x0, origin.y), (x1, band_bottom), _u32(*texel))
        for k, (position, colour) in enumerate(ramp.stops):
            x = layout.x_of(position)
            tip, base = band_bottom, band_bottom + _MARKER_HEIGHT * scale
            half = 5.0 * scale
            outline = _u32(1.0, 0.75, 0.1) if k == self.selected else _u32(1, 1, 1, 0.8)
            draw.add_triangle_filled((x, tip), (x - half, base), (x + half, base), _u32(*colour))
            draw.add_triangle((x, tip), (x - half, base), (x + half, base), outline, 1.5)
            draw.add_line((x, origin.y), (x, tip), _u32(0, 0, 0, 0.35), 1.0)
        if imgui.is_item_hovered() and not self.dragging:
            imgui.set_tooltip("drag a stop to move a band edge; click a band to colour it;\n"
                              "double-click to add a stop; right-click or Delete removes one")

    def _interact(self, ramp: RampSettings, layout: StripLayout, radius: float) -> None:
        mouse = imgui.get_mouse_pos()
        hovered = imgui.is_item_hovered()
        if imgui.is_mouse_clicked(imgui.MouseButton_.left) and not hovered:
            self.has_focus = False
        if not imgui.is_mouse_down(imgui.MouseButton_.left):
            self.dragging = False
        if not hovered and not self.dragging:
            return
        position = layout.position_at(mouse.x)
        if hovered and imgui.is_mouse_double_clicked(imgui.MouseButton_.left):
            ensure_stops(ramp)
            stops, self.selected = add_stop(ramp.stops, ramp.interpolation, position)
            set_stops(ramp, stops)
            self.dragging, self.has_focus = False, True
            return
        if hovered and imgui.is_mouse_clicked(imgui.MouseButton_.left):
            ensure_stops(ramp)
            grabbed = layout.stop_near(ramp.stops, mouse.x, radius)
            self.selected = grabbed if grabbed is not None else band_at(ramp.stops, position)
            self.dragging, self.has_focus = grabbed is not None, True
        elif (self.dragging and self.selected is not None and self.selected < len(ramp.stops)
              and ramp.stops[self.selected][0] != round(position, 4)):
            stops, self.selected = move_stop(ramp.stops, self.selected, position)
            set_stops(ramp, stops)
        if hovered and imgui.is_mouse_clicked(imgui.MouseButton_.right) and ramp.stops:
            target = layout.stop_near(ramp.stops, mouse.x, radius)
            if target is not None and len(ramp.stops) > 1:
                set_stops(ramp, remove_stop(ramp.stops, target))
                self.selected = None
