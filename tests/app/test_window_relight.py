"""A light drag in the real window (Xvfb, real input) relights the surfaces it kept at its
start instead of drawing the mesh every frame (core/render/relight.py, kept_lines.py), and
the picture it ends on, once the button is released, is the forward picture: the one the
same light gives when it is set without a drag (undo, then redo)."""

from __future__ import annotations

import numpy as np
from test_window import (
    REPO,
    display,  # noqa: F401 - a fixture
    start_viewer,  # noqa: F401 - a fixture
)

HELMET = REPO / "tests" / "data" / "gltf" / "flighthelmet" / "FlightHelmet.gltf"
START = [0.4, 0.35, 0.7]


def test_a_light_drag_relights_kept_surfaces_and_ends_on_the_forward_picture(
        start_viewer):  # noqa: F811
    viewer = start_viewer(mesh={"path": str(HELMET)}, shading={"mode": "textured"},
                          camera={"azimuth": 0.0},
                          lights=[{"kind": "point", "vector": START, "radius": 4.0}])
    (_, part, x, y), = viewer.state()["light_handles"]
    assert part == "move"
    viewer.move(x, y)
    # nothing more to draw (the full build after the first picture is in)
    before = viewer.wait(lambda s: s["idle"])
    viewer.xdotool("mousedown", 1)
    viewer.settle(2)
    for step in range(1, 8):
        during = viewer.move_drawn(x - 9 * step, y + 4 * step)
        assert during["dragging"] == "move light"
    assert during["not_relit"] is None
    # a layer of lines and a set of kept surfaces per copy of the mesh the drag draws (the
    # motion steps down to the coarse copy at most once a drag: motion.py), and the frames
    # after each keep relit
    layers = during["kept_layers"] - before["kept_layers"]
    assert 1 <= layers <= 2
    assert during["relit_frames"] - before["relit_frames"] >= 7 - 2 * layers
    viewer.xdotool("mouseup", 1)
    end = viewer.wait(lambda s: s["dragging"] is None and s["reduced_frame"] is None)
    moved = end["settings"]["lights"][0]["vector"]
    assert not np.allclose(moved, START)
    viewer.settle(3)
    assert not end["messages"]
    drag_end = viewer.viewport(viewer.grab())

    viewer.key("ctrl+z")
    viewer.wait(lambda s: np.allclose(s["settings"]["lights"][0]["vector"], START))
    viewer.key("ctrl+shift+z")
    viewer.wait(lambda s: np.allclose(s["settings"]["lights"][0]["vector"], moved))
    viewer.wait(lambda s: not s["messages"])  # the undo's and redo's notes gone
    viewer.settle(3)
    forward = viewer.viewport(viewer.grab())
    assert viewer.state()["relit_frames"] == end["relit_frames"]  # still frames: forward
    differ = (drag_end != forward).any(axis=2)
    assert not differ.any(), f"{differ.sum()} pixels differ from the forward picture"
