"""The window's input for ImGui, timestamped when the platform delivers it and handed to
ImGui a frame's worth at a time.

ImGui left to itself trickles its event queue (one transition of a key or button per frame,
so a press and its release sent within one frame are still seen) and measures time as the
sum of the frames' delta times. On llvmpipe a frame of a large mesh takes 100-200 ms: a
double-click's second press then arrives two or three frames after the first, past ImGui's
0.3 s double-click time, and a queue longer than the few frames the window draws after the
last event waits for the next input. So the window does the trickling here, with ImGui's
own turned off: each batch holds at most one change of any key and one mouse button change
(a press never with the move before it), ImGui's clock is set to the batch's last event's
arrival, and the window draws GUI-only frames until one batch is left
(``ViewerApp._drain_input``).
Double-clicks are then decided on when the input arrived, not on when a slow frame got to
it. pyglet delivers events between frames, so an arrival is up to a frame after the user
acted: ``ImGuiPlatform`` lengthens ImGui's double-click time by the last frame's length.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

from imgui_bundle import imgui

Kind = Literal["key", "text", "position", "button", "wheel"]

#: The smallest step of ImGui's clock (it requires a positive delta time).
MIN_DELTA = 1e-4


@dataclass(frozen=True)
class InputEvent:
    """One platform event: ``kind``, when it arrived, and its values (a key and whether it
    is down; a character; a position; a button and whether it is down; a wheel offset)."""

    kind: Kind
    time: float
    values: tuple


class InputQueue:
    """Events in the order they arrived, handed to ImGui's IO in batches."""

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self.clock = clock
        self._events: deque[InputEvent] = deque()
        #: ImGui's clock: the arrival of the last event handed over, or a frame's start.
        self.time = clock()

    def put(self, kind: Kind, *values: object) -> None:
        self._events.append(InputEvent(kind, self.clock(), values))

    def __len__(self) -> int:
        return len(self._events)

    def _batch_length(self) -> int:
        """How many events the next frame takes: up to (not including) one that would change
        a key a second time, change a mouse button after another did or after the pointer
        moved, or move the pointer or turn the wheel after a button changed. ImGui's own
        trickling lets a move and a press share a frame, but an item that allows overlap
        (a tab) takes a press only where the pointer hovered it the frame before: a click
        sent with its move within one frame did nothing on a tab."""
        keys: set[object] = set()
        button_changed = wheeled = moved = False
        for index, event in enumerate(self._events):
            if event.kind == "key":
                if event.values[0] in keys:
                    return index
                keys.add(event.values[0])
            elif event.kind == "button":
                if button_changed or wheeled or moved:
                    return index
                button_changed = True
            elif event.kind == "position":
                if button_changed or wheeled:
                    return index
                moved = True
            elif event.kind == "wheel":
                if button_changed or wheeled:
                    return index
                wheeled = True
        return len(self._events)

    @property
    def backlog(self) -> bool:
        """Whether more is queued than one frame takes."""
        return 0 < self._batch_length() < len(self._events)

    def feed(self, io: imgui.IO) -> float:
        """Hand the next batch to ``io``; returns the delta time ImGui's clock moves by (to
        the batch's last arrival, or to now when nothing is queued)."""
        taken = self._batch_length()
        arrival = self.clock()
        for _ in range(taken):
            event = self._events.popleft()
            arrival = event.time
            _send(io, event)
        delta = max(arrival - self.time, MIN_DELTA)
        self.time += delta
        return delta


def _send(io: imgui.IO, event: InputEvent) -> None:
    values = event.values
    if event.kind == "key":
        key, down, modifier = values
        io.add_key_event(key, down)
        if modifier is not None:
            io.add_key_event(modifier, down)
    elif event.kind == "text":
        io.add_input_character(values[0])
    elif event.kind == "position":
        io.add_mouse_pos_event(*values)
    elif event.kind == "button":
        io.add_mouse_button_event(*values)
    else:
        io.add_mouse_wheel_event(*values)
