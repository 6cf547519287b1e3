"""Input at human speed and faster in the real window whose frames are slow on purpose
(``CELVIEWER_TEST_FRAME_MS``: 200 ms more per frame, as llvmpipe takes with a large mesh):
nothing the user sent is lost (``celviewer.app.gui.input_queue``)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from test_window import (
    BACKGROUND,
    SPOT,
    Viewer,
    display,  # noqa: F401 - a fixture
)
from test_window_bugs import centre

pytestmark = [pytest.mark.window, pytest.mark.gl]

SLOW_FRAME_MS = 200


@pytest.fixture
def slow_viewer(display: str, tmp_path: Path) -> Iterator[Viewer]:  # noqa: F811
    session = {"mesh": {"path": str(SPOT)},
               "view": {"msaa": 0, "background": [*BACKGROUND, 1.0]},
               "camera": {"azimuth": 180.0}}
    viewer = Viewer(display, tmp_path, session,
                    env={"CELVIEWER_TEST_FRAME_MS": str(SLOW_FRAME_MS)})
    yield viewer
    viewer.close()


#: Frames the window may take, once the input is sent, to show all of it: the one being
#: drawn when the last event arrives and the next (its input drained before it draws).
FRAMES_TO_CATCH_UP = 4


def _frame_ms(viewer: Viewer) -> float:
    return float(viewer.state()["frame_ms"])


def _frames_until(viewer: Viewer, condition, started: int) -> int:
    """Frames drawn from ``started`` until ``condition`` held (a frame count, not a time:
    the machine's load only makes frames slower)."""
    return int(viewer.wait(condition, timeout=30)["frame"]) - started


def test_a_double_click_on_the_ramp_strip_adds_a_stop_when_frames_are_slow(slow_viewer):
    """Two clicks 80 ms apart (and 30 ms apart) on the band strip: one stop more each time
    (it failed 3 times of 3 at 100-200 ms frames: ImGui saw the second press 2 frames on,
    past its 0.3 s double-click time)."""
    viewer = slow_viewer
    state = viewer.state()
    assert _frame_ms(viewer) >= SLOW_FRAME_MS
    stops = len(state["settings"]["ramp"]["stops"])
    x0, y0, x1, y1 = state["ramp_stops"]
    for number, (at, delay) in enumerate(((0.45, 80), (0.8, 30)), start=1):
        viewer.move(x0 + at * (x1 - x0), y0 + 0.3 * (y1 - y0))
        viewer.settle()
        viewer.xdotool("click", "--repeat", 2, "--delay", delay, 1)
        state = viewer.wait(lambda s, n=stops + number: len(s["settings"]["ramp"]["stops"]) >= n,
                            timeout=10)
        assert len(state["settings"]["ramp"]["stops"]) == stops + number


def test_a_click_sent_within_one_slow_frame_opens_the_tab(slow_viewer):
    """Press and release with no time between them (xdotool click), several tabs in a row
    without waiting for a frame between: the last one clicked is shown."""
    viewer = slow_viewer
    tabs = viewer.state()["tabs"]
    for tab in ("Lights", "Output", "Scene"):
        viewer.move(*centre(tabs[tab]))
        viewer.xdotool("click", 1)
    sent = viewer.state()["frame"]
    assert _frames_until(viewer, lambda s: s["shown_tab"] == "Scene", sent) \
        <= FRAMES_TO_CATCH_UP


def test_text_typed_faster_than_frames_is_all_in_the_field_at_once(slow_viewer):
    """At 80 ms and 20 ms per key into the typed path field (Ctrl+O): the field holds the
    whole text a frame or two after the last key (ImGui took one key a frame, and the
    rest waited for the next input or the text cursor's blink)."""
    viewer = slow_viewer
    viewer.move(60, 300)
    viewer.key("ctrl+o")
    viewer.wait(lambda s: s["typing"])
    text = ""
    for word, delay in (("helmet.gltf", 80), ("_fox.glb", 20)):
        viewer.xdotool("type", "--delay", delay, word)
        text += word
        sent = viewer.state()["frame"]
        assert _frames_until(viewer, lambda s, t=text: s["open_field"] == t, sent) \
            <= FRAMES_TO_CATCH_UP
