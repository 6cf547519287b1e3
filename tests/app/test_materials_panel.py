"""The Materials section draws each material and edits overrides through their
declarations, without a window; thumbnails are GL textures the ImGui renderer can draw."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest
from materialfixtures import Quad, checker, solid, write_glb

from celviewer.app.panels import materials as materials_panel
from celviewer.core.io import load_mesh
from celviewer.core.render.materials import material_override
from celviewer.options import MaterialOverride, Settings, to_dict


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
                           thumbnails=thumbnails)


def test_section_draws_every_material_and_changes_nothing(frame, two_materials) -> None:
    state = _state(two_materials)
    before = to_dict(state.settings)
    materials_panel.draw_materials_section(state, None)
    for material in two_materials.source.materials:
        materials_panel._overrides(state, material.name)
    assert to_dict(state.settings) == before and state.messages.errors == []
    materials_panel.draw_materials_section(_state(None), None)


def test_overrides_go_through_the_declarations(frame, two_materials) -> None:
    state = _state(two_materials)
    materials_panel._set(state, "skin", "outline_width", 5.0)
    materials_panel._set(state, "skin", "casts_lines", False)
    assert state.settings.materials == [MaterialOverride("skin", outline_width=5.0,
                                                         casts_lines=False)]
    materials_panel._set(state, "skin", "outline_width", 99.0)
    assert material_override(state.settings, "skin").outline_width == 5.0
    assert state.messages.errors == ["skin: outline_width must be between 0 and 64 pixels, "
                                     "got 99.0."]
    # an override for a material this mesh does not have is kept, and said
    state.settings.materials.append(MaterialOverride("hair", casts_lines=False))
    materials_panel.draw_materials_section(state, None)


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
