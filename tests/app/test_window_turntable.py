"""The window's Turntable... under Xvfb: Shift+F12 renders the frames between UI frames
(the window keeps drawing), writes the animation into the screenshot folder, and the
window answers input meanwhile."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageSequence
from test_window import display, start_viewer  # noqa: F401 - fixtures

pytestmark = [pytest.mark.window, pytest.mark.gl]


def test_shift_f12_writes_a_turntable_while_the_window_draws(start_viewer):  # noqa: F811
    viewer = start_viewer(view={"msaa": 0})
    viewer.move(60, 300)
    started = viewer.state()["frame"]
    viewer.xdotool("key", "shift+F12")
    state = viewer.wait(lambda s: s["turntable"] is None and s["last_screenshot"] is not None
                        and s["last_screenshot"].endswith(".gif"), timeout=600)
    path = Path(state["last_screenshot"])
    assert path.parent == viewer.screenshots
    assert path.name == "spot-turntable-0001.gif"
    # one turntable frame per UI frame at most: the window drew all along
    assert state["frame"] - started >= 72
    assert any("Saved turntable" in m for m in state["messages"])
    gif = Image.open(path)
    width, height = (int(v) for v in state["viewport"][2:])
    assert gif.n_frames == 72 and gif.size == (width, height)
    frames = [np.asarray(f.convert("RGB")).copy() for f in ImageSequence.Iterator(gif)]
    assert np.any(frames[0] != frames[18])


def test_c_compares_the_current_look_with_the_saved_one(start_viewer):  # noqa: F811
    viewer = start_viewer(view={"msaa": 0})
    viewer.move(60, 300)
    viewer.key("c")
    state = viewer.wait(lambda s: s["compare"] == "split")
    viewer.settle(3)
    width = int(state["viewport"][2])
    picture = viewer.viewport(viewer.grab())
    divider = picture[:, width // 2 - 1:width // 2 + 1]
    # the split line runs down the viewport (a message toast may cover a little of it)
    assert (divider >= 250).all(axis=(1, 2)).mean() > 0.75
    viewer.key("c")
    viewer.wait(lambda s: s["compare"] == "off")
    viewer.settle(3)
    picture = viewer.viewport(viewer.grab())
    assert (picture[:, width // 2 - 1:width // 2 + 1] >= 250).all(axis=(1, 2)).mean() < 0.5
