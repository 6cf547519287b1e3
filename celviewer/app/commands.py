"""What actions and panels may ask of the window beyond editing the shared state.

A protocol, so that the action table and the panels name the window's
operations without importing the window (the window implements it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from celviewer.core.io.opening import Opening


class Commands(Protocol):
    def aspect(self) -> float:
        """The viewport's width over its height."""
        ...

    def open_mesh(self, path: str, texture: str | None = None, *, remember: bool = True,
                  keep_view: bool = False, opening: Opening | None = None) -> None:
        """Load a mesh; unless ``keep_view``, it arrives in the first view, framed, lit by
        the key light and in the look its file gives (``core.io.opening``; ``opening``:
        that one, from the camera)."""
        ...
    def attach_texture(self, texture: str) -> None: ...
    def set_crease_angle(self, angle: float) -> None: ...
    def add_light(self, kind: str) -> None: ...
    def remove_light(self, index: int) -> None: ...
    def browse(self, purpose: str) -> None:
        """Open the native file dialog for ``purpose`` (``"mesh"``, ``"session_load"``...)."""
        ...

    def undo(self) -> None: ...
    def redo(self) -> None: ...
    def request_screenshot(self) -> None: ...
    def start_turntable(self) -> None:
        """Begin the Turntable... export (frames rendered between UI frames)."""
        ...

    def cancel_turntable(self) -> None: ...
    def export_look(self, target: str) -> None:
        """Write the look for another program (a row of ``export.targets.TARGETS``)."""
        ...

    def save_model(self, target: str, path: str, replace: bool = False) -> None:
        """Save as VRM (``target`` "vrm") or GLB ("gltf"): the shown file with its edited
        materials, at ``path``; over a file that is there only with ``replace`` (the save
        dialog asked the user)."""
        ...

    def quit(self) -> None: ...
