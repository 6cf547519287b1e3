"""The side panel's tabs, drawn headless with the window's font and style at its default
size: five tabs hold every section, each label is drawn whole, each tab fits the window
without scrolling, and the keys and menus that open a section show its tab."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from imgui_bundle import imgui
from test_app_actions import FakeCommands, make_state

from celviewer.app.actions import ACTIONS, Actions
from celviewer.app.documents import files
from celviewer.app.panels import layout as panels
from celviewer.app.state import UiState
from celviewer.core.io import load_mesh
from celviewer.look import LOOK_PRESETS

from paths import DATA, REPO

TABS = ["Ramp", "Shading", "Lights", "Scene", "Output"]
#: The default scene's mesh: what a new user sees in the panel first.
DEFAULT_MESH = REPO / "assets" / "spot.obj"
#: Two materials: the Materials section at more than its smallest.
ROBOT = REPO / "assets" / "robot.glb"
#: Six materials: the Scene tab scrolls.
HELMET = DATA / "gltf" / "flighthelmet" / "FlightHelmet.gltf"


def _state(tmp_path: Path, mesh: Path | None = None) -> tuple[UiState, Actions]:
    state = make_state(tmp_path)
    state.settings.lights = state.settings.lights[:1]  # the default scene's one key light
    if mesh is not None:
        state.mesh = load_mesh(mesh)
    return state, Actions(state, FakeCommands())


def _draw(window_frames, state: UiState, actions: Actions, frames: int = 3) -> None:
    for _ in range(frames):
        window_frames(lambda: panels.draw_panels(state, actions))


def test_five_tabs_hold_every_section_once() -> None:
    tabs = panels.panel_tabs()
    assert [tab for tab, _ in tabs] == TABS
    placed = [name for _, rows in tabs for name, _, _ in rows]
    assert sorted(placed) == sorted(name for name, _, _ in panels._SECTIONS)
    assert len(placed) == len(set(placed))


@pytest.mark.parametrize("width", [panels.PANEL_DEFAULT_WIDTH, panels.PANEL_MIN_WIDTH])
def test_every_tab_label_is_drawn_whole(window_frames, tmp_path, width) -> None:
    """At the default panel width and at the narrowest the panel can be dragged to."""
    state, actions = _state(tmp_path)
    state.panel_width = width
    _draw(window_frames, state, actions)
    drawn = list(state.tab_rects)  # every tab the panel has, however many
    needed: dict[str, float] = {}

    def measure() -> None:
        padding = imgui.get_style().frame_padding.x
        needed.update({tab: imgui.calc_text_size(tab).x + 2 * padding for tab in drawn})
        needed["right"] = imgui.get_io().display_size.x

    window_frames(measure)
    short = {tab: (round(state.tab_rects[tab][2], 1), round(needed[tab], 1)) for tab in drawn
             if state.tab_rects[tab][2] < needed[tab]}
    assert short == {}, "tab (drawn width, label width) cut short"
    assert all(x + w <= needed["right"] for x, _, w, _ in state.tab_rects.values())


def _room_left(window_frames, state: UiState, actions: Actions,
               past_edge: dict[str, float] | None = None) -> dict[str, float]:
    """The pixels left below each tab's content in the panel (negative: it scrolls); in
    ``past_edge``, how far its widest row runs past the panel's right edge (positive: cut)."""
    room: dict[str, float] = {}
    past_edge = {} if past_edge is None else past_edge

    def draw() -> None:
        panels.draw_panels(state, actions)
        # the panel's window again, appended to: the cursor stands below its content
        imgui.begin("celviewer##panel")
        style = imgui.get_style()
        bottom = imgui.get_cursor_pos_y() - style.item_spacing.y
        room[state.shown_tab] = imgui.get_window_height() - bottom - style.window_padding.y
        assert (imgui.get_scroll_max_y() > 0) == (room[state.shown_tab] < 0)
        content = imgui.internal.get_current_window().content_size.x
        past_edge[state.shown_tab] = style.window_padding.x + content - imgui.get_window_width()
        imgui.end()

    for tab, rows in panels.panel_tabs():
        state.open_section = rows[0][0]
        for _ in range(4):  # selected, laid out, drawn at its full height, measured
            window_frames(draw)
        assert state.shown_tab == tab
    return room


@pytest.mark.parametrize("mesh", [None, DEFAULT_MESH, ROBOT], ids=["no mesh", "spot", "robot"])
def test_each_tab_fits_the_default_window(window_frames, tmp_path, mesh) -> None:
    """Down (no scrolling) and across (no row cut at the panel's edge), with the default
    scene's MSAA, which shows the window's anti-aliasing choices."""
    state, actions = _state(tmp_path, mesh)
    state.settings.view.msaa = 4
    past_edge: dict[str, float] = {}
    room = _room_left(window_frames, state, actions, past_edge)
    assert list(room) == TABS
    assert {tab: px for tab, px in room.items() if px < 0} == {}
    assert {tab: px for tab, px in past_edge.items() if px > 0} == {}


