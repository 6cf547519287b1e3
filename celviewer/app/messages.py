"""What the window tells the user: short confirmations and error sentences.

Errors stay on screen until dismissed or replaced (a failed load must not go
unnoticed); confirmations fade after a few seconds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

INFO_SECONDS = 4.0
MAX_SHOWN = 4


@dataclass
class Message:
    text: str
    level: Literal["info", "error"]
    created: float = field(default_factory=time.monotonic)
    #: Confirmations with the same topic replace each other ("Outline 4 px", "Outline 5 px").
    topic: str | None = None


class Messages:
    def __init__(self) -> None:
        self._items: list[Message] = []
        #: The latest error sentence, kept after its banner is dismissed.
        self.last_error: str | None = None

    def info(self, text: str, topic: str | None = None) -> None:
        self._items = [m for m in self._items if m.level == "error" or (
            m.text != text and (topic is None or m.topic != topic))]
        self._items.append(Message(text, "info", topic=topic))

    def error(self, text: str) -> None:
        self.last_error = text
        self._items = [m for m in self._items if m.level != "error"]
        self._items.append(Message(text, "error"))

    def clear_errors(self) -> None:
        """Drop error banners (``last_error`` stays) once the thing that failed worked."""
        self._items = [m for m in self._items if m.level != "error"]

    def dismiss(self, message: Message) -> None:
        self._items = [m for m in self._items if m is not message]

    def visible(self, now: float | None = None) -> list[Message]:
        """Messages to show, errors first; expired confirmations are dropped."""
        now = time.monotonic() if now is None else now
        self._items = [m for m in self._items
                       if m.level == "error" or now - m.created < INFO_SECONDS]
        errors = [m for m in self._items if m.level == "error"]
        infos = [m for m in self._items if m.level == "info"]
        return (errors + infos[::-1])[:MAX_SHOWN]

    def next_change(self, now: float | None = None) -> float | None:
        """Seconds until the next confirmation expires (the window draws a frame then),
        or None when nothing on screen will change by itself."""
        now = time.monotonic() if now is None else now
        ends = [m.created + INFO_SECONDS - now for m in self._items if m.level == "info"]
        return max(min(ends), 0.0) if ends else None
