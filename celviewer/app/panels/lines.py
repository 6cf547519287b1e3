"""The Lines section of the side panel: each line type's switch, colour and width, the
crease angle, widths that follow the image, and normal smoothing.

A line type's colour and width follow the outline's until the user sets them; the widgets
show the value in use, and "as outline" hands a set value back to the outline.
"""

from __future__ import annotations

from imgui_bundle import imgui

from celviewer.app.actions import Actions
from celviewer.app.gui.widgets import tidy, tooltip
from celviewer.app.panels.option_widgets import apply_gui_value, checkbox_option, slider_option
from celviewer.app.state import UiState
from celviewer.options import LINE_TYPES, spec

_TIPS = {
    "crease": "edges where the faces meet at more than the crease angle, both faces in view",
    "boundary": "open edges of the surface",
    "material": "borders between faces of different materials (an OBJ's usemtl groups, a "
                "glTF's primitives)",
    "intersection": "where two surfaces cross without sharing an edge (found once per mesh, "
                    "in the background)",
}


def _refused(state: UiState, problem: str | None) -> None:
    if problem:
        state.messages.error(f"{problem}.")


def _style_row(state: UiState, kind: str) -> None:
    settings = state.settings
    lines, outline = settings.lines, settings.outline
    colour = getattr(lines, f"{kind}_color")
    width = getattr(lines, f"{kind}_width")
    shown = list(outline.color if colour is None else colour)
    imgui.same_line()
    changed, new = imgui.color_edit4(f"##{kind} colour", shown,
                                     imgui.ColorEditFlags_.no_inputs
                                     | imgui.ColorEditFlags_.alpha_bar)
    if changed:
        _refused(state, apply_gui_value(settings, f"lines.{kind}_color",
                                        tuple(round(tidy(c), 4) for c in new)))
    imgui.same_line()
    imgui.set_next_item_width(imgui.get_content_region_avail().x * 0.5)
    low, high = spec(f"lines.{kind}_width").gui_range
    changed, value = imgui.slider_float(f"px##{kind}", float(outline.width if width is None
                                                             else width), low, high, "%.1f")
    if changed:
        _refused(state, apply_gui_value(settings, f"lines.{kind}_width", tidy(value)))
    if colour is not None or width is not None:
        imgui.same_line()
        if imgui.small_button(f"as outline##{kind}"):
            apply_gui_value(settings, f"lines.{kind}_color", None)
            apply_gui_value(settings, f"lines.{kind}_width", None)


def draw_lines_section(state: UiState, actions: Actions) -> None:
    settings = state.settings
    for kind in LINE_TYPES:
        _refused(state, checkbox_option(settings, f"lines.{kind}", kind))
        tooltip(_TIPS[kind])
        _style_row(state, kind)
    _refused(state, slider_option(settings, "lines.crease_angle", "crease angle", "%.0f deg"))
    _refused(state, slider_option(settings, "lines.reference_height", "reference height",
                                  "%.0f px"))
    tooltip("widths are pixels at an image this tall and scale with the picture's height "
            "(0: exact pixels)")
    low, high = (int(v) for v in spec("smoothing.normals").gui_range)
    changed, steps = imgui.slider_int("normal smoothing", int(settings.smoothing.normals),
                                      low, high)
    if changed:
        _refused(state, apply_gui_value(settings, "smoothing.normals", int(steps)))
    tooltip("smooths the shading normals this many times for clean bands on scans; shown "
            "when the computation (in the background) ends; the outline does not move")
