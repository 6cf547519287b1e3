"""Native file dialogs (imgui-bundle's portable_file_dialogs), without blocking.

A dialog runs in its own process (zenity, kdialog, ... on Linux); the window
polls it once per frame and keeps drawing meanwhile. Where no dialog program
exists, :attr:`FileDialogs.available` is False and the panels rely on their
typed path fields instead.
"""

from __future__ import annotations

import shutil
import sys
from dataclasses import dataclass
from typing import Any, Literal

from imgui_bundle import portable_file_dialogs as pfd

from celviewer.app.input import IMAGE_SUFFIXES
from celviewer.core.io import SUPPORTED_EXTENSIONS

DialogKind = Literal["open", "save", "folder"]

#: The programs portable_file_dialogs drives on Linux and other X11/Wayland systems.
_UNIX_DIALOG_PROGRAMS = ("zenity", "matedialog", "qarma", "kdialog")


def native_dialogs_available() -> bool:
    if sys.platform in ("win32", "darwin"):
        return True
    return any(shutil.which(program) for program in _UNIX_DIALOG_PROGRAMS)


_RAMPS = ["Ramps", "*.png *.txt *.json *.ggr"]
#: What each dialog the window opens is for: purpose -> kind, title, filters.
_DIALOGS: dict[str, tuple[DialogKind, str, list[str] | None]] = {
    "mesh": ("open", "Open a mesh",
             ["Meshes", " ".join(f"*{e}" for e in SUPPORTED_EXTENSIONS), "All files", "*"]),
    "texture": ("open", "Attach a texture",
                ["Images", " ".join(f"*{e}" for e in IMAGE_SUFFIXES), "All files", "*"]),
    "ramp_load": ("open", "Load a ramp", _RAMPS),
    "ramp_save": ("save", "Save the ramp", _RAMPS),
    "session_load": ("open", "Load a session", ["Sessions", "*.json"]),
    "session_save": ("save", "Save the session", ["Sessions", "*.json"]),
    "look_load": ("open", "Load a look", ["Looks", "*.json"]),
    "look_save": ("save", "Save the look", ["Looks", "*.json"]),
    "screenshot_folder": ("folder", "Screenshot folder", None),
}


def dialog_spec(purpose: str) -> tuple[DialogKind, str, list[str] | None]:
    """Kind, title and filters of the dialog for ``purpose``."""
    return _DIALOGS[purpose]


@dataclass
class _Pending:
    purpose: str
    kind: DialogKind
    dialog: Any


class FileDialogs:
    """At most one open dialog; its answer comes back from :meth:`poll` with the
    ``purpose`` it was opened for."""

    def __init__(self) -> None:
        self.available = native_dialogs_available()
        self._pending: _Pending | None = None

    @property
    def busy(self) -> bool:
        return self._pending is not None

    def open(self, purpose: str, kind: DialogKind, title: str,
             filters: list[str] | None = None, default_path: str = "") -> None:
        """Show a dialog; ``filters`` alternate labels and patterns, as pfd wants
        (``["Meshes", "*.obj *.ply", "All files", "*"]``)."""
        if not self.available or self._pending is not None:
            return
        if kind == "open":
            dialog: Any = pfd.open_file(title, default_path, filters or ["All files", "*"])
        elif kind == "save":
            dialog = pfd.save_file(title, default_path, filters or ["All files", "*"])
        else:
            dialog = pfd.select_folder(title, default_path)
        self._pending = _Pending(purpose, kind, dialog)

    def poll(self) -> tuple[str, str] | None:
        """``(purpose, path)`` once the user chose something; a cancelled dialog
        just ends."""
        pending = self._pending
        if pending is None or not pending.dialog.ready(0):
            return None
        self._pending = None
        result = pending.dialog.result()
        if pending.kind == "open":
            result = result[0] if result else ""
        return (pending.purpose, result) if result else None
