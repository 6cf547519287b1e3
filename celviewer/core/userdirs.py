"""Where celviewer keeps its own files: the XDG base directories.

``config_dir()`` holds what the user would miss (the recent-files list, the last session);
``cache_dir()`` holds what can be made again (prepared meshes, ``core/cache.py``). Both follow
the XDG Base Directory specification: ``$XDG_CONFIG_HOME`` and ``$XDG_CACHE_HOME`` when set to
an absolute path (a relative one is to be ignored), else ``~/.config`` and ``~/.cache``. Here,
below the app and the CLI, so that every layer that writes such files finds the same folders.
"""

from __future__ import annotations

import os
from pathlib import Path

APP_FOLDER = "celviewer"


def _base(variable: str, fallback: str) -> Path:
    value = os.environ.get(variable, "")
    if value and os.path.isabs(value):
        return Path(value)
    return Path.home() / fallback


def config_dir() -> Path:
    """``$XDG_CONFIG_HOME/celviewer`` (``~/.config/celviewer``)."""
    return _base("XDG_CONFIG_HOME", ".config") / APP_FOLDER


def cache_home() -> Path:
    """``$XDG_CACHE_HOME`` (``~/.cache``): the folder every program's cache folder is in."""
    return _base("XDG_CACHE_HOME", ".cache")


def cache_dir() -> Path:
    """``$XDG_CACHE_HOME/celviewer`` (``~/.cache/celviewer``)."""
    return cache_home() / APP_FOLDER
