"""ImGui widgets for declared options, built from their declarations.

A slider spans the option's GUI range (``spec(name).gui_range``); a value typed into it
(Ctrl+click) may be anything in the valid range, and everything typed goes through
``apply_gui_value``, which accepts and refuses exactly what a session file and the
command line accept and refuse, with the same sentence. Combos and radio rows list the
declared choices in the window's order.

Each ``*_option`` function draws one widget for the field ``name`` ("outline.width";
"lights.radius" with ``index`` for a light) and returns None, or the sentence that
refused a typed value, for the caller to show. ``declared_option`` picks the widget from
the declaration itself, greyed out, with the reason as its tooltip, while the option has no
effect (its declaration's ``applies``: a taper with the hull outline). The widgets edit the
scene's settings, or one material's look through a ``MaterialEdit``.
"""

from __future__ import annotations

import types
import typing
from collections.abc import Sequence
from typing import Any, Union

from imgui_bundle import imgui

from celviewer.app.gui.widgets import tidy, tooltip
from celviewer.core.errors import CelviewerError
from celviewer.options import (
    UNIT_RANGE,
    OptionError,
    Settings,
    Spec,
    get_path,
    inapplicable,
    material_settings,
    set_checked,
    spec,
    split_name,
)


class MaterialEdit:
    """One material's look as the widgets edit it: a value reads as the material draws with
    it (its own, else the scene's), and an edit sets the material's own."""

    def __init__(self, settings: Settings, material: str) -> None:
        self.settings = settings
        self.material = material

    def value(self, name: str) -> Any:
        return get_path(material_settings(self.settings, self.material), split_name(name))

    def owns(self, name: str) -> bool:
        """Whether the material sets ``name`` itself (else it inherits the scene's)."""
        look = self.settings.materials.get(self.material)
        return look is not None and name in look

    def set(self, name: str, value: Any) -> str | None:
        from celviewer.look import set_material_option

        try:
            set_material_option(self.settings, self.material, name, value)
        except OptionError as error:
            return f"{self.material}: {error}"
        except CelviewerError as error:  # a ramp file that cannot be read
            return f"{self.material}: {str(error).rstrip('.')}"
        return None

    def inherit(self, name: str) -> None:
        from celviewer.look import inherit_material_option

        inherit_material_option(self.settings, self.material, name)


#: What the widgets edit: the scene's settings or one material's look.
Target = Settings | MaterialEdit


def apply_gui_value(settings: Target, name: str, value: Any, index: int | None = None) \
        -> str | None:
    """Set the declared field ``name`` (of light ``index`` for "lights.*") to a value the
    user typed or picked. Returns None when it is set, else the sentence that refuses it
    (settings unchanged): the one a session load and the CLI give for the same value."""
    if isinstance(settings, MaterialEdit):
        return settings.set(name, value)
    return set_checked(settings, name, value, index)


def option_value(settings: Target, name: str, index: int | None = None) -> Any:
    """The current value of a declared field."""
    if isinstance(settings, MaterialEdit):
        return settings.value(name)
    section, key = split_name(name)
    if section == "lights":
        if index is None:
            raise ValueError(f"{name} needs the light's index")
        return getattr(settings.lights[index], key)
    return get_path(settings, (section, key))


def slider_option(settings: Target, name: str, label: str, fmt: str = "%.3f",
                  index: int | None = None, shown: float | None = None) -> str | None:
    """A float slider over the declared GUI range; typed values over the valid range.
    ``shown``: the value to show where the option's own is None."""
    low, high = spec(name).gui_range
    value = option_value(settings, name, index) if shown is None else shown
    changed, new = imgui.slider_float(label, value, low, high, fmt)
    return apply_gui_value(settings, name, tidy(new), index) if changed else None


def int_slider_option(settings: Target, name: str, label: str) -> str | None:
    """An integer slider over the declared GUI range."""
    low, high = (int(v) for v in spec(name).gui_range)
    changed, new = imgui.slider_int(label, int(option_value(settings, name)), low, high)
    return apply_gui_value(settings, name, int(new)) if changed else None


def drag_option(settings: Target, name: str, label: str, speed: float, fmt: str = "%.3f",
                index: int | None = None) -> str | None:
    """A float drag that stays in the GUI range while dragged; typed values over the
    valid range."""
    low, high = spec(name).gui_range
    value = option_value(settings, name, index)
    changed, new = imgui.drag_float(label, value, speed, low, high, fmt)
    return apply_gui_value(settings, name, tidy(new), index) if changed else None


def vector_option(settings: Target, name: str, label: str, speed: float, fmt: str = "%.3f",
                  index: int | None = None) -> str | None:
    """Three float drags in the declared GUI range (``lights.vector``, ``camera.target``)."""
    low, high = spec(name).gui_range
    vector = option_value(settings, name, index)
    changed, new = imgui.drag_float3(label, list(vector), speed, low, high, fmt)
    if not changed:
        return None
    return apply_gui_value(settings, name, tuple(tidy(v) for v in new), index)


