"""Where the viewer keeps its own files: the recent-files list and the last session.

Both live in ``$XDG_CONFIG_HOME/celviewer/`` (``~/.config/celviewer/`` when the
variable is unset) and are written atomically, so a crash never leaves a
half-written list or session behind.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from celviewer.core.files import atomic_write_text

#: How many files the "Open recent" list remembers.
MAX_RECENT_FILES = 10


def config_dir() -> Path:
    base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / "celviewer"


def last_session_path() -> Path:
    """The session written on exit, so that closing the window loses nothing."""
    return config_dir() / "last-session.json"


def recent_files_path() -> Path:
    return config_dir() / "recent-files.json"


class RecentFiles:
    """Most recently opened meshes first, as absolute paths, without duplicates."""

    def __init__(self, path: Path, paths: list[str] | None = None) -> None:
        self.path = path
        self.paths: list[str] = list(paths or [])

    @classmethod
    def load(cls, path: Path | None = None) -> RecentFiles:
        """The stored list; a missing or unreadable file gives an empty list (it is
        only a convenience, never worth an error at start-up)."""
        path = path or recent_files_path()
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return cls(path)
        entries = data.get("recent") if isinstance(data, dict) else None
        if not isinstance(entries, list):
            return cls(path)
        paths = [entry for entry in entries if isinstance(entry, str) and entry]
        return cls(path, list(dict.fromkeys(paths))[:MAX_RECENT_FILES])

    def add(self, file: str | os.PathLike[str]) -> None:
        """Put ``file`` first (call :meth:`save` to keep the change)."""
        entry = str(Path(file).expanduser().resolve())
        self.paths = [entry, *(p for p in self.paths if p != entry)][:MAX_RECENT_FILES]

    def remove(self, file: str) -> None:
        self.paths = [p for p in self.paths if p != file]

    def save(self) -> None:
        """Write the list; raises ``OSError`` if the config folder is not writable."""
        atomic_write_text(self.path, json.dumps({"recent": self.paths}, indent=2) + "\n")
