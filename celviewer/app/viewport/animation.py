"""The window's clock for what moves with time: MToon's UV animation plays in the window
while the shown look has one (``Renderer.animated``), as ``render --time`` fixes it for a
still. The clock's seconds are added to the look's ``export.time`` (the moment a still
shows), never written into the settings: a playing animation is not an edit, an undo step
or a session change. The window otherwise draws on demand (``app.redraw``); only while an
animation plays does it ask for frames at ``FRAME_SECONDS``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

#: While a UV animation plays, a frame this often (llvmpipe draws each on the CPU).
FRAME_SECONDS = 1.0 / 30.0


class AnimationClock:
    """Seconds since the window opened, for the frames that show an animation."""

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self._clock = clock
        self._start = clock()
        #: The last frame drawn showed an animation, at ``elapsed`` seconds.
        self.playing = False
        self.elapsed = 0.0

    def frame(self, animated: bool) -> float:
        """The seconds a frame adds to the look's time: the clock's while ``animated``,
        else 0 (a still shows ``export.time`` itself)."""
        self.playing = animated
        self.elapsed = self._clock() - self._start if animated else 0.0
        return self.elapsed

    def next_frame_in(self) -> float | None:
        """When the window should draw again for the animation (None: not playing)."""
        return FRAME_SECONDS if self.playing else None
