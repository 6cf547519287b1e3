"""The Turntable... controls and the Compare section draw in every state, without a window."""

from __future__ import annotations

from types import SimpleNamespace

from celviewer.app.output.turntable import draw_turntable
from celviewer.app.viewport.compare import draw_compare_labels, draw_compare_section
from celviewer.app.viewport.input import Viewport
from celviewer.options import Settings


class Messages:
    def __init__(self) -> None:
        self.shown: list[str] = []

    def info(self, text: str) -> None:
        self.shown.append(text)

    error = info


def _state(**extra: object) -> SimpleNamespace:
    return SimpleNamespace(settings=Settings(), messages=Messages(), turntable=None,
                           turntable_open=True, turntable_frames=72, turntable_format=".gif",
                           compare_saved=None, compare_mode="off", compare_split=0.5,
                           ramp_replaced=lambda: None, **extra)


def test_turntable_controls_draw_idle_and_running(frame: None) -> None:
    actions = SimpleNamespace(commands=SimpleNamespace(start_turntable=lambda: None,
                                                       cancel_turntable=lambda: None))
    state = _state()
    draw_turntable(state, actions)
    state.turntable_open = False
    draw_turntable(state, actions)
    for status, frames in (("rendering", [0, 0]), ("encoding", [])):
        state.turntable = SimpleNamespace(busy=True, status=status, frames=frames, count=6)
        draw_turntable(state, actions)
    assert state.messages.shown == []


def test_compare_section_draws_before_and_after_saving(frame: None) -> None:
    state = _state()
    draw_compare_section(state, None)
    state.compare_saved = Settings()
    for mode in ("off", "split", "side by side"):
        state.compare_mode = mode
        draw_compare_section(state, None)
        draw_compare_labels(state, Viewport(0, 0, 400, 300))
