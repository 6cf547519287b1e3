"""How the window's ImGui looks: its font and style, set on the current context.

Apart from the window's platform code so that headless panel tests measure text with the
font the window draws it in (a tab label that fits there fits in the window)."""

from __future__ import annotations

from pathlib import Path

import imgui_bundle
from imgui_bundle import imgui

FONT_PATH = Path(imgui_bundle.__file__).resolve().parent / "assets" / "fonts" / "DroidSans.ttf"
FONT_SIZE = 15.0


def apply_theme(content_scale: float) -> None:
    """The font (before the first frame) and the style, scaled by ``content_scale``."""
    if FONT_PATH.is_file():
        imgui.get_io().fonts.add_font_from_file_ttf(str(FONT_PATH), FONT_SIZE)
    imgui.style_colors_dark()
    style = imgui.get_style()
    style.window_rounding = 4.0
    style.frame_rounding = 3.0
    style.scale_all_sizes(content_scale)
    style.font_scale_dpi = content_scale
