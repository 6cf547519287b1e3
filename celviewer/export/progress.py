"""Progress bars on stderr for sequences and batches, through tqdm; nothing at all is
printed when stderr is not a terminal (pipes, logs, CI)."""

from __future__ import annotations

import contextlib
import sys
from typing import Any

from celviewer.core.errors import clean_message


class ProgressBar:
    """``update(done)`` with an absolute count; a no-op off a terminal."""

    def __init__(self, total: int, description: str, unit: str) -> None:
        self._bar: Any = None
        self.done = 0
        if total > 1 and sys.stderr.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=description, unit=unit, file=sys.stderr,
                             leave=False, dynamic_ncols=True)

    def update(self, done: int) -> None:
        if self._bar is not None and done > self.done:
            self._bar.update(done - self.done)
        self.done = max(done, self.done)

    def note(self, text: str) -> None:
        """A line on stderr above the bar (printed through tqdm, so the bar is drawn again
        below it rather than cut)."""
        with contextlib.suppress(OSError, ValueError):
            if self._bar is not None:
                self._bar.write(clean_message(text), file=sys.stderr)
            else:
                print(clean_message(text), file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
