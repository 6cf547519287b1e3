"""Four bugs of daily use, each driven through the real window: a sun handle on the ball's
back half, the wheel over the panel, Enter in the session field, and where F12 saves."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from test_window import (
    Viewer,
    display,  # noqa: F401 - a fixture
    start_viewer,  # noqa: F401 - a fixture
)
from test_window_first_impression import default_scene_session

from celviewer.app.viewport.input import ViewportView
from celviewer.options import CameraSettings


def click(viewer: Viewer, x: float, y: float) -> None:
    viewer.move(x, y)
    viewer.settle(2)
    viewer.xdotool("mousedown", 1)
    viewer.settle(2)
    viewer.xdotool("mouseup", 1)
    viewer.settle(2)


def centre(rect: list[float]) -> tuple[float, float]:
    x, y, width, height = rect
    return x + width / 2, y + height / 2


def test_a_sun_handle_on_the_back_half_follows_the_cursor(start_viewer):  # noqa: F811
    """The issue's case: orbit to azimuth -48, light (0.3, 0.7, -0.6), behind the object."""
    vector = (0.3, 0.7, -0.6)
    viewer = start_viewer(camera={"azimuth": -48.0},
                          lights=[{"kind": "directional", "vector": list(vector)}])
    state = viewer.state()
    (_, part, x, y), = state["light_handles"]
    assert part == "rotate"
    size = tuple(int(v) for v in state["viewport"][2:])
    view = ViewportView.of(CameraSettings(azimuth=-48.0), size)
    assert view.to_camera(np.array(vector))[2] < 0, "the light should be on the back half"
    # Toward the ball's centre, so the cursor stays on the ball.
    ball_x = state["viewport"][0] + size[0] / 2
    ball_y = state["viewport"][1] + size[1] / 2
    length = math.dist((x, y), (ball_x, ball_y))
    step = 60.0 / length
    target = (x + (ball_x - x) * step, y + (ball_y - y) * step)
    viewer.drag((x, y), target, steps=10)
    state = viewer.wait(lambda s: s["dragging"] is None)
    (_, _, new_x, new_y), = state["light_handles"]
    assert math.dist((new_x, new_y), target) < 4, \
        f"the handle went to {new_x:.0f},{new_y:.0f}; the cursor to {target[0]:.0f},{target[1]:.0f}"
    turned = np.array(state["settings"]["lights"][0]["vector"])
    assert view.to_camera(turned)[2] < 0  # still behind: the drag stayed on the back half


def test_a_wheel_notch_right_after_reaching_the_panel_does_not_zoom(start_viewer):  # noqa: F811
    viewer = start_viewer(lights=[{"kind": "directional", "vector": [0.3, 0.4, -0.8]}])
    viewer.move(60, 300)
    viewer.settle(3)
    distance = viewer.state()["settings"]["camera"]["distance"]
    x0, _, width, _ = viewer.state()["viewport"]
    panel_x = x0 + width + 100
    # One xdotool command: the motion and the notch arrive before the next frame.
    viewer.xdotool("mousemove", round(viewer.origin[0] + panel_x), round(viewer.origin[1] + 400),
                   "click", 5)
    viewer.settle(4)
    assert viewer.state()["settings"]["camera"]["distance"] == distance
    # Over the viewport the wheel still zooms.
    viewer.xdotool("mousemove", round(viewer.origin[0] + 60), round(viewer.origin[1] + 300),
                   "click", 5)
    state = viewer.wait(lambda s: s["settings"]["camera"]["distance"] != distance)
    assert state["settings"]["camera"]["distance"] > distance


def test_enter_in_the_session_field_loads_nothing_and_save_clears_the_error(start_viewer):  # noqa: F811
    viewer = start_viewer(lights=[{"kind": "directional", "vector": [0.3, 0.4, -0.8]}])
    click(viewer, *centre(viewer.state()["tabs"]["Output"]))
    state = viewer.wait(lambda s: "field" in s["path_fields"]["session"]["rects"])
    click(viewer, *centre(state["path_fields"]["session"]["rects"]["field"]))
    viewer.wait(lambda s: s["typing"])
    typed = ""
    for char in "look.json":
        viewer.xdotool("type", char)
        typed += char
        viewer.wait(lambda s, t=typed: s["path_fields"]["session"]["text"] == t)
    viewer.key("Return")
    viewer.settle(5)
    state = viewer.state()
    assert state["last_error"] is None, "Enter should not load (nor save) anything"
    assert not (viewer.folder / "look.json").exists()

    click(viewer, *centre(state["path_fields"]["session"]["rects"]["Load"]))
    state = viewer.wait(lambda s: s["last_error"] is not None)
    assert "no such session file" in state["last_error"]
    assert any("no such session file" in m for m in state["messages"])

    click(viewer, *centre(state["path_fields"]["session"]["rects"]["Save"]))
    state = viewer.wait(lambda s: any("Saved session" in m for m in s["messages"]))
    assert (viewer.folder / "look.json").is_file()
    assert not any("no such session file" in m for m in state["messages"]), state["messages"]


def test_f12_saves_outside_the_working_folder(display, tmp_path: Path):  # noqa: F811
    """Run from a checkout (its tracked screenshots/ folder), the default scene's F12
    goes to ~/Pictures/celviewer, and the checkout stays clean."""
    tracked = tmp_path / "screenshots"
    tracked.mkdir()
    viewer = Viewer(display, tmp_path, default_scene_session())
    try:
        viewer.move(60, 300)
        viewer.key("F12")
        state = viewer.wait(lambda s: s["last_screenshot"] is not None)
        shot = Path(state["last_screenshot"])
        assert shot.parent == viewer.screenshots and shot.is_file()
        assert list(tracked.iterdir()) == []
        assert not list(tmp_path.glob("*.png"))
    finally:
        viewer.close()
