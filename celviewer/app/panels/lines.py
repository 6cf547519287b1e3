"""The Outline and Lines sections of the side panel: the outline's method, width and colour,
each line type's switch, colour and width, the crease angle, widths that follow the image,
normal smoothing, and the strokes (taper, width curve, colour from the base colour of the
outline and of each line type that is on, and the split angle), folded away in one row so
the Shading tab fits the window.

A line type's colour, width and stroke settings follow the outline's until the user sets
them; the widgets show the value in use, and "as outline" hands the set values back to the
outline.
"""

from __future__ import annotations

from imgui_bundle import imgui

from celviewer.app.actions import Actions
from celviewer.app.gui.widgets import last_rect, tidy, tooltip
from celviewer.app.panels.option_widgets import (
    apply_gui_value,
    checkbox_option,
    colour_option,
    combo_option,
    declared_option,
    radio_option,
    slider_option,
)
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

#: The stroke settings each line has (the outline's, and each type's following them).
_STROKE_KEYS = ("taper", "width_by", "color_from_base")
_STROKE_TIPS = {
    "taper": "strokes narrow to nothing over this many pixels at both open ends (0: off)",
    "width_by": "the width along a stroke: constant, distance:NEAR_PX,FAR_PX[,NEAR,FAR] "
                "(nearer lines wider), vertex-color:R|G|B|A or texture:FILE (the width times "
                "its value); Enter applies it",
    "color_from_base": "the line takes each material's base colour times this factor (a "
                       "darker base, as in anime styles); a colour of the line's own wins",
}
_STROKE_LABELS = {"taper": "taper", "width_by": "width curve",
                  "color_from_base": "colour from base"}


def _refused(state: UiState, problem: str | None) -> None:
    if problem:
        state.messages.error(f"{problem}.")


def _placed(state: UiState, name: str, problem: str | None, tip: str | None = None) -> None:
    """After an option's widget: where it is (for the tests), its tooltip, its refusal."""
    state.line_rects[name] = last_rect()
    if tip:
        tooltip(tip)
    _refused(state, problem)


def draw_outline_section(state: UiState, actions: Actions) -> None:
    settings, outline = state.settings, state.settings.outline
    # switch, colour and width on one row, as each line type's
    _refused(state, checkbox_option(settings, "outline.enabled", "outline (O)"))
    imgui.same_line()
    _refused(state, colour_option(settings, "outline.color", "##outline colour", alpha=True,
                                  swatch=True))
    tooltip("outline colour")
    imgui.same_line()
    imgui.set_next_item_width(imgui.get_content_region_avail().x * 0.6)
    _refused(state, slider_option(settings, "outline.width", "px ([ ])", "%.1f"))
    # a combo: four choices as radio buttons take two rows of a full tab
    _refused(state, combo_option(settings, "outline.method", "method"))
    if outline.method == "hull":
        _refused(state, radio_option(settings, "outline.hull_units", "hull width in",
                                     ("pixels", "world units")))
        if outline.hull_units == "world":
            _refused(state, slider_option(settings, "outline.hull_world_width", "hull width",
                                          "%.4f"))
    elif outline.method == "screen":
        _placed(state, "outline.screen_depth",
                slider_option(settings, "outline.screen_depth", "depth jump", "%.3f"),
                "an edge where the depth jumps by more than this share of the nearer depth")
        _placed(state, "outline.screen_normal",
                slider_option(settings, "outline.screen_normal", "normal turn", "%.0f deg"),
                "an edge where the surface turns by more than this angle (180: none)")
        _placed(state, "outline.screen_materials",
                checkbox_option(settings, "outline.screen_materials", "material edges"),
                "an edge where the material changes")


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
    own = [f"lines.{kind}_{key}" for key in ("color", "width", *_STROKE_KEYS)
           if getattr(lines, f"{kind}_{key}") is not None]
    if own:
        imgui.same_line()
        if imgui.small_button(f"as outline##{kind}"):
            for name in own:
                apply_gui_value(settings, name, None)
        state.line_rects[f"lines.{kind}/as outline"] = last_rect()


def _strokes_node(state: UiState) -> None:
    """The strokes of the outline and of each line type that is on, and the split angle,
    folded away in one row."""
    settings = state.settings
    opened = imgui.tree_node("strokes")
    state.line_rects["strokes"] = last_rect()
    tooltip("taper, width curve and colour from the base colour of the outline and of each "
            "line type that is on (a type's follow the outline's until set)")
    if not opened:
        return
    # the outline's taper and width curve are greyed where the method has no strokes (their
    # declarations' ``applies``: declared_option)
    groups = [("outline", [(f"outline.{key}", key) for key in _STROKE_KEYS])]
    groups += [(kind, [(f"lines.{kind}_{key}", key) for key in _STROKE_KEYS])
               for kind in LINE_TYPES if getattr(settings.lines, kind)]
    for group, names in groups:
        imgui.separator_text(group)
        for name, key in names:
            _placed(state, name, declared_option(settings, name,
                                                 f"{_STROKE_LABELS[key]}##{group}",
                                                 _STROKE_TIPS[key]))
    imgui.separator()
    _placed(state, "lines.split_angle",
            slider_option(settings, "lines.split_angle", "split angle", "%.0f deg"),
            "tapered strokes end where they turn by more than this angle (180: only at their "
            "ends and where three lines meet)")
    imgui.tree_pop()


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
    _strokes_node(state)
