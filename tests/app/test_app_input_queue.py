"""The window's input queue (``celviewer.app.gui.input_queue``): what one frame hands to
ImGui, and ImGui's clock at the input's arrival, not at the slow frames' pace."""

from __future__ import annotations

from typing import Any

import pytest
from imgui_bundle import imgui

from celviewer.app.gui.input_queue import InputQueue

Key = imgui.Key


class Clock:
    def __init__(self) -> None:
        self.now = 10.0

    def __call__(self) -> float:
        return self.now


class RecordingIO:
    """What ImGui's IO was handed, in order."""

    def __init__(self) -> None:
        self.events: list[tuple[Any, ...]] = []

    def add_key_event(self, key: Any, down: bool) -> None:
        self.events.append(("key", key, down))

    def add_input_character(self, char: int) -> None:
        self.events.append(("text", chr(char)))

    def add_mouse_pos_event(self, x: float, y: float) -> None:
        self.events.append(("position", x, y))

    def add_mouse_button_event(self, button: int, down: bool) -> None:
        self.events.append(("button", button, down))

    def add_mouse_wheel_event(self, x: float, y: float) -> None:
        self.events.append(("wheel", x, y))


def _frames(queue: InputQueue, clock: Clock, frame_seconds: float) -> list[tuple[Any, ...]]:
    """Frames until the queue is empty: (events, delta time) of each."""
    frames = []
    while len(queue):
        io = RecordingIO()
        clock.now += frame_seconds
        delta = queue.feed(io)  # type: ignore[arg-type]  # records what IO is handed
        frames.append((io.events, round(delta, 4)))
    return frames


def test_a_double_click_during_a_slow_frame_is_two_clicks_80_ms_apart():
    """Down, up, down, up within one 200 ms frame: ImGui sees one change of the button per
    frame, and the second press 80 ms after the first however long the frames take (ImGui
    summing 200 ms frames put it at 400 ms, past its 300 ms double-click time)."""
    clock = Clock()
    queue = InputQueue(clock)
    clock.now += 0.01
    queue.put("position", 5.0, 6.0)
    queue.put("button", 0, True)
    for at, down in ((0.05, False), (0.09, True), (0.13, False)):
        clock.now = 10.01 + at
        queue.put("button", 0, down)
    frames = _frames(queue, clock, 0.2)
    assert [events for events, _ in frames] == [
        [("position", 5.0, 6.0)], [("button", 0, True)], [("button", 0, False)],
        [("button", 0, True)], [("button", 0, False)]]
    deltas = [delta for _, delta in frames]
    # the presses' arrivals, 0.09 s apart
    assert deltas[2:] == pytest.approx([0.05, 0.04, 0.04], abs=1e-3)
    clock.now += 0.2
    assert queue.feed(RecordingIO()) > 0.5  # idle again: the clock catches up with now


def test_a_frame_takes_each_key_and_button_once_and_no_move_with_a_click():
    """A key changes once a frame; a press waits for a frame after the move before it (a
    tab takes a press only where the pointer hovered it the frame before), and a move after
    a press waits for the next frame."""
    clock = Clock()
    queue = InputQueue(clock)
    queue.put("key", Key.a, True, None)
    queue.put("text", ord("a"))
    queue.put("key", Key.a, False, None)  # the same key again: the next frame
    queue.put("key", Key.b, True, None)
    queue.put("text", ord("b"))
    queue.put("button", 0, True)
    queue.put("position", 1.0, 1.0)  # after a press: the next frame
    queue.put("button", 0, False)  # after a move: the next frame
    queue.put("wheel", 0.0, 1.0)
    queue.put("wheel", 0.0, 1.0)
    assert queue.backlog
    frames = [events for events, _ in _frames(queue, clock, 0.1)]
    assert frames == [
        [("key", Key.a, True), ("text", "a")],
        [("key", Key.a, False), ("key", Key.b, True), ("text", "b"), ("button", 0, True)],
        [("position", 1.0, 1.0)],
        [("button", 0, False)],
        [("wheel", 0.0, 1.0)],
        [("wheel", 0.0, 1.0)]]
    assert not queue.backlog


def test_a_modifier_key_sets_its_modifier_too():
    queue = InputQueue(Clock())
    queue.put("key", Key.left_ctrl, True, Key.mod_ctrl)
    io = RecordingIO()
    queue.feed(io)  # type: ignore[arg-type]
    assert io.events == [("key", Key.left_ctrl, True), ("key", Key.mod_ctrl, True)]
