"""A text option (a width curve) in the panels: typed with real key events, applied on Enter
or when the field loses focus, never refused while half typed."""

from __future__ import annotations

from imgui_bundle import imgui
from imgui_events import click, press

from celviewer.app.gui.widgets import last_rect
from celviewer.app.panels.option_widgets import MaterialEdit, declared_option
from celviewer.options import Settings


def _type(run, draw, rect, text: str, enter: bool = True) -> None:
    """Click into the field, select all of it, type ``text`` (then Enter)."""
    click(run, draw, rect)
    io = imgui.get_io()
    io.add_key_event(imgui.Key.mod_ctrl, True)
    press(run, draw, imgui.Key.a)
    io.add_key_event(imgui.Key.mod_ctrl, False)
    for character in text:
        io.add_input_character(ord(character))
        run(draw)
    if enter:
        press(run, draw, imgui.Key.enter)


def _panel(target, name: str, rects: dict, problems: list):
    def draw() -> None:
        imgui.set_next_window_pos(imgui.ImVec2(0, 0))
        imgui.set_next_window_size(imgui.ImVec2(600, 300))
        imgui.begin("lines")
        problem = declared_option(target, name, f"width curve##{name}")
        rects[name] = last_rect()
        imgui.button("elsewhere")
        rects["elsewhere"] = last_rect()
        imgui.end()
        if problem:
            problems.append(problem)
    return draw


def test_a_width_curve_is_typed_and_applied_on_enter(window_frames) -> None:
    settings, rects, problems = Settings(), {}, []
    draw = _panel(settings, "outline.width_by", rects, problems)
    for _ in range(3):
        window_frames(draw)
    _type(window_frames, draw, rects["outline.width_by"], "distance:6,1", enter=False)
    assert settings.outline.width_by == "constant" and problems == []  # still typing
    press(window_frames, draw, imgui.Key.enter)
    assert settings.outline.width_by == "distance:6,1" and problems == []
    _type(window_frames, draw, rects["outline.width_by"], "distance:")
    assert settings.outline.width_by == "distance:6,1"
    assert len(problems) == 1 and "distance" in problems[0]


def test_a_line_types_curve_shows_the_outlines_until_set_per_material(window_frames) -> None:
    settings, rects, problems = Settings(), {}, []
    settings.outline.width_by = "vertex-color:R"
    edit = MaterialEdit(settings, "skin")
    draw = _panel(edit, "lines.crease_width_by", rects, problems)
    for _ in range(3):
        window_frames(draw)
    _type(window_frames, draw, rects["lines.crease_width_by"], "vertex-color:G", enter=False)
    x, y, width, height = rects["elsewhere"]  # a click elsewhere applies it too
    io = imgui.get_io()
    io.add_mouse_pos_event(x + width / 2, y + height / 2)
    window_frames(draw)
    io.add_mouse_button_event(0, True)
    window_frames(draw)
    io.add_mouse_button_event(0, False)
    window_frames(draw)
    assert problems == []
    assert settings.materials["skin"].get("lines.crease_width_by") == "vertex-color:G"
    assert settings.lines.crease_width_by is None
