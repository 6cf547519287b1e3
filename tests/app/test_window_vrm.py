"""A VRM opened in the real window: its MToon materials open in their MToon look (the
loading path's one rule, as ``celviewer render`` applies it), and the window draws that look
as ``celviewer render`` does."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from test_window import (
    Viewer,
    display,  # noqa: F401 - a fixture
    mesh_mask,
)
from test_window_first_impression import default_scene_session, open_typed

from celviewer.core.io import load_mesh
from celviewer.options import MaterialLook, to_dict

from paths import DATA

GODETTE = DATA / "vrm" / "godot_vrm_godette" / "Godette_vrm_v4.vrm"


@pytest.fixture
def viewer(display: str, tmp_path: Path):  # noqa: F811 - the fixture imported above
    started = Viewer(display, tmp_path, default_scene_session())
    yield started
    started.close()


def test_a_vrm_opened_in_the_window_shows_its_mtoon_look(viewer):
    shutil.copy(GODETTE, viewer.folder / GODETTE.name)
    state = open_typed(viewer, GODETTE.name)
    mtoon = {material.name: material.file_look
             for material in load_mesh(GODETTE).source.materials if material.file_look}
    assert mtoon, "Godette's materials are MToon"
    materials = state["settings"]["materials"]
    for name, look in mtoon.items():
        assert materials[name] == json.loads(json.dumps(to_dict(MaterialLook(look)))), name
    assert any("materials open in their MToon look" in text for text in state["messages"])

    viewer.move(60, 300)
    viewer.show_gizmos(False)  # gizmos are not part of the picture
    viewer.wait(lambda s: not s["messages"], timeout=20)
    state = viewer.settle(3)
    on_screen = viewer.viewport(viewer.grab())
    height, width = on_screen.shape[:2]
    # the window's settings, as a session: celviewer render then draws the same look
    session = viewer.folder / "window.json"
    session.write_text(json.dumps({"format": "celviewer-session", "version": 3,
                                   **state["settings"]}))
    exported = viewer.folder / "exported.png"
    result = subprocess.run([sys.executable, "-m", "celviewer", "render", "--session",
                             str(session), "--size", f"{width}x{height}", "-o", str(exported)],
                            capture_output=True, text=True, timeout=180)
    assert result.returncode == 0, result.stderr
    rendered = np.asarray(Image.open(exported).convert("RGB"))
    assert mesh_mask(rendered).mean() > 0.05
    different = np.abs(on_screen.astype(int) - rendered.astype(int)).max(axis=2) > 8
    assert different.mean() < 0.005, f"{different.mean():.2%} of pixels differ"


UV_TEST = DATA / "vrm" / "vrmspec_mtoon_uv_animation_test" / \
    "VRMC_materials_mtoon_UV_Animation_Test.vrm"


def test_the_window_plays_a_uv_animation_and_draws_a_still_look_on_demand(viewer):
    """The window's clock drives MToon's UV animation: with no input, frames keep coming and
    the picture moves; the default scene before it plays nothing."""
    state = viewer.settle(3)
    assert not state["animating"] and state["animation_seconds"] == 0.0
    shutil.copy(UV_TEST, viewer.folder / UV_TEST.name)
    open_typed(viewer, UV_TEST.name)
    viewer.move(60, 300)
    viewer.show_gizmos(False)
    state = viewer.wait(lambda s: s["animating"] and not s["messages"], timeout=30)
    first = viewer.viewport(viewer.grab())
    # no input from here on: the frames and the clock move by themselves
    start = state
    # (more than a fading message's last frames: ~5)
    state = viewer.wait(lambda s: s["frame"] >= start["frame"] + 20 and
                        s["animation_seconds"] >= start["animation_seconds"] + 1.0)
    assert state["settings"]["export"]["time"] == 0.0  # the clock is not an edit
    moved = viewer.viewport(viewer.grab())
    changed = np.abs(first.astype(int) - moved.astype(int)).max(axis=2) > 8
    assert changed.sum() > 200, f"{changed.sum()} pixels moved"


def _open_next(viewer: Viewer, source: Path) -> dict:
    """Type ``source``'s name (copied beside the window) into the emptied open field."""
    shutil.copy(source, viewer.folder / source.name)
    viewer.move(60, 300)
    viewer.key("ctrl+o")
    viewer.wait(lambda s: s["typing"])
    typed = len(viewer.state()["open_field"])
    if typed:
        viewer.xdotool("key", "--repeat", typed, "BackSpace")
        viewer.wait(lambda s: s["open_field"] == "")
    viewer.type_into_open_field(source.name)
    viewer.key("Return")
    state = viewer.wait(lambda s: (s["mesh"] == source.name and not s["loading"])
                        or s["last_error"] is not None, timeout=60)
    viewer.xdotool("key", "Escape")
    return state


@pytest.mark.parametrize("files", [[
    DATA / "vrm" / "univrm_emission_migration" / "EmissionMigration_v0.107.0.vrm",
    DATA / "vrm" / "three_vrm_mtoon_cube_gltf" / "cube_mtoon_packed.glb",
    DATA / "vrm" / "three_vrm_mtoon_cube_gltf" / "khr_emissive_strength_mtoon_packed.glb",
    DATA / "vrm" / "vrmmetalkit_mtoon_conformance" / "mtoon_shadingToony_0.vrm",
]])
def test_the_window_opens_the_other_vrm_and_mtoon_files(viewer, files):
    """Beside Godette and the UV test above: a VRM 0.x file with MToon beside Standard and
    Unlit materials, glTF with MToon (every texture slot; emissive strength), a VRM 1.0
    sweep file; each drawn, in its MToon look, with no error."""
    for source in files:
        state = _open_next(viewer, source)
        assert state["last_error"] is None, state["last_error"]
        mtoon = [m.name for m in load_mesh(source).source.materials if m.file_look]
        assert mtoon and set(mtoon) <= set(state["settings"]["materials"]), source.name
        assert state["drawn_triangles"] and state["gl_errors"] == 0, source.name
        assert any("open in their MToon look" in text for text in state["messages"])