def colour_option(settings: Target, name: str, label: str, *, alpha: bool = False,
                  swatch: bool = False, shown: Sequence[float] | None = None) -> str | None:
    """A colour picker; ``alpha`` shows the alpha bar; ``swatch`` draws only the colour's
    button (its picker opens on a click), to sit at the start of another widget's row.
    ``shown``: the colour to show where the option's own is None."""
    flags = imgui.ColorEditFlags_.alpha_bar if alpha else imgui.ColorEditFlags_.no_alpha
    if swatch:
        flags |= imgui.ColorEditFlags_.no_inputs
    colour = option_value(settings, name) if shown is None else shown
    changed, new = imgui.color_edit4(label, list(colour), flags)
    if not changed:
        return None
    return apply_gui_value(settings, name, tuple(round(tidy(c), 4) for c in new))


def size_option(settings: Target, name: str, label: str) -> str | None:
    """Two integer fields for a ``WxH`` size (``export.size``)."""
    changed, new = imgui.input_int2(label, list(option_value(settings, name)))
    return apply_gui_value(settings, name, (int(new[0]), int(new[1]))) if changed else None


def combo_option(settings: Target, name: str, label: str,
                 names: Sequence[str] | None = None, index: int | None = None) -> str | None:
    """A combo over the choices the window offers; ``names`` are their shown labels."""
    items = spec(name).gui_items
    value = option_value(settings, name, index)
    current = items.index(value) if value in items else 0
    shown = list(names) if names is not None else [str(item) for item in items]
    changed, picked = imgui.combo(label, current, shown)
    return apply_gui_value(settings, name, items[picked], index) if changed else None


def radio_option(settings: Target, name: str, label: str,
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


#: Text being typed into a text field, by the field's label: shown until it is applied.
_typing: dict[str, str] = {}


def text_option(settings: Target, name: str, label: str, shown: str | None = None) -> str | None:
    """A text field (a width curve such as ``distance:6,1``), applied on Enter or when the
    field loses focus, so a half-typed value is never refused on the way.
    ``shown``: the text to show where the option's own is None."""
    text = str(option_value(settings, name) if shown is None else shown)
    edited, new = imgui.input_text(label, _typing.get(label, text))
    if edited:
        _typing[label] = new
    if not imgui.is_item_deactivated():
        return None
    typed = _typing.pop(label, text).strip()
    return apply_gui_value(settings, name, typed) if typed != text else None


def checkbox_option(settings: Target, name: str, label: str,
                    index: int | None = None) -> str | None:
    changed, new = imgui.checkbox(label, option_value(settings, name, index))
    return apply_gui_value(settings, name, bool(new), index) if changed else None


def _optional(hint: Any) -> tuple[Any, bool]:
    """``Color4 | None`` -> (``Color4``, True)."""
    if typing.get_origin(hint) in (Union, types.UnionType):
        kept = [arg for arg in typing.get_args(hint) if arg is not type(None)]
        return kept[0], len(kept) < len(typing.get_args(hint))
    return hint, False


def declared_option(settings: Target, name: str, label: str,
                    tip: str | None = None) -> str | None:
    """The widget an option's declaration calls for: a checkbox for a switch, a combo for a
    choice, a colour picker for a colour, a slider for a number, a text field for text. An
    option whose None stands for another (``follows``) shows that one's value until set; one
    whose None means off (``start``) gets a checkbox that switches it on at its ``start``
    value. ``tip``: its tooltip, which an option without effect in the scene
    (``options.inapplicable``) replaces with the reason, greyed out."""
    scene = settings.settings if isinstance(settings, MaterialEdit) else settings
    reason = inapplicable(scene, name)
    imgui.begin_disabled(reason is not None)
    try:
        problem = _declared_widget(settings, name, label)
    finally:
        imgui.end_disabled()
    shown = tip if reason is None else f"no effect: {reason}"
    if shown:
        tooltip(shown)  # (ImGui's tooltips show over disabled items too)
    return problem


def _declared_widget(settings: Target, name: str, label: str) -> str | None:
    declared = spec(name)
    hint, optional = _optional(declared.hint)
    value = option_value(settings, name)
    shown = value
    if optional and value is None:
        if declared.follows is not None:
            shown = option_value(settings, declared.follows)
        if shown is None:  # off, or following one that is off
            changed, on = imgui.checkbox(label, False)
            return apply_gui_value(settings, name, declared.start) if changed and on else None
    elif optional and declared.follows is None:
        changed, on = imgui.checkbox(f"##{label} on", True)
        if changed and not on:
            return apply_gui_value(settings, name, None)
        imgui.same_line()
    if hint is bool:
        return checkbox_option(settings, name, label)
    if declared.choices is not None:
        return combo_option(settings, name, label)
    if _is_colour(declared, shown):
        return colour_option(settings, name, label, alpha=len(shown) == 4, shown=shown)
    if hint is int:
        return int_slider_option(settings, name, label)
    if hint is float:
        return slider_option(settings, name, label, _format(declared.unit), shown=shown)
    if hint is str:
        return text_option(settings, name, label, shown=shown)
    raise LookupError(f"{name} has no widget of its own")


def _is_colour(declared: Spec, value: Any) -> bool:
    """A colour is declared as three or four components in 0..1 (a vector has coordinates)."""
    return isinstance(value, tuple) and len(value) in (3, 4) and declared.valid == UNIT_RANGE


def _format(unit: str) -> str:
    return {"pixels": "%.1f px", "degrees": "%.0f deg"}.get(unit, "%.3f")
