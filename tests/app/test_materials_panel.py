"""The Materials section draws each material and edits every per-material option of its look
through the option's declaration, headless ImGui driven by real mouse events; thumbnails are
GL textures the ImGui renderer can draw."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest
from imgui_bundle import imgui
from imgui_events import click
from materialfixtures import Quad, checker, solid, write_glb

from celviewer.app.panels import materials as materials_panel
from celviewer.app.panels.option_widgets import MaterialEdit
from celviewer.app.state import PathFields
from celviewer.core.io import load_mesh
from celviewer.options import MaterialLook, Settings, material_options, to_dict

from paths import DATA


class Messages:
    def __init__(self) -> None:
        self.errors: list[str] = []

    def error(self, text: str) -> None:
        self.errors.append(text)


@pytest.fixture
def two_materials(tmp_path: Path):
    return load_mesh(write_glb(tmp_path / "two.glb", [
        Quad((-0.6, 0, 0), texture=solid((255, 0, 0, 255)), name="skin"),
        Quad((0.6, 0, 0), texture=checker(), name="lace", alpha_mode="MASK")]))


def _state(mesh, settings: Settings | None = None, thumbnails=None) -> SimpleNamespace:
    return SimpleNamespace(settings=settings or Settings(), mesh=mesh, messages=Messages(),
                           thumbnails=thumbnails, fields=PathFields(), material_rects={})


def test_section_draws_every_material_and_changes_nothing(frame, two_materials) -> None:
    state = _state(two_materials)
    state.settings.materials["lace"] = MaterialLook({"rim.width": 0.2, "ramp.texels": [
        (0.2, 0.2, 0.2), (1.0, 1.0, 1.0)], "ramp.stops": [], "shading.shade_color": None})
    before = to_dict(state.settings)
    materials_panel.draw_materials_section(state, None)
    for material in two_materials.source.materials:
        materials_panel.draw_material_look(state, material.name)
    assert to_dict(state.settings) == before and state.messages.errors == []
    # a widget for every per-material option but the ramp's (one row: the ramp)
    assert {key.split("/")[1] for key in state.material_rects if key.count("/") == 1} == \
        {name for name in material_options() if not name.startswith("ramp.")}
    materials_panel.draw_materials_section(_state(None), None)


def test_edits_go_through_the_declarations(frame, two_materials) -> None:
    state = _state(two_materials)
    edit = MaterialEdit(state.settings, "skin")
    assert edit.set("outline.width", 5.0) is None
    assert edit.set("outline.enabled", False) is None
    assert state.settings.materials == {"skin": MaterialLook({"outline.width": 5.0,
                                                              "outline.enabled": False})}
    assert edit.set("outline.width", 99.0) == \
        "skin: outline.width must be between 0 and 64 pixels, got 99.0"
    assert state.settings.materials["skin"].get("outline.width") == 5.0
    assert edit.set("ramp.source", "nowhere.ggr").startswith("skin: nowhere.ggr: no such")
    edit.inherit("outline.width")
    edit.inherit("outline.enabled")
    assert state.settings.materials == {}  # nothing of its own left
    # a look for a material this mesh does not have is kept, and said
    state.settings.materials["hair"] = MaterialLook({"outline.enabled": False})
    materials_panel.draw_materials_section(state, None)


def test_mouse_edits_a_materials_look_and_inherit_gives_it_back(window_frames,
                                                                two_materials) -> None:
    state = _state(two_materials)
    state.settings.rim.width = 0.1
    scroll = [0.0]  # the panel is taller than the window: the rim rows are scrolled to

    def draw() -> None:
        imgui.set_next_window_pos(imgui.ImVec2(0, 0))
        imgui.set_next_window_size(imgui.ImVec2(600, 780))
        imgui.begin("materials")
        imgui.set_scroll_y(scroll[0])
        materials_panel.draw_material_look(state, "skin")
        imgui.end()

    def scrolled(to: float) -> dict:
        scroll[0] = to
        for _ in range(3):
            window_frames(draw)
        return state.material_rects

    click(window_frames, draw, scrolled(0.0)["skin/outline.enabled"], 0.05)
    assert state.settings.materials["skin"].values == {"outline.enabled": False}
    rim = scrolled(400.0)["skin/rim.width"]
    assert rim[1] + rim[3] < 780  # in view
    click(window_frames, draw, rim, 0.3)
    skin = state.settings.materials["skin"]
    assert 0.05 < skin.get("rim.width") < 0.3 and state.settings.rim.width == 0.1
    click(window_frames, draw, scrolled(0.0)["skin/shading.shade_color"], 0.05)
    assert skin.get("shading.shade_color") == (0.97, 0.81, 0.86, 1.0)  # its declared start
    click(window_frames, draw, scrolled(400.0)["skin/rim.width/inherit"])
    assert "rim.width" not in state.settings.materials["skin"]
    assert state.messages.errors == []


def test_thumbnails_are_registered_and_freed(two_materials) -> None:
    # a context of its own, as `celviewer render` makes: making the tests' shared context
    # this early would leave it to outlive the render commands' contexts (tests/cli), whose
    # release takes the EGL display it depends on with them
    from celviewer.core.render.offscreen import create_context

    ctx = create_context()
    try:
        images: dict[int, object] = {}
        thumbnails = materials_panel.Thumbnails(ctx, images)
        skin, lace = two_materials.source.materials
        first = thumbnails(two_materials, skin)
        assert first in images and thumbnails(two_materials, skin) == first
        assert thumbnails(two_materials, lace) in images and len(images) == 2
        thumbnails.release()
        assert images == {} and ctx.error == "GL_NO_ERROR"
    finally:
        ctx.release()


def test_the_scene_tab_names_each_materials_texture_file(frame) -> None:
    """Flight Helmet's six materials and their five external PNGs: each material with its
    own file (one line "HoseMat (embedded in FlightHelmet.gltf)" before: trimesh keeps no
    file name); an attached texture is every material's, one line."""
    helmet = load_mesh(DATA / "gltf" / "flighthelmet" / "FlightHelmet.gltf")
    state = _state(helmet)
    textures = dict(materials_panel.mesh_textures(state, helmet))
    assert textures["HoseMat"] == textures["RubberWoodMat"] == \
        "FlightHelmet_Materials_RubberWoodMat_BaseColor.png"
    assert textures["LensesMat"] == "FlightHelmet_Materials_LensesMat_BaseColor.png"
    assert len(textures) == 6 and len(set(textures.values())) == 5
    materials_panel.draw_texture_list(state, helmet)
    state.settings.mesh.texture = "/art/skin.png"
    assert materials_panel.mesh_textures(state, helmet) == [("", "skin.png")]
    materials_panel.draw_texture_list(state, helmet)


def test_a_picked_material_is_scrolled_to_with_its_look_open(frame, two_materials) -> None:
    """Alt+click's material (``picked_material``): its look opens (its widgets are drawn),
    the other's stays shut."""
    import time

    state = _state(two_materials)
    state.picked_material, state.picked_shown = "lace", False
    state.picked_until = time.monotonic() + 1.0
    materials_panel.draw_materials_section(state, None)
    assert state.picked_shown
    assert {key.split("/")[0] for key in state.material_rects} == {"lace"}
