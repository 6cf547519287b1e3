"""The Outline and Lines sections' stroke controls (taper, width curve, colour from the base
colour, the screen method's thresholds, the split angle), driven by real mouse events in
headless ImGui frames: each setting issue 26 declared has a widget, and the widget edits it.
The strokes sit in one folded row of the Lines section, so the Shading tab still fits; the
outline's taper and width curve are greyed, and say why, where its method has no strokes."""

from __future__ import annotations

import pytest
from imgui_bundle import imgui
from imgui_events import click
from test_app_actions import FakeCommands, make_state

from celviewer.app.actions import Actions
from celviewer.app.panels.lines import draw_lines_section, draw_outline_section
from celviewer.options import LINE_TYPES, to_dict

STROKE_KEYS = ("taper", "width_by", "color_from_base")


def _draw(state, section):
    actions = Actions(state, FakeCommands())

    def draw() -> None:
        imgui.set_next_window_pos(imgui.ImVec2(0, 0))
        imgui.set_next_window_size(imgui.ImVec2(420, 780))
        imgui.begin("panel")
        section(state, actions)
        imgui.end()
    return draw


def _open_strokes(run, draw, state) -> None:
    """Open the Lines section's folded strokes row."""
    assert "lines.split_angle" not in state.line_rects  # folded away until opened
    click(run, draw, state.line_rects["strokes"], 0.1)
    for _ in range(2):
        run(draw)


def test_the_outline_section_shows_the_screen_methods_thresholds(window_frames, tmp_path):
    state = make_state(tmp_path)
    before = to_dict(state.settings)
    draw = _draw(state, draw_outline_section)
    for _ in range(3):
        window_frames(draw)
    assert state.line_rects == {}
    state.settings.outline.method = before["outline"]["method"] = "screen"
    for _ in range(2):
        window_frames(draw)
    assert set(state.line_rects) == {"outline.screen_depth", "outline.screen_normal",
                                     "outline.screen_materials"}
    click(window_frames, draw, state.line_rects["outline.screen_normal"], 0.25)
    assert 5.0 < state.settings.outline.screen_normal < 90.0
    assert state.settings.outline.screen_normal != 50.0
    click(window_frames, draw, state.line_rects["outline.screen_materials"], 0.05)
    assert state.settings.outline.screen_materials is False
    assert state.messages.last_error is None


@pytest.mark.parametrize("method", ["silhouette", "screen", "hull"])
def test_the_strokes_row_shows_the_outlines_and_the_line_types_on(window_frames, tmp_path,
                                                                  method):
    state = make_state(tmp_path)
    state.settings.outline.method = method
    state.settings.lines.crease = True  # boundary is on by default
    before = to_dict(state.settings)
    draw = _draw(state, draw_lines_section)
    for _ in range(3):
        window_frames(draw)
    _open_strokes(window_frames, draw, state)
    shown = {name for name in state.line_rects if "/" not in name and name != "strokes"}
    # the outline's taper and width curve too (greyed where the method has no strokes)
    assert shown == {"lines.split_angle"} | {f"outline.{key}" for key in STROKE_KEYS} | {
        f"lines.{kind}_{key}" for kind in ("crease", "boundary") for key in STROKE_KEYS}
    assert to_dict(state.settings) == before and state.messages.last_error is None


def _tooltips(monkeypatch) -> list[str]:
    shown: list[str] = []
    monkeypatch.setattr(imgui, "set_tooltip", shown.append)
    return shown


def _hover(run, draw, rect, tips: list[str], frames: int = 120) -> str | None:
    """The tooltip shown while the mouse rests on ``rect`` (ImGui's hover delay counts
    frames' time: a deadline in frames, no sleep), or None."""
    x, y, width, height = rect
    imgui.get_io().add_mouse_pos_event(x + width * 0.5, y + height / 2)
    for _ in range(frames):
        tips.clear()
        run(draw)
        if tips:
            return tips[-1]
    return None


@pytest.mark.parametrize("method", ["hull", "screen", "backface"])
def test_a_taper_the_method_does_not_draw_is_greyed_and_says_why(window_frames, tmp_path,
                                                                 monkeypatch, method):
    state = make_state(tmp_path)
    state.settings.outline.method = method
    draw = _draw(state, draw_lines_section)
    for _ in range(3):
        window_frames(draw)
    _open_strokes(window_frames, draw, state)
    tips = _tooltips(monkeypatch)
    for name in ("outline.taper", "outline.width_by"):
        assert _hover(window_frames, draw, state.line_rects[name], tips) == (
            f"no effect: the {method} outline has no strokes (only the silhouette outline is "
            "drawn as strokes)")
    click(window_frames, draw, state.line_rects["outline.taper"], 0.3)
    assert state.settings.outline.taper == 0.0  # disabled: the click did nothing
    # colour from the base colour still applies, and a line type's taper is its own strokes'
    assert _hover(window_frames, draw, state.line_rects["outline.color_from_base"], tips) \
        .startswith("the line takes each material's base colour")
    click(window_frames, draw, state.line_rects["lines.boundary_taper"], 0.3)
    assert state.settings.lines.boundary_taper
    # the silhouette: the same control takes the click, with its own tooltip
    state.settings.outline.method = "silhouette"
    assert _hover(window_frames, draw, state.line_rects["outline.taper"], tips).startswith(
        "strokes narrow to nothing")
    click(window_frames, draw, state.line_rects["outline.taper"], 0.3)
    assert state.settings.outline.taper > 0.0
    assert state.messages.last_error is None


def test_the_mouse_sets_the_outlines_taper_and_colour_from_base(window_frames, tmp_path):
    state = make_state(tmp_path)
    outline = state.settings.outline
    draw = _draw(state, draw_lines_section)
    for _ in range(3):
        window_frames(draw)
    _open_strokes(window_frames, draw, state)
    click(window_frames, draw, state.line_rects["outline.taper"], 0.3)
    assert 10.0 < outline.taper < 120.0  # 0..200 px across the slider (and its label)
    click(window_frames, draw, state.line_rects["outline.color_from_base"], 0.05)
    assert outline.color_from_base == 0.5  # its declared start
    click(window_frames, draw, state.line_rects["lines.split_angle"], 0.2)
    assert state.settings.lines.split_angle < 180.0
    assert state.messages.last_error is None


def test_a_line_types_strokes_follow_the_outline_until_set(window_frames, tmp_path):
    state = make_state(tmp_path)
    lines = state.settings.lines
    for kind in LINE_TYPES:
        setattr(lines, kind, True)
    state.settings.outline.taper = 12.0
    draw = _draw(state, draw_lines_section)
    for _ in range(3):
        window_frames(draw)
    _open_strokes(window_frames, draw, state)
    assert {f"lines.{kind}_{key}" for kind in LINE_TYPES for key in STROKE_KEYS} <= \
        set(state.line_rects)
    click(window_frames, draw, state.line_rects["lines.crease_taper"], 0.5)
    assert 20.0 < lines.crease_taper < 150.0 and state.settings.outline.taper == 12.0
    assert lines.boundary_taper is None  # the others still follow the outline's
    click(window_frames, draw, state.line_rects["lines.crease/as outline"])
    assert lines.crease_taper is None
    assert state.messages.last_error is None
