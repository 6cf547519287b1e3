"""A new user's first minutes in the real window: opening a mesh after the default scene
shows its lit front three-quarter view; Home returns there; Numpad 1 looks at the front;
the model's up axis turns the mesh."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from test_window import (
    Viewer,
    display,  # noqa: F401 - a fixture
)

from celviewer.core.render.camera import FIRST_AZIMUTH, FIRST_ELEVATION

from paths import DATA, REPO

BUNNY = DATA / "golden" / "bunny.ply"
#: The default scene's base colour at the ramp's brightest band, and its background.
LIT = (242, 168, 107)
GREY = 178


def default_scene_session() -> dict[str, Any]:
    """The bundled default scene, with absolute paths, without MSAA (for llvmpipe)."""
    data = json.loads((REPO / "assets" / "default-scene.json").read_text())
    for key in ("format", "version"):
        data.pop(key)
    for key in ("path", "texture"):
        data["mesh"][key] = str(REPO / "assets" / data["mesh"][key])
    data["view"]["msaa"] = 0
    return data


@pytest.fixture
def viewer(display: str, tmp_path: Path):  # noqa: F811 - the fixture imported above
    started = Viewer(display, tmp_path, default_scene_session())
    yield started
    started.close()


def open_typed(viewer: Viewer, name: str) -> dict[str, Any]:
    viewer.move(60, 300)
    viewer.key("ctrl+o")  # no native dialog in the tests: the typed path field
    viewer.wait(lambda s: s["typing"])
    viewer.type_into_open_field(name)
    viewer.key("Return")
    return viewer.wait(lambda s: s["mesh"] == name and not s["loading"], timeout=60)


def lit_share(viewer: Viewer) -> float:
    """The share of the mesh's pixels in the ramp's brightest band."""
    viewer.move(60, 300)
    viewer.show_gizmos(False)  # gizmos off: only the mesh and the background
    viewer.wait(lambda s: not s["messages"])
    image = viewer.viewport(viewer.grab()).astype(int)
    viewer.show_gizmos(True)
    mesh = np.abs(image - GREY).max(axis=2) > 6
    lit = np.abs(image - np.array(LIT)).max(axis=2) <= 8
    assert mesh.mean() > 0.1, "the mesh should fill a good part of the viewport"
    return float(lit[mesh].mean())


def test_opening_bunny_after_the_default_scene_shows_its_lit_front(viewer):
    shutil.copy(BUNNY, viewer.folder / "bunny.ply")
    state = open_typed(viewer, "bunny.ply")
    camera = state["settings"]["camera"]
    assert (camera["azimuth"], camera["elevation"]) == (FIRST_AZIMUTH, FIRST_ELEVATION)
    # framed by its projected bounds: 80-97 % of the viewport's limiting dimension
    viewer.move(60, 300)
    viewer.key("g")  # gizmos off: only the mesh and the background
    viewer.wait(lambda s: not s["messages"], timeout=15)
    image = viewer.viewport(viewer.grab()).astype(int)
    viewer.key("g")
    rows, columns = np.nonzero(np.abs(image - GREY).max(axis=2) > 6)
    fill = max((rows.max() - rows.min() + 1) / image.shape[0],
               (columns.max() - columns.min() + 1) / image.shape[1])
    assert 0.80 <= fill <= 0.97, fill
    (light,) = state["settings"]["lights"]
    toward_eye = np.array([math.cos(math.radians(FIRST_ELEVATION))
                           * math.sin(math.radians(FIRST_AZIMUTH)),
                           math.sin(math.radians(FIRST_ELEVATION)),
                           math.cos(math.radians(FIRST_ELEVATION))
                           * math.cos(math.radians(FIRST_AZIMUTH))])
    assert np.dot(light["vector"], toward_eye) > 0.7  # lit from the camera's side
    # The look stays: the default scene's ramp and outline.
    assert state["settings"]["outline"]["width"] == 3.0
    first = lit_share(viewer)
    assert first > 0.4, f"only {first:.0%} of the bunny is in the lit band"

    # Orbit away; Home comes back to the same view.
    viewer.drag((200, 300), (380, 260))
    moved = viewer.wait(lambda s: s["settings"]["camera"]["azimuth"] != FIRST_AZIMUTH)
    assert moved["dragging"] is None
    viewer.key("Home")
    state = viewer.wait(lambda s: s["settings"]["camera"]["azimuth"] == FIRST_AZIMUTH)
    assert state["settings"]["camera"]["elevation"] == FIRST_ELEVATION
    viewer.key("KP_1")
    state = viewer.wait(lambda s: s["settings"]["camera"]["azimuth"] == 0.0)
    assert state["settings"]["camera"]["elevation"] == 0.0


def test_the_up_axis_turns_the_model_and_keeps_the_camera(viewer, tmp_path):
    """A box long along Z lies on its side as read; with the up axis +z it stands."""
    box = viewer.folder / "box.obj"
    corners = [(x * 0.1, y * 0.1, z * 0.5) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    quads = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    box.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in corners)
                   + "".join(f"f {a} {b} {c}\nf {a} {c} {d}\n" for a, b, c, d in quads))
    open_typed(viewer, "box.obj")
    viewer.wait(lambda s: s["mesh"] == "box.obj" and not s["loading"])  # not the scene before
    viewer.key("KP_1")
    viewer.wait(lambda s: s["settings"]["camera"]["azimuth"] == 0.0)

    def extent() -> tuple[int, int]:
        viewer.move(60, 300)
        viewer.show_gizmos(False)
        viewer.wait(lambda s: not s["messages"])
        image = viewer.viewport(viewer.grab()).astype(int)
        viewer.show_gizmos(True)
        rows, columns = np.nonzero(np.abs(image - GREY).max(axis=2) > 6)
        return int(rows.max() - rows.min()), int(columns.max() - columns.min())

    lying = extent()
    assert abs(lying[0] - lying[1]) < 0.2 * lying[0]  # seen end-on: a square
    camera = viewer.state()["settings"]["camera"]
    # The View panel's combo writes mesh.up; a session does the same: load one that says +z.
    session = json.loads((viewer.folder / "session.json").read_text())
    session["mesh"] = {"path": str(box), "up": "+z"}
    session["camera"] = camera
    (viewer.folder / "up.json").write_text(json.dumps(session))
    open_typed_session = viewer.folder / "up.json"
    viewer.move(60, 300)
    viewer.key("ctrl+o")
    viewer.wait(lambda s: s["typing"])
    text = viewer.state()["open_field"]  # still box.obj: erase it a key at a time
    while text:
        viewer.xdotool("key", "BackSpace")
        text = text[:-1]
        viewer.wait(lambda s, t=text: s["open_field"] == t)
    viewer.type_into_open_field(open_typed_session.name)
    viewer.key("Return")
    # the same mesh: the session sets mesh.up, and the next frame asks for the turned mesh
    viewer.wait(lambda s: s["shown_up"] == "+z" and not s["loading"])
    viewer.settle(3)
    height, width = extent()
    assert height > 3.5 * width, (height, width)
    assert viewer.state()["settings"]["camera"] == camera  # the camera did not move


def test_a_textured_asset_named_on_the_command_line_opens_textured_framed_and_lit(
        display: str, tmp_path: Path):  # noqa: F811 - the fixture imported above
    """celviewer FlightHelmet.gltf --view 150,10: its textures (textured cel mode), framed by
    its bounds, the key light from the back view asked for (the window did what the CLI
    did before: cel mode, and the light left at the default camera)."""
    helmet = DATA / "gltf" / "flighthelmet" / "FlightHelmet.gltf"
    viewer = Viewer(display, tmp_path, None, (str(helmet), "--view", "150,10"))
    try:
        state = viewer.wait(lambda s: s["mesh"] == "FlightHelmet.gltf" and not s["loading"],
                            timeout=90)
        settings = state["settings"]
        assert settings["shading"]["mode"] == "textured"
        camera = settings["camera"]
        assert (camera["azimuth"], camera["elevation"]) == (150.0, 10.0)
        (light,) = settings["lights"]
        toward_eye = np.array([math.cos(math.radians(10.0)) * math.sin(math.radians(150.0)),
                               math.sin(math.radians(10.0)),
                               math.cos(math.radians(10.0)) * math.cos(math.radians(150.0))])
        assert np.dot(light["vector"], toward_eye) > 0.7
        viewer.move(60, 300)
        viewer.key("g")
        viewer.wait(lambda s: not s["messages"], timeout=15)
        image = viewer.viewport(viewer.grab()).astype(int)
        rows, columns = np.nonzero(np.abs(image - GREY).max(axis=2) > 6)
        fill = max((rows.max() - rows.min() + 1) / image.shape[0],
                   (columns.max() - columns.min() + 1) / image.shape[1])
        assert 0.80 <= fill <= 0.97, fill
    finally:
        viewer.close()
