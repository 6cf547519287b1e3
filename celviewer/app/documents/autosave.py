"""The last session, kept current: ``last-session.json`` is written a few seconds after a
change has settled and when the window closes, so even a crash loses little (File > Restore
last session reads it back).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from celviewer.app.documents.config import last_session_path
from celviewer.app.documents.files import write_failure
from celviewer.options import to_dict
from celviewer.session import save_session

if TYPE_CHECKING:
    from celviewer.app.state import UiState

#: At most one write this often; the window draws a frame this long after its last input, so
#: the last change is kept without more input.
AUTOSAVE_SECONDS = 5.0


class Autosave:
    def __init__(self, state: UiState, clock: Callable[[], float] = time.monotonic) -> None:
        self.state = state
        self._clock = clock
        self._last = clock()
        self._saved: dict[str, Any] | None = None

    def update(self, settled: bool) -> None:
        """Once a frame: write the session if it changed, ``AUTOSAVE_SECONDS`` after the last
        write and while nothing is being dragged."""
        if self._clock() - self._last >= AUTOSAVE_SECONDS and settled:
            self._write(closing=False)

    def save_now(self) -> None:
        """The window closes: write now, and say on stdout if it cannot be written."""
        self._write(closing=True)

    def _write(self, closing: bool) -> None:
        self._last = self._clock()
        settings = self.state.settings
        data = to_dict(settings)
        if data == self._saved:
            return
        try:
            save_session(settings, last_session_path())
        except OSError as error:
            if closing:
                print(f"celviewer: {write_failure(last_session_path(), error)}")
            return
        self._saved = data
