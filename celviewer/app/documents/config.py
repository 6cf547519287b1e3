"""Where the viewer keeps its own files: the recent-files list and the last session.

Both live in ``$XDG_CONFIG_HOME/celviewer/`` (``~/.config/celviewer/`` when the
variable is unset; ``core/userdirs.py``) and are written atomically, so a crash never leaves a
half-written list or session behind.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from celviewer.core.errors import CelviewerError, format_error
from celviewer.core.files import atomic_write_text, write_problem
from celviewer.core.userdirs import config_dir
from celviewer.core.userfiles import file_name, parse_json, read_user_file, resolved

#: How many files the "Open recent" list remembers.
MAX_RECENT_FILES = 10
#: The largest recent-files list read: ten paths need a few kB at most, so anything near this
#: is not one (and a sparse or endless file is never read whole).
MAX_RECENT_BYTES = 1 << 20
_EMPTY = "is empty"
__all__ = ["MAX_RECENT_BYTES", "MAX_RECENT_FILES", "RecentFiles", "config_dir",
           "last_session_path", "recent_files_path"]


def last_session_path() -> Path:
    """The session written on exit, so that closing the window loses nothing."""
    return config_dir() / "last-session.json"


def recent_files_path() -> Path:
    return config_dir() / "recent-files.json"


class RecentFiles:
    """Most recently opened meshes first, as absolute paths, without duplicates."""

    #: The topic of the window's messages about the list: a new one replaces the last.
    TOPIC = "recent-files"

    def __init__(self, path: Path, paths: list[str] | None = None,
                 problem: str | None = None) -> None:
        self.path = path
        self.paths: list[str] = list(paths or [])
        #: Why the stored list could not be read (one sentence for the window), or None.
        self.problem = problem

    @classmethod
    def load(cls, path: Path | None = None) -> RecentFiles:
        """The stored list, read as every user file is (a regular file only, at most
        ``MAX_RECENT_BYTES``). A missing, empty or damaged list gives an empty one: it is
        only a convenience, never worth an error at start-up. Something that cannot be a
        list (a folder, a FIFO, a device, a huge file, an unreadable one) gives an empty one
        too, with ``problem`` saying why."""
        path = path or recent_files_path()
        if not os.path.lexists(path):
            return cls(path)
        name = file_name(path)
        try:
            data = read_user_file(path, CelviewerError, "recent-files list",
                                  max_bytes=MAX_RECENT_BYTES, empty=_EMPTY)
        except CelviewerError as error:
            if error.problem == _EMPTY:  # nothing remembered yet, not worth a word
                return cls(path)
            return cls(path, problem=format_error(name, f"{error.problem}; Open recent "
                                                        "starts empty"))
        try:
            document = parse_json(name, data, CelviewerError, not_text="not text")
        except CelviewerError:  # a damaged list: not worth a word
            return cls(path)
        entries = document.get("recent") if isinstance(document, dict) else None
        if not isinstance(entries, list):
            return cls(path)
        paths = [entry for entry in entries if isinstance(entry, str) and entry]
        return cls(path, list(dict.fromkeys(paths))[:MAX_RECENT_FILES])

    def add(self, file: str | os.PathLike[str]) -> None:
        """Put ``file`` first (call :meth:`save` to keep the change)."""
        entry = str(resolved(Path(file).expanduser()))
        self.paths = [entry, *(p for p in self.paths if p != entry)][:MAX_RECENT_FILES]

    def remove(self, file: str) -> None:
        self.paths = [p for p in self.paths if p != file]

    def save_problem(self, error: OSError) -> str:
        """The window's sentence when :meth:`save` raised ``error``."""
        return ("The recent-files list was not saved: "
                f"{format_error(str(self.path), write_problem(error))}")

    def save(self) -> None:
        """Write the list; raises ``OSError`` if the config folder is not writable."""
        atomic_write_text(self.path, json.dumps({"recent": self.paths}, indent=2) + "\n")
