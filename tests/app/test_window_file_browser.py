"""Without a system file dialog (no zenity here), File > Open mesh... opens ImFileDialog's
browser inside the window; Ctrl+O still puts the cursor in the typed path field, and says
where the browser is."""

from __future__ import annotations

import numpy as np
from test_window import (
    display,  # noqa: F401 - a fixture
    near,
    start_viewer,  # noqa: F401 - a fixture
)
from test_window_bugs import click

from celviewer.app.gui.dialogs import browser_filter


def test_pfd_filters_become_imfiledialog_filters():
    assert browser_filter(["Meshes", "*.obj *.ply", "All files", "*"]) == \
        "Meshes (*.obj;*.ply){.obj,.ply},.*"
    assert browser_filter(None) == ""  # a folder


def test_the_file_menu_opens_a_browser_in_the_window(start_viewer):  # noqa: F811
    viewer = start_viewer(lights=[{"kind": "directional", "vector": [0.3, 0.4, -0.8]}])
    assert not viewer.state()["native_dialogs"]
    viewer.move(60, 300)
    viewer.key("ctrl+o")
    state = viewer.wait(lambda s: s["typing"])
    assert not state["file_dialog_open"]
    assert any("browse in the window" in m for m in state["messages"])
    viewer.key("Escape")
    viewer.move(60, 300)
    viewer.settle(3)
    before = viewer.grab()

    click(viewer, 18, 10)  # File
    click(viewer, 50, 32)  # Open mesh...
    viewer.wait(lambda s: s["file_dialog_open"])
    viewer.settle(3)
    after = viewer.grab()
    # The browser's window: ImGui's dark window background where the cow and the panel were.
    dark = near(after, (0.06, 0.06, 0.06), 14) & ~near(before, (0.06, 0.06, 0.06), 14)
    assert dark.mean() > 0.05, f"{dark.mean():.1%} of the window turned into the browser"
    assert np.abs(after.astype(int) - before.astype(int)).max(axis=2).mean() > 10
