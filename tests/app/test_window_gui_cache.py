"""The GUI beside the viewport is kept between frames (``app/gui/gui_cache.py``) and drawn
again when its content changes, in the real window under Xvfb driven by real input: the kept
panel is the panel drawn every frame, pixel for pixel; a hover, a slider drag and a tab
switch redraw it; an orbit in the viewport does not."""

from __future__ import annotations

import numpy as np
import pytest
from test_window import (
    BACKGROUND,
    SPOT,
    Viewer,
    display,  # noqa: F401 - a fixture
)

pytestmark = pytest.mark.window

SESSION = {"mesh": {"path": str(SPOT)}, "view": {"msaa": 0, "background": [*BACKGROUND, 1.0]},
           "camera": {"azimuth": 180.0}}


def _panel(viewer: Viewer, image: np.ndarray) -> np.ndarray:
    """The window's pixels right of the viewport (the side panel)."""
    x, y, width, _ = (int(v) for v in viewer.state()["viewport"])
    return image[y:, x + width:]


def _drawn(viewer: Viewer, region: str = "beside") -> int:
    return int(viewer.state()["gui_regions_drawn"][region])


def test_the_kept_panel_is_the_panel_drawn_every_frame(display, tmp_path):  # noqa: F811
    panels = []
    for run, cache in enumerate(("1", "0")):
        folder = tmp_path / f"cache{run}"
        folder.mkdir()
        viewer = Viewer(display, folder, SESSION, env={"CELVIEWER_GUI_CACHE": cache})
        try:
            viewer.move(60, 300)
            viewer.settle()
            state = viewer.wait(lambda s: s["idle"])
            assert (state["gui_regions_drawn"] is None) == (cache == "0")
            panels.append(_panel(viewer, viewer.grab()))
        finally:
            viewer.close()
    kept, drawn = panels
    assert kept.shape == drawn.shape and kept.size > 100_000
    # llvmpipe blends into the window's own format with another rounding than into a
    # renderbuffer: a few anti-aliased edge pixels (20 of 208k here) come out a level apart
    apart = np.abs(kept.astype(int) - drawn.astype(int)).max(axis=2)
    assert apart.max() <= 1 and (apart > 0).sum() < 100, \
        f"{int((apart > 0).sum())} panel pixels differ from the drawn panel, by up to {apart.max()}"


def test_the_kept_panel_reacts_to_hover_drags_and_tabs_and_not_to_an_orbit(display, tmp_path):  # noqa: F811
    viewer = Viewer(display, tmp_path, SESSION)
    try:
        viewer.move_drawn(60, 300)
        viewer.wait(lambda s: s["idle"])
        before = viewer.grab()

        # An orbit in the viewport changes the scene, not the panel: the panel is not redrawn.
        drawn = _drawn(viewer)
        viewer.drag((120, 300), (220, 320), steps=8)
        orbited = viewer.wait(lambda s: s["dragging"] is None and s["idle"])
        assert orbited["settings"]["camera"]["azimuth"] != pytest.approx(180.0)
        assert _drawn(viewer) == drawn, "an orbit redrew the panel"
        assert np.array_equal(_panel(viewer, viewer.grab()), _panel(viewer, before))

        # Hovering a tab lights it up.
        tab = viewer.state()["tabs"]["Lights"]  # x, y, width, height
        x0, y0, x1, y1 = (int(v) for v in (tab[0], tab[1], tab[0] + tab[2], tab[1] + tab[3]))
        tab_centre = ((x0 + x1) / 2, (y0 + y1) / 2)
        viewer.move_drawn(*tab_centre)
        viewer.wait(lambda s: s["idle"])
        hovered = viewer.grab()
        assert (hovered[y0:y1, x0:x1] != before[y0:y1, x0:x1]).any(), \
            "hovering the tab did not redraw it"

        # A drag over the ramp's bars changes the ramp and the bars drawn in the panel.
        bars = viewer.state()["ramp_bars"]
        bx0, by0, bx1, by1 = bars
        column = (bx1 - bx0) / 16
        y = by0 + (1.0 - 0.3) * (by1 - by0)
        viewer.drag((bx0 + 12.5 * column, y), (bx0 + 15.5 * column, y), steps=4)
        state = viewer.wait(lambda s: s["settings"]["ramp"]["texels"][15][0] < 0.9)
        viewer.move_drawn(60, 300)
        viewer.wait(lambda s: s["idle"])
        after = viewer.grab()
        x0, y0, x1, y1 = (int(v) for v in bars)
        changed = (after[y0:y1, x0:x1] != before[y0:y1, x0:x1]).any(axis=2)
        assert changed[:, int(13 * column):].sum() > 200, "the bars drawn did not follow the drag"
        assert state["gui_regions_drawn"]["beside"] > drawn

        # Another tab shows other widgets: the panel is drawn again, all of it.
        viewer.move_drawn(*tab_centre)
        viewer.xdotool("mousedown", 1)
        viewer.settle(2)
        viewer.xdotool("mouseup", 1)
        viewer.wait(lambda s: s["shown_tab"] == "Lights")
        viewer.move_drawn(60, 300)
        viewer.wait(lambda s: s["idle"])
        lights = viewer.grab()
        x0, y0, x1, y1 = (int(v) for v in bars)
        assert (lights[y0:y1, x0:x1] != after[y0:y1, x0:x1]).any(axis=2).mean() > 0.2
    finally:
        viewer.close()
