"""The Outline and Lines sections' stroke controls (taper, width curve, colour from the base
colour, the screen method's thresholds, the split angle), driven by real mouse events in
headless ImGui frames: each setting issue 26 declared has a widget, and the widget edits it."""

from __future__ import annotations

import pytest
from imgui_bundle import imgui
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


def _click(run, draw, rect, fraction: float = 0.5) -> None:
    """A real press and release at ``fraction`` of the way across ``rect``."""
    x, y, width, height = rect
    io = imgui.get_io()
    io.add_mouse_pos_event(x + width * fraction, y + height / 2)
    run(draw)
    io.add_mouse_button_event(0, True)
    run(draw)
    io.add_mouse_button_event(0, False)
    run(draw)
    run(draw)


@pytest.mark.parametrize("method, shown", [
    ("silhouette", {"outline.taper", "outline.width_by", "outline.color_from_base"}),
    ("screen", {"outline.screen_depth", "outline.screen_normal", "outline.screen_materials",
                "outline.color_from_base"}),
    ("hull", {"outline.color_from_base"}),
])
def test_the_outline_section_shows_what_its_method_uses(window_frames, tmp_path, method,
                                                        shown):
    state = make_state(tmp_path)
    state.settings.outline.method = method
    before = to_dict(state.settings)
    draw = _draw(state, draw_outline_section)
    for _ in range(3):
        window_frames(draw)
    assert set(state.line_rects) == shown
    assert to_dict(state.settings) == before and state.messages.last_error is None


def test_the_mouse_sets_the_outlines_taper_colour_from_base_and_screen_thresholds(
        window_frames, tmp_path):
    state = make_state(tmp_path)
    outline = state.settings.outline
    draw = _draw(state, draw_outline_section)
    for _ in range(3):
        window_frames(draw)
    _click(window_frames, draw, state.line_rects["outline.taper"], 0.3)
    assert 10.0 < outline.taper < 120.0  # 0..200 px across the slider (and its label)
    _click(window_frames, draw, state.line_rects["outline.color_from_base"], 0.05)
    assert outline.color_from_base == 0.5  # its declared start
    outline.method = "screen"
    for _ in range(2):
        window_frames(draw)
    _click(window_frames, draw, state.line_rects["outline.screen_normal"], 0.25)
    assert 5.0 < outline.screen_normal < 90.0 and outline.screen_normal != 50.0
    _click(window_frames, draw, state.line_rects["outline.screen_materials"], 0.05)
    assert outline.screen_materials is False
    assert state.messages.last_error is None


def test_every_line_types_strokes_have_widgets_that_follow_the_outline(window_frames,
                                                                       tmp_path):
    state = make_state(tmp_path)
    lines = state.settings.lines
    for kind in LINE_TYPES:
        setattr(lines, kind, True)
    state.settings.outline.taper = 12.0
    draw = _draw(state, draw_lines_section)
    for _ in range(3):
        window_frames(draw)
    assert "lines.split_angle" in state.line_rects
    for kind in LINE_TYPES:  # folded away until opened
        assert f"lines.{kind}_taper" not in state.line_rects
    _click(window_frames, draw, state.line_rects["lines.crease/strokes"], 0.1)
    for _ in range(2):
        window_frames(draw)
    assert {f"lines.crease_{key}" for key in STROKE_KEYS} <= set(state.line_rects)
    _click(window_frames, draw, state.line_rects["lines.crease_taper"], 0.5)
    assert 20.0 < lines.crease_taper < 150.0 and state.settings.outline.taper == 12.0
    assert lines.boundary_taper is None  # the others still follow the outline's
    _click(window_frames, draw, state.line_rects["lines.crease/as outline"])
    assert lines.crease_taper is None
    assert state.messages.last_error is None
