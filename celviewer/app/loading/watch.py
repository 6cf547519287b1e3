"""Reload on change: the files a mesh was made from, polled for their size and time stamp.

An artist saves from Blender and looks at the viewer: the mesh (and its texture) reload
with the camera and the look kept. A change counts once it has held still for one poll,
so a file still being written is not read half-way. Polling (twice a second, a few
``stat`` calls) needs no watcher thread or platform API.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterable
from pathlib import Path

#: Seconds between polls.
POLL_SECONDS = 0.5

Stamp = tuple[int, int] | None


def _stamp(path: str) -> Stamp:
    try:
        status = os.stat(path)
    except OSError:
        return None  # gone for now (an editor that replaces the file): wait for it
    return (status.st_mtime_ns, status.st_size)


def mesh_files(mesh_path: str, texture: str | None, texture_name: str | None) -> list[str]:
    """The files to watch: the mesh, the texture named for it, and the texture its material
    names (when that is a file next to the mesh, not an embedded image)."""
    files = [mesh_path]
    for name in (texture, texture_name):
        if not name:
            continue
        candidate = Path(name) if Path(name).is_absolute() else Path(mesh_path).parent / name
        if candidate.is_file() and str(candidate) not in files:
            files.append(str(candidate))
    return files


class FileWatch:
    """Which files the current mesh came from, and whether one of them changed."""

    def __init__(self) -> None:
        self.enabled = False
        self._stamps: dict[str, Stamp] = {}
        self._pending: dict[str, Stamp] | None = None
        self._next_poll = 0.0

    def track(self, paths: Iterable[str]) -> None:
        """Start watching ``paths`` as they are now (after a load)."""
        self._stamps = {path: _stamp(path) for path in paths}
        self._pending = None

    def poll(self, now: float | None = None) -> bool:
        """True once, when a watched file changed and then held still for a poll."""
        now = time.monotonic() if now is None else now
        if not self.enabled or not self._stamps or now < self._next_poll:
            return False
        self._next_poll = now + POLL_SECONDS
        current = {path: _stamp(path) for path in self._stamps}
        if current == self._stamps or any(stamp is None for stamp in current.values()):
            self._pending = None
            return False
        if current != self._pending:
            self._pending = current  # changed: wait one poll for the writer to finish
            return False
        self._stamps, self._pending = current, None
        return True
