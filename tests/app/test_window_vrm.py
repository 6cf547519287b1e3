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
