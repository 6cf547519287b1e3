"""The ramp editor's band strip in the real window: drag a stop, delete one, and the
picture and the preset label follow."""

from __future__ import annotations

import pytest
from test_window import (
    display,  # noqa: F401 - a fixture
    grey_mask,
    start_viewer,  # noqa: F401 - a fixture
)

pytestmark = [pytest.mark.window, pytest.mark.gl]


def test_dragging_a_stop_moves_the_band_edge_in_the_picture(start_viewer):  # noqa: F811
    # The light comes from the camera: N.L is highest in the middle of what we see.
    viewer = start_viewer(lights=[{"kind": "directional", "vector": [0.0, 0.0, -1.0]}])
    state = viewer.state()
    assert [stop[0] for stop in state["settings"]["ramp"]["stops"]] == [0.0, 0.25, 0.625]
    viewer.move(60, 300)
    viewer.show_gizmos(False)
    before = grey_mask(viewer.viewport(viewer.grab()), 250, 255).sum()

    x0, y0, x1, y1 = state["ramp_stops"]
    marker_y = y0 + 0.85 * (y1 - y0)  # the markers sit under the bands
    viewer.drag((x0 + 0.625 * (x1 - x0), marker_y), (x0 + 0.875 * (x1 - x0), marker_y), steps=6)
    state = viewer.wait(lambda s: s["settings"]["ramp"]["stops"][2][0] > 0.8)
    ramp = state["settings"]["ramp"]
    assert ramp["stops"][2][0] == pytest.approx(0.875, abs=0.02)
    assert [t[0] for t in ramp["texels"][10:]] == [0.5] * 4 + [1.0] * 2
    assert ramp["source"] == "article (modified)"

    viewer.move(60, 300)
    viewer.settle(3)
    after = grey_mask(viewer.viewport(viewer.grab()), 250, 255).sum()
    assert 0 < after < before * 0.75  # the brightest band shrank to N.L >= 0.875

    # The dragged stop stays selected and the strip has focus: Delete removes it.
    viewer.move(x0 + 0.3 * (x1 - x0), y0 + 0.3 * (y1 - y0))
    viewer.key("Delete")
    state = viewer.wait(lambda s: len(s["settings"]["ramp"]["stops"]) == 2)
    assert max(t[0] for t in state["settings"]["ramp"]["texels"]) == 0.5
