"""--watch in the real window: a mesh or texture rewritten on disk reloads, and the camera
and the look stay as they were."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
from PIL import Image
from test_window import (
    BACKGROUND,
    SPOT,
    SPOT_TEXTURE,
    Viewer,
    display,  # noqa: F401 - a fixture
    mesh_mask,
)


def triangles(messages: list[str]) -> int | None:
    for message in messages:
        found = re.search(r"Opened \S+: ([\d,]+) triangles", message)
        if found:
            return int(found.group(1).replace(",", ""))
    return None


def test_watch_reloads_mesh_and_texture_keeping_camera_and_look(display, tmp_path: Path):  # noqa: F811
    mesh, texture = tmp_path / "model.obj", tmp_path / "skin.png"
    shutil.copy(SPOT, mesh)
    shutil.copy(SPOT_TEXTURE, texture)
    session = {"mesh": {"path": str(mesh), "texture": str(texture)},
               "view": {"msaa": 0, "background": [*BACKGROUND, 1.0]},
               "camera": {"azimuth": 150.0, "elevation": 10.0},
               "shading": {"mode": "textured"},
               "outline": {"width": 5.0}}
    viewer = Viewer(display, tmp_path, session, args=("--watch",))
    try:
        viewer.move(60, 300)
        viewer.key("bracketright")  # a look edited in the window: outline 6 px
        before = viewer.wait(lambda s: s["settings"]["outline"]["width"] == 6.0)
        assert "Reload on change" not in str(before["messages"])
        viewer.key("g")
        viewer.wait(lambda s: not s["messages"])
        picture = viewer.viewport(viewer.grab())

        # The texture: painted red on disk.
        Image.new("RGB", (64, 64), (230, 20, 20)).save(tmp_path / "red.png")
        (tmp_path / "red.png").replace(texture)
        # "changed on disk" gives way to the reload's "Opened" (one topic) within a frame or
        # two when the reload is quick, so either says the change was seen
        state = viewer.wait(lambda s: any("changed on disk" in m for m in s["messages"])
                            or triangles(s["messages"]) is not None)
        state = viewer.wait(lambda s: triangles(s["messages"]) is not None and not s["loading"])
        viewer.wait(lambda s: not s["messages"])
        red = viewer.viewport(viewer.grab()).astype(int)
        mesh_pixels = mesh_mask(red)
        reddish = (red[..., 0] > 2 * red[..., 1] + 20) & mesh_pixels  # every band, dark too
        assert reddish.sum() > 0.5 * mesh_pixels.sum()
        assert state["settings"]["camera"] == before["settings"]["camera"]
        assert state["settings"]["outline"] == before["settings"]["outline"]
        assert state["settings"]["shading"]["mode"] == "textured"

        # The mesh: re-exported with its front half gone (fewer triangles, same UVs).
        lines = SPOT.read_text().splitlines()
        vertices = [[float(v) for v in line.split()[1:4]] for line in lines
                    if line.startswith("v ")]
        kept = [line for line in lines if not line.startswith("f ")
                or vertices[int(line.split()[1].split("/")[0]) - 1][2] > 0.3]
        (tmp_path / "next.obj").write_text("\n".join(kept) + "\n")
        (tmp_path / "next.obj").replace(mesh)
        state = viewer.wait(lambda s: (triangles(s["messages"]) or 0) not in (0, 5856)
                            and not s["loading"], timeout=60)
        assert state["settings"]["camera"] == before["settings"]["camera"]
        assert state["settings"]["outline"] == before["settings"]["outline"]
        assert state["settings"]["lights"] == before["settings"]["lights"]
        viewer.wait(lambda s: not s["messages"])
        after = viewer.viewport(viewer.grab())
        assert np.mean(mesh_mask(after) != mesh_mask(picture)) > 0.02  # a different shape
    finally:
        viewer.close()