@pytest.mark.parametrize("look", list(LOOK_PRESETS))
def test_the_shading_tab_fits_with_every_look_preset(window_frames, tmp_path, look) -> None:
    """A preset may switch the highlight and the rim on: their rows still fit."""
    state, actions = _state(tmp_path, DEFAULT_MESH)
    files.apply_look_preset(state, look)
    room = _room_left(window_frames, state, actions)
    assert room["Shading"] >= 0


def test_every_section_opens_its_tab(window_frames, tmp_path, monkeypatch) -> None:
    """What the menus and keys ask for (``open_section``) shows the tab that holds it, and the
    section is drawn there."""
    drawn: list[str] = []
    rows = tuple((name, _recording(name, draw, drawn), first)
                 for name, draw, first in panels._SECTIONS)
    monkeypatch.setattr(panels, "_SECTIONS", rows)
    state, actions = _state(tmp_path)
    _draw(window_frames, state, actions)
    assert state.shown_tab == "Ramp"  # what a new user sees first
    for tab, sections in panels.panel_tabs():
        for name, _, _ in sections:
            state.open_section = name
            drawn.clear()
            _draw(window_frames, state, actions, frames=2)
            assert state.shown_tab == tab and name in drawn, name
            assert state.open_section is None


def _recording(name: str, draw, drawn: list[str]):
    def recorded(state: UiState, actions: Actions) -> None:
        drawn.append(name)
        draw(state, actions)
    return recorded


@pytest.mark.parametrize(("action", "field", "tab"), [
    ("open_mesh", "open", "Scene"), ("save_session", "session", "Output"),
    ("load_look", "look", "Shading"), ("save_look", "look", "Shading")])
def test_keys_and_menus_without_a_dialog_reach_their_field(window_frames, tmp_path, action,
                                                           field, tab) -> None:
    """Ctrl+O, Ctrl+S and File > Load look / Save look, where no system dialog exists, show
    the tab with the typed path field and put the cursor in it."""
    state, actions = _state(tmp_path)
    state.show_panel = False
    _draw(window_frames, state, actions)
    actions.run(action)
    _draw(window_frames, state, actions)
    assert state.show_panel and state.shown_tab == tab
    assert not getattr(state.fields, field).focus_requested  # drawn, and given the focus


def test_the_help_names_only_tabs_and_sections_that_exist() -> None:
    """The F1 overlay (the action table's help) sends people to real places."""
    tabs = {tab for tab, _ in panels.panel_tabs()}
    sections = {name for name, _, _ in panels._SECTIONS}
    named = [(action.name, place, kind) for action in ACTIONS
             for place, kind in re.findall(r"\b([A-Z]\w*) (tab|section)\b", action.help)]
    assert ("turntable", "Output", "tab") in named
    for name, place, kind in named:
        assert place in (tabs if kind == "tab" else sections), (name, place)


def test_the_headless_frames_are_the_window_default_size(window_frames) -> None:
    """tests/app/conftest.py cannot import the launcher (pyglet needs a display to import)."""
    launch = (REPO / "celviewer" / "app" / "launch.py").read_text(encoding="utf-8")
    found = re.search(r"^DEFAULT_WINDOW_SIZE = \((\d+), (\d+)\)$", launch, re.MULTILINE)
    assert found is not None
    size: list[float] = []
    window_frames(lambda: size.extend(imgui.get_io().display_size))
    assert size == [float(v) for v in found.groups()]


def test_no_row_of_any_section_runs_past_the_panel(window_frames, tmp_path) -> None:
    """Every section opened in turn at the default window and panel sizes, with Flight
    Helmet's six materials (the Scene tab scrolls: the scrollbar takes room) and the rows an
    option shows only when on: no row runs under the scrollbar or past the edge (the
    label "moving frame goal" did, by 10 px; the materials' texture files' names did)."""
    state, actions = _state(tmp_path, HELMET)
    state.settings.view.msaa = 4
    state.settings.view.adaptive = True
    past_edge: dict[str, float] = {}

    def draw(name: str) -> None:
        panels.draw_panels(state, actions)
        imgui.begin("celviewer##panel")
        window = imgui.internal.get_current_window()
        right = window.pos.x + imgui.get_style().window_padding.x + window.content_size.x
        past_edge[name] = right - window.inner_clip_rect.max.x
        imgui.end()

    for _, sections in panels.panel_tabs():
        for name, _, _ in sections:
            state.open_section = name
            for _ in range(4):
                window_frames(lambda n=name: draw(n))
    assert {name: round(px, 1) for name, px in past_edge.items() if px > 0} == {}
