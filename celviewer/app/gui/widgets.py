"""Small ImGui helpers the panels share: typed path fields, choice rows, tooltips."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TypeVar

from imgui_bundle import imgui

T = TypeVar("T", bound=str)


@dataclass
class PathField:
    """A typed path with action buttons: the way to name a file that always works,
    even where no native dialog exists (e.g. under Xvfb without zenity).

    Enter in the field means the action, where there is one; with two (Load, Save)
    Enter does nothing, since either guess could be the wrong one.
    """

    id: str
    hint: str
    text: str = ""
    focus_requested: bool = False
    #: Where the field and each button were last drawn (x, y, width, height), for the probe.
    rects: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)

    def draw(self, actions: Sequence[str], browse: bool) -> str | None:
        """Draw the field and its buttons; returns the action clicked, ``"browse"`` for
        the dialog button, or None."""
        chosen: str | None = None
        style = imgui.get_style()
        buttons_width = sum(imgui.calc_text_size(a).x + style.frame_padding.x * 2
                            + style.item_spacing.x for a in actions)
        if browse:
            buttons_width += imgui.calc_text_size("...").x + style.frame_padding.x * 2 \
                + style.item_spacing.x
        imgui.set_next_item_width(max(imgui.get_content_region_avail().x - buttons_width, 80.0))
        if self.focus_requested:
            imgui.set_keyboard_focus_here()
            self.focus_requested = False
        entered, self.text = imgui.input_text_with_hint(
            f"##{self.id}", self.hint, self.text, imgui.InputTextFlags_.enter_returns_true)
        self.rects["field"] = last_rect()
        if entered and self.text.strip() and len(actions) == 1:
            chosen = actions[0]
        if browse:
            imgui.same_line()
            if imgui.button(f"...##{self.id}"):
                chosen = "browse"
            self.rects["browse"] = last_rect()
            tooltip("Browse for the file (the system's dialog, or a browser in the window)")
        for action in actions:
            imgui.same_line()
            if imgui.button(f"{action}##{self.id}") and self.text.strip():
                chosen = action
            self.rects[action] = last_rect()
        return chosen

    @property
    def path(self) -> str:
        return self.text.strip().strip('"')


def last_rect() -> tuple[float, float, float, float]:
    """The last item's rectangle in window pixels: x, y, width, height."""
    low, high = imgui.get_item_rect_min(), imgui.get_item_rect_max()
    return (low.x, low.y, high.x - low.x, high.y - low.y)


def ui_scale() -> float:
    """The display's content scale (1 at 96 dpi), for sizes the panels choose themselves."""
    return imgui.get_style().font_scale_dpi


def tooltip(text: str) -> None:
    """A tooltip on the last item, shown on hover."""
    if imgui.is_item_hovered(imgui.HoveredFlags_.for_tooltip):
        imgui.set_tooltip(text)




# Value widgets that write back only on an actual edit. ImGui hands floats back
# through float32 every frame; assigning them unconditionally would turn 0.9 into
# 0.8999999761581421 in the settings (and into a spurious undo step).


def elided(text: str, width: float) -> str:
    """``text`` cut in the middle ("FlightHel...Color.png") to fit ``width`` pixels."""
    if imgui.calc_text_size(text).x <= width:
        return text
    keep = len(text)
    while keep > 2:
        keep -= 1
        head, tail = text[:(keep + 1) // 2], text[len(text) - keep // 2:]
        if imgui.calc_text_size(f"{head}...{tail}").x <= width:
            return f"{head}...{tail}"
    return "..."


def tidy(value: float) -> float:
    """A float as a person would type it (six significant digits)."""
    return float(f"{value:.6g}")


def clamped(value: float, low: float, high: float, fallback: float) -> float:
    """``value`` within ``[low, high]``; NaN gives ``fallback``. ImGui's sliders and drags
    accept any typed number (Ctrl+click), and a value outside the widget's range must not
    reach the settings, where a saved session would then be refused."""
    if math.isnan(value):
        return fallback
    return tidy(min(max(value, low), high))




def slider_float(label: str, value: float, low: float, high: float, fmt: str = "%.3f") -> float:
    changed, new = imgui.slider_float(label, value, low, high, fmt)
    return clamped(new, low, high, value) if changed else value

