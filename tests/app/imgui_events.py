"""Real mouse and key events for the headless ImGui panel tests: each event gets frames of its
own, as a window would deliver them, so ImGui sees the hover before the press."""

from __future__ import annotations

from imgui_bundle import imgui


def click_at(run, draw, x: float, y: float) -> None:
    """A press and release at (x, y), with the frames ImGui needs to hover, press and act."""
    io = imgui.get_io()
    io.add_mouse_pos_event(x, y)
    run(draw)
    io.add_mouse_button_event(0, True)
    run(draw)
    io.add_mouse_button_event(0, False)
    run(draw)
    run(draw)


def click(run, draw, rect, fraction: float = 0.5) -> None:
    """A press and release at ``fraction`` of the way across ``rect`` (x, y, width, height)."""
    x, y, width, height = rect
    click_at(run, draw, x + width * fraction, y + height / 2)


def click_square(run, draw, rect) -> None:
    """A press and release on the middle of a checkbox's square (the left end of its rect)."""
    x, y, _width, height = rect
    click_at(run, draw, x + height / 2, y + height / 2)


def press(run, draw, key) -> None:
    """A key's press and release, a frame each."""
    io = imgui.get_io()
    io.add_key_event(key, True)
    run(draw)
    io.add_key_event(key, False)
    run(draw)
