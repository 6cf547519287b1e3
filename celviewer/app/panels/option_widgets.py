"""ImGui widgets for declared options, built from their declarations.

A slider spans the option's GUI range (``spec(name).gui_range``); a value typed into it
(Ctrl+click) may be anything in the valid range, and everything typed goes through
``apply_gui_value``, which accepts and refuses exactly what a session file and the
command line accept and refuse, with the same sentence. Combos and radio rows list the
declared choices in the window's order.

Each ``*_option`` function draws one widget for the field ``name`` ("outline.width";
"lights.radius" with ``index`` for a light) and returns None, or the sentence that
refused a typed value, for the caller to show.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from imgui_bundle import imgui

from celviewer.app.gui.widgets import tidy
from celviewer.options import Settings, get_path, set_checked, spec, split_name


def apply_gui_value(settings: Settings, name: str, value: Any, index: int | None = None) \
        -> str | None:
    """Set the declared field ``name`` (of light ``index`` for "lights.*") to a value the
    user typed or picked. Returns None when it is set, else the sentence that refuses it
    (settings unchanged): the one a session load and the CLI give for the same value."""
    return set_checked(settings, name, value, index)


def option_value(settings: Settings, name: str, index: int | None = None) -> Any:
    """The current value of a declared field."""
    section, key = split_name(name)
    if section == "lights":
        if index is None:
            raise ValueError(f"{name} needs the light's index")
        return getattr(settings.lights[index], key)
    return get_path(settings, (section, key))


def slider_option(settings: Settings, name: str, label: str, fmt: str = "%.3f",
                  index: int | None = None) -> str | None:
    """A float slider over the declared GUI range; typed values over the valid range."""
    low, high = spec(name).gui_range
    value = option_value(settings, name, index)
    changed, new = imgui.slider_float(label, value, low, high, fmt)
    return apply_gui_value(settings, name, tidy(new), index) if changed else None


def drag_option(settings: Settings, name: str, label: str, speed: float, fmt: str = "%.3f",
                index: int | None = None) -> str | None:
    """A float drag that stays in the GUI range while dragged; typed values over the
    valid range."""
    low, high = spec(name).gui_range
    value = option_value(settings, name, index)
    changed, new = imgui.drag_float(label, value, speed, low, high, fmt)
    return apply_gui_value(settings, name, tidy(new), index) if changed else None


def vector_option(settings: Settings, name: str, label: str, speed: float, fmt: str = "%.3f",
                  index: int | None = None) -> str | None:
    """Three float drags in the declared GUI range (``lights.vector``, ``camera.target``)."""
    low, high = spec(name).gui_range
    vector = option_value(settings, name, index)
    changed, new = imgui.drag_float3(label, list(vector), speed, low, high, fmt)
    if not changed:
        return None
    return apply_gui_value(settings, name, tuple(tidy(v) for v in new), index)


def colour_option(settings: Settings, name: str, label: str, *, alpha: bool = False,
                  swatch: bool = False) -> str | None:
    """A colour picker; ``alpha`` shows the alpha bar; ``swatch`` draws only the colour's
    button (its picker opens on a click), to sit at the start of another widget's row."""
    flags = imgui.ColorEditFlags_.alpha_bar if alpha else imgui.ColorEditFlags_.no_alpha
    if swatch:
        flags |= imgui.ColorEditFlags_.no_inputs
    colour = option_value(settings, name)
    changed, new = imgui.color_edit4(label, list(colour), flags)
    if not changed:
        return None
    return apply_gui_value(settings, name, tuple(round(tidy(c), 4) for c in new))


def size_option(settings: Settings, name: str, label: str) -> str | None:
    """Two integer fields for a ``WxH`` size (``export.size``)."""
    changed, new = imgui.input_int2(label, list(option_value(settings, name)))
    return apply_gui_value(settings, name, (int(new[0]), int(new[1]))) if changed else None


def combo_option(settings: Settings, name: str, label: str,
                 names: Sequence[str] | None = None, index: int | None = None) -> str | None:
    """A combo over the choices the window offers; ``names`` are their shown labels."""
    items = spec(name).gui_items
    value = option_value(settings, name, index)
    current = items.index(value) if value in items else 0
    shown = list(names) if names is not None else [str(item) for item in items]
    changed, picked = imgui.combo(label, current, shown)
    return apply_gui_value(settings, name, items[picked], index) if changed else None


def radio_option(settings: Settings, name: str, label: str,
                 names: Sequence[str] | None = None, index: int | None = None) -> str | None:
    """The choices as radio buttons after ``label``, on as many lines as the panel's width
    needs (a choice that would run past its edge starts the next line)."""
    items = spec(name).gui_items
    value = option_value(settings, name, index)
    style = imgui.get_style()
    right = imgui.get_cursor_pos_x() + imgui.get_content_region_avail().x
    imgui.text(label)
    problem = None
    for position, item in enumerate(items):
        shown = names[position] if names is not None else str(item)
        width = imgui.get_frame_height() + style.item_inner_spacing.x \
            + imgui.calc_text_size(shown).x
        imgui.same_line()
        if imgui.get_cursor_pos_x() + width > right:
            imgui.new_line()
        if imgui.radio_button(f"{shown}##{label}", value == item) and value != item:
            problem = apply_gui_value(settings, name, item, index)
    return problem


def checkbox_option(settings: Settings, name: str, label: str,
                    index: int | None = None) -> str | None:
    changed, new = imgui.checkbox(label, option_value(settings, name, index))
    return apply_gui_value(settings, name, bool(new), index) if changed else None
