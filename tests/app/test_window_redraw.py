"""Draw only on change, and cheaper frames while the view moves (issue 16), in the real
window under Xvfb driven by real input: the probe's frame counter stands still while
nothing happens, input makes it advance; a drag draws the simplified copy without MSAA
and the release draws the full mesh again; a screenshot taken is always the full mesh."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
from test_window import (
    Viewer,
    display,  # noqa: F401 - a fixture
)

from celviewer.app.documents.autosave import AUTOSAVE_SECONDS

from paths import REPO

BUNNY = REPO / "tests" / "data" / "golden" / "bunny.ply"

pytestmark = pytest.mark.window


@pytest.fixture
def bunny_viewer(display: str, tmp_path: Path,  # noqa: F811 - the fixture
                 monkeypatch: pytest.MonkeyPatch):
    # The bunny (69k triangles) stands for a huge mesh: a lower budget gives it a
    # simplified copy without a slow multi-million-triangle load in a test.
    monkeypatch.setenv("CELVIEWER_TRIANGLE_BUDGET", "20000")
    viewer = Viewer(display, tmp_path, {"mesh": {"path": str(BUNNY)},
                                        "view": {"msaa": 4}})
    yield viewer
    viewer.close()


def test_an_idle_window_stops_drawing_and_input_wakes_it(bunny_viewer):
    viewer = bunny_viewer
    moved = time.time()  # (before the move: the window sees it later)
    viewer.move(200, 300)
    viewer.settle()
    # What was due has been drawn: the load's message expired, and the autosave's frame
    # (AUTOSAVE_SECONDS after the last input) came and went. That frame is waited for, not
    # slept for (on a busy machine it can come late): the probe writes its state file each
    # frame, so a state written AUTOSAVE_SECONDS after the move is from that frame or later.
    viewer.wait(lambda s: not s["messages"])
    viewer.wait(lambda s: os.stat(viewer.state_path).st_mtime >= moved + AUTOSAVE_SECONDS,
                timeout=AUTOSAVE_SECONDS + 60)
    # The loop says when it waits with no frame due (only an event brings one): waited for,
    # with a deadline; a window that keeps asking itself for frames never says so.
    idle = viewer.wait(lambda s: s["idle"])["frame"]
    assert viewer.state()["frame"] == idle, "the window kept drawing while nothing happened"
    viewer.move(220, 310)
    state = viewer.wait(lambda s: s["frame"] > idle)
    assert state["frame"] > idle


def test_a_drag_draws_the_reduced_mesh_and_the_release_the_full_one(bunny_viewer):
    viewer = bunny_viewer
    full = viewer.wait(lambda s: s["drawn_triangles"] is not None)["drawn_triangles"]
    assert full > 60_000
    viewer.move(250, 300)
    viewer.settle()
    # the simplified copy is made after the full mesh arrives
    viewer.wait(lambda s: s["reduced_triangles"] is not None, timeout=60)
    viewer.xdotool("mousedown", 1)
    seen = []
    for step in range(1, 8):
        seen.append(viewer.move_drawn(250 + 15 * step, 300))
    moving = viewer.wait(lambda s: s["dragging"] == "orbit" and s["reduced_frame"])
    assert moving["drawn_triangles"] < 25_000, moving["drawn_triangles"]
    assert "anti-aliasing" in moving["reduced_frame"] and "triangles" in moving["reduced_frame"]
    assert moving["settings"]["view"]["msaa"] == 4  # the setting itself is untouched
    viewer.xdotool("mouseup", 1)
    released = viewer.wait(lambda s: s["dragging"] is None)
    assert released["reduced_frame"] is None and released["drawn_triangles"] == full


def test_a_moving_frame_drawn_into_the_window_shows_the_scene_and_the_panel(bunny_viewer):
    """Moving frames are drawn straight into the window's framebuffer (viewport/scene.py),
    not into the kept picture and blitted: held still mid-drag, the window shows the
    simplified copy where the full frame after the release shows the mesh, and the panel
    over it as ever."""
    import numpy as np

    viewer = bunny_viewer
    viewer.wait(lambda s: s["drawn_triangles"] is not None)
    viewer.move(250, 300)
    viewer.settle()
    # the simplified copy is made after the full mesh arrives
    viewer.wait(lambda s: s["reduced_triangles"] is not None, timeout=60)
    viewer.xdotool("mousedown", 1)
    for step in range(1, 6):
        viewer.move_drawn(250 + 15 * step, 300)
    viewer.wait(lambda s: s["dragging"] == "orbit" and s["reduced_frame"]
                and s["drawn_triangles"] < 25_000)
    viewer.settle()
    moving = viewer.grab()
    viewer.xdotool("mouseup", 1)
    viewer.wait(lambda s: s["dragging"] is None and s["reduced_frame"] is None, timeout=5)
    viewer.settle()
    still = viewer.grab()
    x, y, width, height = (int(v) for v in viewer.state()["viewport"])
    scene_moving = moving[y:y + height, x:x + width].astype(int)
    scene_still = still[y:y + height, x:x + width].astype(int)
    background = scene_still[2, 2]
    mesh = np.abs(scene_still - background).max(axis=2) > 24
    assert mesh.mean() > 0.05  # the bunny is there
    drawn = np.abs(scene_moving - background).max(axis=2) > 24
    assert (drawn == mesh).mean() > 0.95, "the moving frame is not the scene"
    panel = (slice(None), slice(x + width, None))
    assert np.abs(moving[panel].astype(int) - still[panel].astype(int)).max(axis=2).mean() < 8


def test_the_view_option_turns_reduction_off(display, tmp_path,  # noqa: F811
                                             monkeypatch):
    monkeypatch.setenv("CELVIEWER_TRIANGLE_BUDGET", "20000")
    viewer = Viewer(display, tmp_path, {"mesh": {"path": str(BUNNY)},
                                        "view": {"msaa": 4, "adaptive": False}})
    try:
        full = viewer.wait(lambda s: s["drawn_triangles"] is not None)["drawn_triangles"]
        viewer.move(250, 300)
        viewer.settle()
        viewer.wait(lambda s: s["reduced_triangles"] is not None, timeout=60)
        viewer.xdotool("mousedown", 1)
        for step in range(1, 5):
            viewer.move_drawn(250 + 15 * step, 300)
        moving = viewer.wait(lambda s: s["dragging"] == "orbit")
        assert moving["reduced_frame"] is None and moving["drawn_triangles"] == full
        viewer.xdotool("mouseup", 1)
    finally:
        viewer.close()


def _drag_levels(viewer: Viewer) -> list[int]:
    """The triangles drawn over a drag's frames, once both simplified copies are in."""
    viewer.wait(lambda s: s["coarse_triangles"] is not None)
    viewer.move(250, 300)
    viewer.settle()
    viewer.xdotool("mousedown", 1)
    drawn = []
    for step in range(1, 10):
        before = viewer.state()["frame"]
        viewer.move(250 + 12 * step, 300)
        # a frame drawn since the move, however long a busy machine takes to draw it
        state = viewer.wait(lambda s, b=before: s["frame"] > b and s["dragging"] == "orbit",
                            timeout=60)
        if state["reduced_frame"]:
            drawn.append(state["drawn_triangles"])
    viewer.xdotool("mouseup", 1)
    viewer.wait(lambda s: s["dragging"] is None)
    return drawn


@pytest.mark.parametrize("goal_ms", [5.0, 1000.0])
def test_a_drag_slower_than_the_goal_steps_down_to_the_coarser_copy(
        display, tmp_path, monkeypatch, goal_ms):  # noqa: F811 - the fixture
    monkeypatch.setenv("CELVIEWER_TRIANGLE_BUDGET", "20000")
    viewer = Viewer(display, tmp_path, {"mesh": {"path": str(BUNNY)},
                                        "view": {"moving_frame_ms": goal_ms}})
    try:
        drawn = _drag_levels(viewer)
        state = viewer.state()
        fine, coarse = state["reduced_triangles"], state["coarse_triangles"]
        assert coarse <= 20_000 // 3 < fine <= 20_000
        assert len(drawn) >= 3, drawn
        if goal_ms < 10:  # no 20k-triangle frame takes 5 ms on llvmpipe: down after one
            assert drawn[-1] == coarse and set(drawn) <= {fine, coarse}, drawn
        else:
            assert set(drawn) == {fine}, drawn
    finally:
        viewer.close()
