"""When the window draws: only when something changed, otherwise it sleeps in the OS.

llvmpipe renders on the CPU, so every frame of an idle viewer costs a share of a
core. The window therefore draws when asked to: by input (and a few frames after
it, for ImGui to settle hover and menus), a finished load, a file watch, an
animation with a deadline (the loading spinner, a message that fades), or a
setting changed from elsewhere. Between requests the loop blocks in the platform's
event wait (pyglet's ``platform_event_loop.step``: ``select`` on the X connection
and a wake-up pipe on X11), with no timeout when nothing is due.

:meth:`RedrawScheduler.request` is thread-safe: a loader thread or a file watcher
calls it (``ViewerApp.request_redraw``) and the wait returns at once.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

#: Never draw faster than this (a GPU window would wait for vsync; Xvfb does not).
MIN_FRAME_SECONDS = 1.0 / 60.0
#: Frames drawn after the last event, so ImGui's hover, menus and widgets settle.
SETTLE_FRAMES = 3
#: The spinner's rate while a load runs (frames take CPU and the GIL from the loader).
SPINNER_SECONDS = 1.0 / 12.0


def _platform_loop() -> Any | None:
    try:
        import pyglet.app
    except ImportError:  # a headless window without pyglet: waits are plain sleeps
        return None
    return pyglet.app.platform_event_loop


class RedrawScheduler:
    """The times frames are due; with none due the wait blocks until an event or a
    :meth:`request` from another thread."""

    def __init__(self, clock: Callable[[], float] = time.monotonic,
                 platform_loop: Any | None = None) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        self._due: list[float] = [clock()]  # the first frame
        self._settle = 0
        self._loop = platform_loop if platform_loop is not None else _platform_loop()

    def request(self, delay: float = 0.0) -> None:
        """Draw a frame ``delay`` seconds from now. Safe from any thread; wakes the wait."""
        at = self._clock() + max(delay, 0.0)
        with self._lock:
            if at not in self._due:
                self._due.append(at)
        if self._loop is not None and threading.current_thread() is not threading.main_thread():
            self._loop.notify()

    def input_arrived(self) -> None:
        """An event: draw now and a few frames more."""
        self._settle = SETTLE_FRAMES
        self.request()

    def frame_drawn(self, started: float | None = None) -> None:
        """After each frame (begun at ``started``): the requests it served are done. One
        made while it was drawn (a loader thread's, after the frame looked) stays due."""
        served = self._clock() if started is None else started
        with self._lock:
            self._due = [at for at in self._due if at > served]
        if self._settle > 0:
            self._settle -= 1
            self.request(MIN_FRAME_SECONDS)

    @property
    def due(self) -> float | None:
        """When the next frame is due (None: only on an event)."""
        with self._lock:
            return min(self._due) if self._due else None

    def wait(self, started: float, pump: Callable[[], None],
             closing: Callable[[], bool]) -> None:
        """Block until the next frame is due and at least ``MIN_FRAME_SECONDS`` after
        ``started``; ``pump`` dispatches the window's queued events (which may request
        a frame)."""
        while not closing():
            pump()
            now = self._clock()
            due = self.due
            if due is not None:
                due = max(due, started + MIN_FRAME_SECONDS)
                if due <= now:
                    return
            timeout = None if due is None else due - now
            if self._loop is None:
                time.sleep(0.05 if timeout is None else min(timeout, 0.05))
            else:
                self._loop.step(timeout)
