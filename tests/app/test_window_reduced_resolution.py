"""An orbit's frames of the coarsest copy are drawn at half resolution and filtered up
(``app/viewport/reduced_resolution.py``); the still frame after the motion is the full
picture. In the real window under Xvfb, driven by real input, on real pixels."""

from __future__ import annotations

import numpy as np
import pytest
from test_window import (
    Viewer,
    display,  # noqa: F401 - a fixture
)

from paths import REPO

BUNNY = REPO / "tests" / "data" / "golden" / "bunny.ply"

pytestmark = pytest.mark.window


def _detail(image: np.ndarray) -> float:
    """How much the picture changes from one pixel to the next (a blurred one: less)."""
    grey = image.astype(float).mean(axis=2)
    return float(np.abs(np.diff(grey, axis=1)).sum() + np.abs(np.diff(grey, axis=0)).sum())


def test_an_orbit_draws_half_resolution_frames_and_the_still_after_it_is_whole(
        display, tmp_path, monkeypatch):  # noqa: F811 - the fixture
    # The bunny (69k triangles) above a 20k budget gets both simplified copies; a 5 ms goal
    # no frame meets on llvmpipe sends the drag to the coarsest.
    monkeypatch.setenv("CELVIEWER_TRIANGLE_BUDGET", "20000")
    viewer = Viewer(display, tmp_path, {"mesh": {"path": str(BUNNY)},
                                        "view": {"moving_frame_ms": 5.0}})
    try:
        viewer.wait(lambda s: s["coarse_triangles"] is not None, timeout=60)
        viewer.move(250, 300)
        viewer.xdotool("key", "g")  # no gizmos: the scene alone
        viewer.wait(lambda s: not s["show_gizmos"] and s["idle"])
        still = viewer.viewport(viewer.grab())
        camera = viewer.state()["settings"]["camera"]

        # Out and back to where it started: the last moving frame shows the first view, and
        # every frame of the motion is reduced, those the held pointer did not move in too.
        viewer.xdotool("mousedown", 1)
        for x in (262, 274, 286, 298, 286, 274, 262, 250):
            viewer.move_drawn(x, 300)
        state = viewer.wait(lambda s: s["settings"]["camera"]["azimuth"]
                            == pytest.approx(camera["azimuth"]))
        moving = viewer.viewport(viewer.grab())
        state = viewer.state()
        assert state["dragging"] == "orbit"
        assert "half resolution" in (state["reduced_frame"] or ""), state["reduced_frame"]
        assert state["drawn_triangles"] == state["coarse_triangles"]
        assert state["reduced_resolution_frames"] >= 3

        viewer.xdotool("mouseup", 1)
        released = viewer.wait(lambda s: s["dragging"] is None and s["idle"])
        assert released["reduced_frame"] is None
        assert released["reduced_resolution_frames"] == state["reduced_resolution_frames"]
        after = viewer.viewport(viewer.grab())

        # The moving frame is softer than the still one; the still frame after the motion is
        # the still picture of that view, pixel for pixel.
        assert _detail(moving) < 0.9 * _detail(still), (_detail(moving), _detail(still))
        apart = np.abs(after.astype(int) - still.astype(int)).max(axis=2)
        assert (apart > 0).mean() < 0.001, f"{int((apart > 0).sum())} pixels differ"
    finally:
        viewer.close()
