"""File dialogs, without blocking: the system's own (imgui-bundle's portable_file_dialogs)
or, where there is none, a file browser drawn in the window (imgui-bundle's ImFileDialog).

A native dialog runs in its own process (zenity, kdialog, ... on Linux); the window
polls it once per frame and keeps drawing meanwhile. Where no dialog program exists
(:attr:`FileDialogs.native` is False), ImFileDialog draws its browser inside the frame:
:meth:`FileDialogs.poll` must then run between ``imgui.new_frame`` and ``imgui.render``.
The typed path fields work in both cases.
"""

from __future__ import annotations

import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from imgui_bundle import im_file_dialog as ifd
from imgui_bundle import portable_file_dialogs as pfd

from celviewer.core.io import SUPPORTED_EXTENSIONS
from celviewer.core.io.textures import IMAGE_SUFFIXES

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
    "vrm_save": ("save", "Save as VRM", ["VRM avatars", "*.vrm"]),
    "gltf_save": ("save", "Save as GLB", ["Binary glTF", "*.glb"]),
}


def dialog_spec(purpose: str) -> tuple[DialogKind, str, list[str] | None]:
    """Kind, title and filters of the dialog for ``purpose``."""
    return _DIALOGS[purpose]


_BROWSER_READY = False


def _prepare_browser() -> None:
    """ImFileDialog needs a texture loader for its file icons before it opens. imgui-bundle
    sets it up (``ImFileDialogSetupTextureLoader``, raw OpenGL textures) only in its own
    app runner, which this window does not use, and does not bind it to Python: call it
    from the extension module, after loading its OpenGL entry points (glad) for the
    window's current context. The icons' textures are not ImGui's, so the renderer skips
    them: the browser lists names without icons."""
    global _BROWSER_READY
    if _BROWSER_READY:
        return
    import ctypes

    from imgui_bundle import _imgui_bundle  # type: ignore[attr-defined]  # not in its stubs

    library = ctypes.CDLL(_imgui_bundle.__file__)
    library.gladLoadGL()
    library._Z30ImFileDialogSetupTextureLoaderv()
    _BROWSER_READY = True


def browser_filter(filters: list[str] | None) -> str:
    """portable_file_dialogs' filters (``["Meshes", "*.obj *.ply", "All files", "*"]``) in
    ImFileDialog's syntax (``"Meshes (*.obj;*.ply){.obj,.ply},.*"``); an empty filter makes
    ImFileDialog choose a folder."""
    if filters is None:
        return ""
    parts = []
    for label, patterns in zip(filters[::2], filters[1::2], strict=True):
        suffixes = [p.lstrip("*") for p in patterns.split() if p not in ("*", "*.*")]
        if suffixes:
            shown = ";".join(f"*{suffix}" for suffix in suffixes)
            parts.append(f"{label} ({shown}){{{','.join(suffixes)}}}")
    return ",".join([*parts, ".*"])


@dataclass
class _Pending:
    purpose: str
    kind: DialogKind
    dialog: Any


class FileDialogs:
    """At most one open dialog; its answer comes back from :meth:`poll` with the
    ``purpose`` it was opened for."""

    def __init__(self) -> None:
        #: The system's dialogs exist; else ImFileDialog's browser is drawn in the window.
        self.native = native_dialogs_available()
        self._pending: _Pending | None = None

    @property
    def busy(self) -> bool:
        return self._pending is not None

    @property
    def asks_before_replacing(self) -> bool:
        """Whether a save dialog's answer naming a file that is there was confirmed by the
        user: the system's dialogs ask "replace?" themselves (portable_file_dialogs passes
        zenity --confirm-overwrite, and Windows', macOS' and KDE's dialogs ask, unless told
        ``force_overwrite``, which this window never passes); ImFileDialog's browser does
        not ask."""
        return self.native

    def open(self, purpose: str, kind: DialogKind, title: str,
             filters: list[str] | None = None, default_path: str = "") -> None:
        """Show a dialog; ``filters`` alternate labels and patterns, as pfd wants
        (``["Meshes", "*.obj *.ply", "All files", "*"]``)."""
        if self._pending is not None:
            return
        if not self.native:
            _prepare_browser()
            browser = ifd.FileDialog.instance()
            start = default_path or str(Path.cwd())
            if kind == "save":
                browser.save(purpose, title, browser_filter(filters), start)
            else:
                browser.open(purpose, title, browser_filter(filters) if kind == "open" else "",
                             False, start)
            self._pending = _Pending(purpose, kind, browser)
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
        if pending is None:
            return None
        if not self.native:
            return self._poll_browser(pending)
        if not pending.dialog.ready(0):
            return None
        self._pending = None
        result = pending.dialog.result()
        if pending.kind == "open":
            result = result[0] if result else ""
        return (pending.purpose, result) if result else None

    def _poll_browser(self, pending: _Pending) -> tuple[str, str] | None:
        """Draws ImFileDialog's window (this frame) and hands back its answer once."""
        browser = pending.dialog
        if not browser.is_done(pending.purpose):
            return None
        self._pending = None
        path = browser.get_result().path() if browser.has_result() else ""
        browser.close()
        return (pending.purpose, path) if path else None
