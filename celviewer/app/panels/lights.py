"""The Lights section of the side panel: cast shadows and their settings, then each light
(on/off, kind, place, radius, colour, intensity, whether it casts a shadow).

The shadow controls sit with the lights because a shadow is a light's: the section's
switch turns every casting light's shadow on, and each light's "casts a shadow" box takes
that one light out (``;shadow=no`` on the command line).
"""

from __future__ import annotations

import math

from imgui_bundle import imgui

from celviewer.app.actions import Actions
from celviewer.app.gui.widgets import last_rect, tooltip
from celviewer.app.panels.option_widgets import (
    apply_gui_value,
    checkbox_option,
    combo_option,
    drag_option,
    slider_option,
    vector_option,
)
from celviewer.app.state import UiState
from celviewer.options import MAX_LIGHTS, MAX_SHADOW_LIGHTS


def _refused(state: UiState, problem: str | None) -> None:
    """Show the sentence that refused a typed value (the one the CLI and sessions give)."""
    if problem:
        state.messages.error(f"{problem}.")


def draw_lights_section(state: UiState, actions: Actions) -> None:
    _draw_shadows(state)
    imgui.separator()
    commands = actions.commands
    lights = state.settings.lights
    full = len(lights) >= MAX_LIGHTS
    imgui.begin_disabled(full)
    if imgui.button("+ directional"):
        commands.add_light("directional")
    imgui.same_line()
    if imgui.button("+ point"):
        commands.add_light("point")
    imgui.end_disabled()
    if not lights:
        imgui.text_disabled("No lights: everything is in the darkest band.")
    remove: int | None = None
    for index, light in enumerate(lights):
        imgui.push_id(f"light{index}")
        selected = state.selected == index
        _refused(state, checkbox_option(state.settings, "lights.enabled", "##on", index))
        tooltip("On / off")
        imgui.same_line()
        label = f"{index + 1}  {'point' if light.kind == 'point' else 'directional'}"
        if state.settings.shadows.enabled and not light.shadow:
            label += "  (no shadow)"
        if imgui.selectable(label, selected, 0,
                            (imgui.get_content_region_avail().x - 30, 0))[0]:
            state.selected = None if selected else index
        imgui.same_line()
        if imgui.small_button("x"):
            remove = index
        tooltip("Remove this light")
        if selected:
            imgui.indent()
            _draw_light(state, index)
            imgui.unindent()
        imgui.pop_id()
    if remove is not None:
        commands.remove_light(remove)


def _draw_shadows(state: UiState) -> None:
    """The Shadows switch, and while it is on the edge's softness, the bias and the map's
    size."""
    settings = state.settings
    _refused(state, checkbox_option(settings, "shadows.enabled", "Shadows (D)"))
    state.light_rects["shadows"] = last_rect()
    tooltip("Lights cast shadows: a point in a light's shadow gets nothing from that light, "
            f"so it falls into the ramp's darkest band (the first {MAX_SHADOW_LIGHTS} "
            "casting lights)")
    if not settings.shadows.enabled:
        return
    imgui.indent()
    _refused(state, slider_option(settings, "shadows.softness", "softness", "%.1f px"))
    tooltip("Soften the shadow's edge over about this many pixels (0: hard, as toon "
            "shadows are)")
    _refused(state, slider_option(settings, "shadows.bias", "bias", "%.2f texels"))
    tooltip("Move each point this many shadow-map texels off its surface before the test: "
            "more if curved surfaces show specks of shadow (acne), less if light leaks "
            "under objects")
    _refused(state, combo_option(settings, "shadows.map_size", "map size"))
    tooltip("The shadow map's side in texels: larger, sharper shadows, slower to redraw "
            "when a light moves")
    imgui.unindent()


def _draw_light(state: UiState, index: int) -> None:
    """The selected light's kind, place, radius, colour, intensity and shadow switch."""
    light = state.settings.lights[index]
    _refused(state, combo_option(state.settings, "lights.kind", "kind", index=index))
    name = "position" if light.kind == "point" else "toward light"
    _refused(state, vector_option(state.settings, "lights.vector", name, 0.01, index=index))
    if light.kind == "directional":
        if imgui.small_button("normalise"):
            x, y, z = light.vector
            length = math.sqrt(x * x + y * y + z * z)
            light.vector = (x / length, y / length, z / length)
    else:
        _refused(state, drag_option(state.settings, "lights.radius", "radius", 0.01,
                                    index=index))
    _draw_light_colour(state, index)
    _refused(state, checkbox_option(state.settings, "lights.shadow", "casts a shadow", index))
    state.light_rects[f"casts/{index}"] = last_rect()
    tooltip("Whether this light casts a shadow while Shadows is on")


def _draw_light_colour(state: UiState, index: int) -> None:
    """The light's colour button and intensity slider (both scale its N.L per channel)."""
    light = state.settings.lights[index]
    changed, new = imgui.color_edit3("colour", list(light.color),
                                     imgui.ColorEditFlags_.no_inputs)
    if changed:
        colour = tuple(round(float(c), 4) for c in new)
        _refused(state, apply_gui_value(state.settings, "lights.color", colour, index))
    imgui.same_line()
    imgui.set_next_item_width(imgui.get_content_region_avail().x * 0.5)
    _refused(state, slider_option(state.settings, "lights.intensity", "intensity", "%.2f",
                                  index=index))
