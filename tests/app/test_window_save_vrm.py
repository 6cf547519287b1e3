"""Save as VRM in the real window: a VRM opened, one of its material's MToon values edited in
the Materials section, saved from the Output tab's Export section; the file reads back with
the new value and the rest of the file as it was (the binary chunk byte for byte, the JSON
equal but the edited value)."""

from __future__ import annotations

import shutil

import pytest
from test_window import (
    WINDOW_SIZE,
    Viewer,
    display,  # noqa: F401 - a fixture
)
from test_window_bugs import centre, click
from test_window_first_impression import default_scene_session, open_typed

from celviewer.core.io import load_mesh
from celviewer.export.gltf_write import read_glb

from paths import DATA

pytestmark = [pytest.mark.window, pytest.mark.gl]

VRM = DATA / "vrm" / "vrmmetalkit_mtoon_conformance" / "mtoon_default.vrm"
MTOON = "VRMC_materials_mtoon"


def _scrolled_into_view(viewer: Viewer, rect_of) -> list[float]:
    """Wheel the side panel until the widget ``rect_of(state)`` finds is inside the window."""
    for _ in range(40):
        state = viewer.settle(2)
        rect = rect_of(state)
        if rect is not None and rect[1] > 20 and rect[1] + rect[3] <= WINDOW_SIZE[1]:
            return rect
        x = state["viewport"][2] + 100  # over the panel
        viewer.xdotool("mousemove", round(viewer.origin[0] + x),
                       round(viewer.origin[1] + WINDOW_SIZE[1] / 2), "click",
                       5 if rect is None or rect[1] > 20 else 4)
        viewer.wait(lambda s, r=rect, f=state["frame"]: rect_of(s) != r or s["frame"] > f + 1)
    state = viewer.state()
    raise AssertionError(f"the widget never came into view: {rect_of(state)}; tab "
                         f"{state['shown_tab']}, messages {state['messages']}")


def _type(viewer: Viewer, text: str) -> None:
    typed = viewer.state()["path_fields"]["model"]["text"]
    for char in text:
        viewer.xdotool("type", char)
        typed += char
        viewer.wait(lambda s, t=typed: s["path_fields"]["model"]["text"] == t)


def test_a_vrm_edited_in_the_window_is_saved_with_only_that_value_changed(display, tmp_path):  # noqa: F811
    viewer = Viewer(display, tmp_path, default_scene_session())
    try:
        shutil.copy(VRM, viewer.folder / VRM.name)
        state = open_typed(viewer, VRM.name)
        material = load_mesh(VRM).source.materials[0].name
        # Alt+click on the model: the Materials section shows its look, open
        x, y, width, height = state["viewport"]
        viewer.move(x + width / 2, y + height / 2)
        viewer.settle(2)
        viewer.xdotool("keydown", "alt")
        viewer.xdotool("click", 1)
        viewer.xdotool("keyup", "alt")
        viewer.wait(lambda s: s["picked_material"] == material)
        key = f"{material}/outline.lighting_mix"
        rect = _scrolled_into_view(viewer, lambda s: s["material_rects"].get(key))
        before = viewer.state()["settings"]["materials"][material]["outline"]["lighting_mix"]
        click(viewer, rect[0] + rect[3], rect[1] + rect[3] / 2)  # near the slider's left end
        state = viewer.wait(lambda s: s["settings"]["materials"][material]["outline"]
                            ["lighting_mix"] != before)
        edited = state["settings"]["materials"][material]["outline"]["lighting_mix"]
        assert 0.0 <= edited < 0.5

        tab = _scrolled_into_view(viewer, lambda s: s["tabs"]["Output"])  # the panel scrolled
        click(viewer, *centre(tab))
        rect = _scrolled_into_view(
            viewer, lambda s: s["path_fields"]["model"]["rects"].get("field")
            if s["shown_tab"] == "Output" else None)
        click(viewer, *centre(rect))
        viewer.wait(lambda s: s["typing"])
        _type(viewer, "edited.vrm")
        state = viewer.state()
        click(viewer, *centre(state["path_fields"]["model"]["rects"]["Save as VRM"]))
        saved = viewer.folder / "edited.vrm"
        state = viewer.wait(lambda s: s["last_export"] == str(saved) or
                            s["last_error"] is not None)
        assert state["last_error"] is None and saved.is_file(), state["last_error"]
        assert any("Saved" in m for m in state["messages"])

        # saved again over it: refused, and the file kept
        written = saved.read_bytes()
        click(viewer, *centre(state["path_fields"]["model"]["rects"]["Save as VRM"]))
        state = viewer.wait(lambda s: s["last_error"] is not None)
        assert "already exists, so it was not overwritten" in state["last_error"]
        assert saved.read_bytes() == written
    finally:
        viewer.close()

    original, after = read_glb(VRM), read_glb(saved)
    assert after.rest == original.rest
    extension = after.document["materials"][0]["extensions"][MTOON]
    assert extension.pop("outlineLightingMixFactor") == pytest.approx(edited, abs=1e-6)
    original.document["materials"][0]["extensions"][MTOON].pop("outlineLightingMixFactor", None)
    assert after.document == original.document
    look = load_mesh(saved).source.materials[0].file_look
    assert look["outline.lighting_mix"] == pytest.approx(edited, abs=1e-6)
