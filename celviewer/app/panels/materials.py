"""The Materials section: each material of the mesh (name, colour swatch, texture thumbnail)
and its look: every per-material option (``celviewer.options.material_options``), each
shown as the material draws with it, with a widget derived from its declaration.

A material's look lives in ``settings.materials`` by material name (``MaterialLook``), so it
is saved in sessions and looks and applies again when the same file (or another with the
same names) is opened. An option the material does not set shows the scene's value, dimmed;
editing it makes it the material's own, and "inherit" hands it back to the scene. Every
value is checked by the option's own declaration.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from imgui_bundle import imgui

from celviewer.app.gui.widgets import elided, last_rect, tooltip
from celviewer.app.panels.option_widgets import MaterialEdit, declared_option
from celviewer.core.meshdata import Material
from celviewer.options import material_options, section_label, split_name

if TYPE_CHECKING:
    import moderngl

    from celviewer.app.actions import Actions
    from celviewer.app.state import UiState
    from celviewer.core.meshdata import RenderMesh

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
    stale = [name for name in state.settings.materials if name not in names]
    if stale:
        imgui.text_disabled(f"Looks kept for materials not in this mesh: {', '.join(stale)}")


def _material_row(state: UiState, mesh: object, material: Material) -> None:
    picked = getattr(state, "picked_material", None) == material.name
    if picked and time.monotonic() < state.picked_until:
        low = imgui.get_cursor_screen_pos()
        width = imgui.get_content_region_avail().x
        imgui.get_window_draw_list().add_rect_filled(
            low, (low.x + width, low.y + THUMBNAIL),
            imgui.get_color_u32(imgui.ImVec4(1.0, 0.75, 0.1, 0.35)), 3.0)
    found = picked and not state.picked_shown  # Alt+click found it: scroll, open its look
    if found:
        imgui.set_scroll_here_y(0.2)
        state.picked_shown = True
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
    own = len(state.settings.materials.get(material.name) or ())
    if own:
        details.append(f"{own} setting{'s' if own > 1 else ''} of its own")
    imgui.text_disabled(", ".join(details))
    imgui.end_group()
    if found:
        imgui.set_next_item_open(True)
    if imgui.tree_node("Look"):
        draw_material_look(state, material.name)
        imgui.tree_pop()


def _refused(state: UiState, problem: str | None) -> None:
    if problem:
        state.messages.error(f"{problem}.")


def _inherit_button(state: UiState, edit: MaterialEdit, names: tuple[str, ...],
                    key: str) -> None:
    """After a row the material sets: the button that gives it back to the scene."""
    if not any(edit.owns(name) for name in names):
        return
    imgui.same_line()
    clicked = imgui.small_button(f"inherit##{key}")
    state.material_rects[f"{edit.material}/{key}/inherit"] = last_rect()
    if clicked:
        for name in names:
            edit.inherit(name)
    tooltip("Take the scene's value again")


def draw_material_look(state: UiState, material: str) -> None:
    """Every per-material option of ``material``: the ramp, then each section's options."""
    edit = MaterialEdit(state.settings, material)
    # room after each widget for its label and the inherit button
    imgui.push_item_width(imgui.get_content_region_avail().x * 0.5)
    try:
        _look_rows(state, edit)
    finally:
        imgui.pop_item_width()


def _look_rows(state: UiState, edit: MaterialEdit) -> None:
    material = edit.material
    _ramp_row(state, edit)
    section = None
    for name in material_options():
        group, key = split_name(name)
        if group == "ramp":
            continue
        if group != section:
            section = group
            imgui.separator_text(group)
        inherited = not edit.owns(name)
        if inherited:
            imgui.push_style_color(imgui.Col_.text, imgui.get_style_color_vec4(
                imgui.Col_.text_disabled))
        _refused(state, declared_option(edit, name, f"{key.replace('_', ' ')}##{name}"))
        state.material_rects[f"{material}/{name}"] = last_rect()
        if inherited:
            imgui.pop_style_color()
        tooltip(f"{section_label(group)}: {'the scene' if inherited else 'this material'}'s "
                f"{key.replace('_', ' ')}")
        _inherit_button(state, edit, (name,), name)


#: The ramp choices beside the presets.
SCENE_RAMP = "(the scene's ramp)"
EDITED_RAMP = "the ramp being edited"


def _ramp_row(state: UiState, edit: MaterialEdit) -> None:
    """The material's ramp: the scene's, a preset, a copy of the ramp being edited, or a
    ramp file of any type."""
    from celviewer.core.shading.ramp import preset_names
    from celviewer.look import set_material_ramp

    own = edit.owns("ramp.texels")
    label = edit.value("ramp.source") if own else SCENE_RAMP
    if imgui.begin_combo("ramp", label):
        for item in (SCENE_RAMP, EDITED_RAMP, *preset_names()):
            if imgui.selectable(item, item == label)[0]:
                if item == SCENE_RAMP:
                    edit.inherit("ramp.source")
                elif item == EDITED_RAMP:
                    set_material_ramp(state.settings, edit.material, state.settings.ramp)
                else:
                    _refused(state, edit.set("ramp.source", item))
        imgui.end_combo()
    tooltip("The ramp this material is shaded with: the scene's, a preset, a copy of the "
            "ramp in the editor, or a file")
    _inherit_button(state, edit, ("ramp.source",), "ramp")
    path = state.fields.material_ramp
    if path.draw(("Load",), False) == "Load":
        _refused(state, edit.set("ramp.source", path.path))
    if own and edit.value("ramp.stops"):
        _refused(state, declared_option(edit, "ramp.interpolation", "interpolation##ramp"))


def mesh_textures(state: UiState, mesh: RenderMesh) -> list[tuple[str, str]]:
    """(material, texture file) of each textured material, in the file's order; an attached
    texture is every material's."""
    attached = state.settings.mesh.texture
    if attached:
        return [("", Path(attached).name)]
    named = [(material.name, Path(material.texture_name).name)
             for material in mesh.source.materials if material.texture_name]
    if not named and mesh.source.texture_name:
        return [("", Path(mesh.source.texture_name).name)]
    return named


def draw_texture_list(state: UiState, mesh: RenderMesh) -> None:
    """The Scene tab's line of the mesh's texture, or a line for each textured material
    where they differ."""
    textures = mesh_textures(state, mesh)
    if len({texture for _, texture in textures}) <= 1:
        imgui.text_disabled(f"texture: {textures[0][1] if textures else 'none'}")
        return
    imgui.text_disabled(f"textures ({len(textures)} materials):")
    indent = imgui.get_style().indent_spacing
    for material, texture in textures:
        imgui.bullet_text(elided(f"{material}: {texture}",
                                 imgui.get_content_region_avail().x - indent))
        tooltip(f"{texture}: material {material}'s base colour texture")
