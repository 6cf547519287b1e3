"""The look sections of the panel's Shading tab: the look presets with Save look / Load look,
the shade colour (drawn in the Shading section, beside the base colour it pairs with, as
MToon pairs lit and shade colours) and the Highlight and rim section. Widgets come from the
declarations in ``celviewer.options``; a look is applied through ``celviewer.look``."""

from __future__ import annotations

from typing import TYPE_CHECKING

from imgui_bundle import imgui

from celviewer.app.documents import files
from celviewer.app.gui.widgets import tooltip
from celviewer.app.panels.option_widgets import apply_gui_value, colour_option, slider_option
from celviewer.look import LOOK_PRESETS
from celviewer.options import spec

if TYPE_CHECKING:
    from celviewer.app.actions import Actions
    from celviewer.app.state import UiState

def _refused(state: UiState, problem: str | None) -> None:
    if problem:
        state.messages.error(f"{problem}.")


def draw_look_section(state: UiState, actions: Actions) -> None:
    _draw_presets(state)
    _draw_files(state, actions)


def _draw_presets(state: UiState) -> None:
    """One button per preset, as many to a row as fit the panel."""
    style = imgui.get_style()
    right = imgui.get_cursor_pos_x() + imgui.get_content_region_avail().x
    for position, name in enumerate(LOOK_PRESETS):
        width = imgui.calc_text_size(name).x + 2 * style.frame_padding.x
        if position:
            imgui.same_line()
            if imgui.get_cursor_pos_x() + width > right:
                imgui.new_line()
        if imgui.button(name):
            files.apply_look_preset(state, name)
        tooltip(f"The {name} look: shading, ramp, light colours and outline (the mesh and "
                "camera stay)")


def _draw_files(state: UiState, actions: Actions) -> None:
    field = state.fields.look
    clicked = field.draw(("Load", "Save"), state.native_dialogs)
    if clicked == "Load":
        files.load_look_file(state, field.path)
    elif clicked == "Save":
        files.save_look_file(state, field.path)
    elif clicked == "browse":
        imgui.open_popup("look_browse")
    if imgui.begin_popup("look_browse"):
        if imgui.selectable("Load a look...", False)[0]:
            actions.commands.browse("look_load")
        if imgui.selectable("Save the look as...", False)[0]:
            actions.commands.browse("look_save")
        imgui.end_popup()


def draw_shade_colour(state: UiState) -> None:
    """The shade colour's switch and colour (off: the dark bands are the base colour's)."""
    settings = state.settings
    shade = settings.shading.shade_color
    changed, on = imgui.checkbox("shade colour", shade is not None)
    tooltip("MToon's shade colour: dark bands take it, the brightest band the lit colour")
    if changed:
        _refused(state, apply_gui_value(settings, "shading.shade_color",
                                        spec("shading.shade_color").start if on else None))
    if settings.shading.shade_color is not None:
        imgui.same_line()
        _refused(state, colour_option(settings, "shading.shade_color", "##shade"))


def draw_highlight_rim_section(state: UiState, actions: Actions) -> None:
    """Each band's colour at the start of its size slider's row, always there, so the slider
    does not move under the pointer when the band comes on; its softness (and the rim's
    light mix) indented below while it is on."""
    settings = state.settings
    _refused(state, colour_option(settings, "highlight.color", "##highlight colour",
                                  swatch=True))
    tooltip("colour of the highlight band")
    imgui.same_line()
    _refused(state, slider_option(settings, "highlight.size", "highlight", "%.3f"))
    tooltip("A hard specular band where N.H >= 1 - size (0: off)")
    if settings.highlight.size > 0:
        imgui.indent()
        _refused(state, slider_option(settings, "highlight.softness",
                                      "softness##highlight", "%.1f"))
        imgui.unindent()
    _refused(state, colour_option(settings, "rim.color", "##rim colour", swatch=True))
    tooltip("colour of the rim band")
    imgui.same_line()
    _refused(state, slider_option(settings, "rim.width", "rim", "%.3f"))
    tooltip("A band where N.V < width (0: off)")
    if settings.rim.width > 0:
        imgui.indent()
        _refused(state, slider_option(settings, "rim.softness", "softness##rim", "%.1f"))
        _refused(state, slider_option(settings, "rim.light_mix", "light mix##rim", "%.2f"))
        tooltip("0: all round; 1: only where a light reaches")
        imgui.unindent()
