"""Alt+click on the model in the real window finds the material under the pointer: the
Materials section (Scene tab) shows it with its look open."""

from __future__ import annotations

import numpy as np
import pytest
from test_window import (
    BACKGROUND,
    Viewer,
    display,  # noqa: F401 - a fixture
)

from celviewer.app.viewport.input import ViewportView
from celviewer.core.geometry.picking import first_face
from celviewer.core.io import load_mesh
from celviewer.options import CameraSettings

from paths import REPO

pytestmark = [pytest.mark.window, pytest.mark.gl]

ROBOT = REPO / "assets" / "robot.glb"


def _pixel_showing(mesh, view: ViewportView, first: int, count: int) -> np.ndarray:
    """A viewport pixel where one of faces ``first`` to ``first + count`` is on top."""
    centres = mesh.positions[mesh.faces[first:first + count]].mean(axis=1)
    pixels, in_front = view.project(centres)
    def shows(x: float, y: float) -> bool:
        face = first_face(mesh.positions, mesh.faces, *view.ray((x, y)))
        return face is not None and first <= face < first + count

    for pixel in np.round(pixels[in_front]):  # a whole pixel, all around it the material
        if all(shows(pixel[0] + dx, pixel[1] + dy) for dx in (-2, 0, 2) for dy in (-2, 0, 2)):
            return pixel
    raise AssertionError("the material is hidden from the first view")


def test_alt_click_on_each_material_shows_it_in_the_materials_section(display, tmp_path):  # noqa: F811
    session = {"mesh": {"path": str(ROBOT)},
               "view": {"msaa": 0, "background": [*BACKGROUND, 1.0]}}
    viewer = Viewer(display, tmp_path, session)
    try:
        state = viewer.state()
        x, y, width, height = state["viewport"]
        camera = state["settings"]["camera"]
        view = ViewportView.of(CameraSettings(**{**camera, "target": tuple(camera["target"])}),
                               (int(width), int(height)))
        robot = load_mesh(ROBOT)
        for material, first, count in robot.source.spans():
            pixel = _pixel_showing(robot, view, first, count)
            viewer.move(x + pixel[0], y + pixel[1])
            viewer.settle(2)
            viewer.xdotool("keydown", "alt")
            viewer.xdotool("click", 1)
            viewer.xdotool("keyup", "alt")
            state = viewer.wait(lambda s, m=material.name: s["picked_material"] == m)
            assert state["shown_tab"] == "Scene"
            assert state["dragging"] is None
            assert state["settings"]["camera"] == camera  # no orbit
    finally:
        viewer.close()
