"""The side panel's five tabs in the real window: each label drawn whole (as wide as the
headless tests measure it with the window's font), a click shows each tab, and a key that
needs a typed path shows the tab holding its field."""

from __future__ import annotations

from imgui_bundle import imgui
from test_window import (
    Viewer,
    display,  # noqa: F401 - a fixture
    start_viewer,  # noqa: F401 - a fixture
)
from test_window_bugs import centre, click

TABS = ["Ramp", "Shading", "Lights", "Scene", "Output"]


def _label_widths(window_frames) -> dict[str, float]:
    widths: dict[str, float] = {}

    def measure() -> None:
        padding = imgui.get_style().frame_padding.x
        widths.update({tab: imgui.calc_text_size(tab).x + 2 * padding for tab in TABS})

    window_frames(measure)
    return widths


def test_every_tab_shows_whole_and_opens(start_viewer, window_frames) -> None:  # noqa: F811
    viewer: Viewer = start_viewer()
    state = viewer.state()
    assert list(state["tabs"]) == TABS
    assert state["shown_tab"] == "Ramp"
    needed = _label_widths(window_frames)
    drawn = {tab: state["tabs"][tab][2] for tab in TABS}
    assert all(drawn[tab] >= needed[tab] for tab in TABS), (drawn, needed)
    for tab in [*TABS[1:], TABS[0]]:
        click(viewer, *centre(state["tabs"][tab]))
        viewer.wait(lambda s, t=tab: s["shown_tab"] == t)


def test_ctrl_o_shows_the_tab_with_the_open_field(start_viewer) -> None:  # noqa: F811
    """No system dialog here (the viewer's PATH is empty): Ctrl+O, from another tab, shows
    the Scene tab and puts the cursor in its typed path field. (Ctrl+S saves the session
    these viewers start from; tests/app/test_panel_tabs.py shows its field without one.)"""
    viewer: Viewer = start_viewer()
    assert not viewer.state()["native_dialogs"]
    click(viewer, *centre(viewer.state()["tabs"]["Output"]))
    viewer.wait(lambda s: s["shown_tab"] == "Output")
    viewer.move(60, 300)
    viewer.key("ctrl+o")
    viewer.wait(lambda s: s["shown_tab"] == "Scene" and s["typing"])
