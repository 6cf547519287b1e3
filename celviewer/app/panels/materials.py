"""The Materials section: each material of the mesh (name, colour swatch, texture thumbnail)
and the artist's overrides for it (ramp, shade colour, outline colour and width, lines).

Overrides live in ``settings.materials`` by material name (``MaterialOverride``), so they
are saved in sessions and apply again when the same file (or another with the same names)
is opened. Every value is checked by the declaration of the global setting it overrides
(``core.render.materials.override_spec``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from imgui_bundle import imgui

from celviewer.app.gui.widgets import tooltip
from celviewer.core.meshdata import Material
from celviewer.core.render.materials import material_override, override_spec

if TYPE_CHECKING:
    import moderngl

    from celviewer.app.actions import Actions
    from celviewer.app.state import UiState

THUMBNAIL = 40.0  # pixels at 100 % scale
_GLOBAL = "(global ramp)"


class Thumbnails:
    """Small GL copies of the materials' textures, for ``imgui.image``; made on first sight
    and freed with the mesh they belong to. ``images`` is the ImGui renderer's table of
    textures by GL name."""

    def __init__(self, ctx: moderngl.Context, images: dict[int, Any]) -> None:
        self.ctx = ctx
        self.images = images
        self._made: dict[int, Any] = {}
        self._mesh: int | None = None

    def __call__(self, mesh: object, material: Material) -> int | None:
        if material.texture is None:
            return None
        if id(mesh) != self._mesh:
            self.release()
            self._mesh = id(mesh)
        key = id(material.texture)
        texture = self._made.get(key)
        if texture is None:
            from PIL import Image

            image = Image.fromarray(material.texture)
            image.thumbnail((64, 64))
            data = np.ascontiguousarray(np.asarray(image.convert("RGBA")))
            texture = self.ctx.texture(image.size, 4, data.tobytes())
            self._made[key] = texture
            self.images[texture.glo] = texture
        return int(texture.glo)

    def release(self) -> None:
        for texture in self._made.values():
            self.images.pop(texture.glo, None)
            texture.release()
        self._made.clear()


def draw_materials_section(state: UiState, actions: Actions) -> None:
    mesh = state.mesh
    if mesh is None:
        imgui.text_disabled("Open a mesh to see its materials.")
        return
    materials = mesh.source.materials
    if not materials:
        imgui.text_disabled("This mesh has no materials.")
        return
    names = {m.name for m in materials}
    for index, material in enumerate(materials):
        imgui.push_id(f"material{index}")
        _material_row(state, mesh, material)
        imgui.pop_id()
    stale = [o.name for o in state.settings.materials if o.name not in names]
    if stale:
        imgui.text_disabled(f"Overrides kept for materials not in this mesh: {', '.join(stale)}")


def _material_row(state: UiState, mesh: object, material: Material) -> None:
    size = imgui.ImVec2(THUMBNAIL, THUMBNAIL)
    imgui.color_button("##swatch", imgui.ImVec4(*material.color), 0, size)
    tooltip(f"Base colour {tuple(round(c, 3) for c in material.color)}")
    thumbnails = getattr(state, "thumbnails", None)
    glo = thumbnails(mesh, material) if thumbnails is not None else None
    if glo is not None:
        imgui.same_line()
        imgui.image(imgui.ImTextureRef(glo), size)
        tooltip(material.texture_name or "texture")
    imgui.same_line()
    imgui.begin_group()
    imgui.text(material.name)
    details = [material.alpha_mode.lower()]
    if material.alpha_mode == "MASK":
        details[0] += f" {material.alpha_cutoff:g}"
    details.append("double-sided" if material.double_sided else "single-sided")
    imgui.text_disabled(", ".join(details))
    imgui.end_group()
    if imgui.tree_node("Overrides"):
        _overrides(state, material.name)
        imgui.tree_pop()


def _set(state: UiState, name: str, key: str, value: Any) -> None:
    """Set one override field if its declaration accepts the value; else say why."""
    problem = None if value is None or value == [] else override_spec(key).problem(value)
    if problem:
        state.messages.error(f"{name}: {key} {problem}.")
        return
    override = material_override(state.settings, name, create=True)
    setattr(override, key, value)


def _overrides(state: UiState, name: str) -> None:
    from celviewer.core.shading.ramp import preset_names, ramp_from_spec

    override = material_override(state.settings, name)
    ramp = override.ramp if override is not None and override.ramp_texels else ""
    items = [_GLOBAL, *preset_names()]
    current = items.index(ramp) if ramp in items else (0 if not ramp else -1)
    label = ramp or _GLOBAL
    if imgui.begin_combo("Ramp", label if current != -1 else ramp):
        for position, item in enumerate(items):
            if imgui.selectable(item, position == current)[0]:
                if item == _GLOBAL:
                    _set(state, name, "ramp", "")
                    _set(state, name, "ramp_texels", [])
                else:
                    _set(state, name, "ramp_texels", ramp_from_spec(item).to_settings())
                    _set(state, name, "ramp", item)
        imgui.end_combo()
    tooltip("The ramp this material is shaded with, or the global one")
    for key, text in (("shade_color", "Shade colour"), ("outline_color", "Outline colour")):
        value = getattr(override, key) if override is not None else None
        on, checked = imgui.checkbox(f"##{key}", value is not None)
        if on:
            default = (0.3, 0.3, 0.45, 1.0) if key == "shade_color" else \
                tuple(state.settings.outline.color)
            _set(state, name, key, default if checked else None)
            value = default if checked else None
        imgui.same_line()
        if value is None:
            imgui.text_disabled(f"{text} (global)")
        else:
            changed, new = imgui.color_edit4(text, list(value),
                                             imgui.ColorEditFlags_.no_inputs)
            if changed:
                _set(state, name, key, tuple(round(float(c), 4) for c in new))
    width = override.outline_width if override is not None else None
    on, checked = imgui.checkbox("##outline_width", width is not None)
    if on:
        width = float(state.settings.outline.width) if checked else None
        _set(state, name, "outline_width", width)
    imgui.same_line()
    if width is None:
        imgui.text_disabled("Outline width (global)")
    else:
        low, high = override_spec("outline_width").gui_range
        changed, new = imgui.slider_float("Outline width", float(width), low, high, "%.1f px")
        if changed:
            _set(state, name, "outline_width", round(float(new), 2))
    casts = override.casts_lines if override is not None else True
    changed, new = imgui.checkbox("Casts lines", casts)
    if changed:
        _set(state, name, "casts_lines", bool(new))
    tooltip("Whether this material draws outlines")
