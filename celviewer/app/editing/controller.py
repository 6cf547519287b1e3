"""The look edits the window makes itself, beside the panels' widgets: the undo history
recorded once a frame has settled, undo and redo, and lights added and removed.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from celviewer.app.editing.undo import Snapshot, restore_snapshot, take_snapshot
from celviewer.options import MAX_LIGHTS, Light

if TYPE_CHECKING:
    from celviewer.app.state import UiState
    from celviewer.app.viewport.input import ViewportView


class EditingController:
    """``view`` is the camera seen through the viewport now: a new positional light is
    placed beside the target, toward the viewer."""

    def __init__(self, state: UiState, view: Callable[[], ViewportView]) -> None:
        self.state = state
        self.view = view

    # --- undo ------------------------------------------------------------------------------------

    def record(self, settled: bool) -> None:
        """Once a frame: an edit is one undo step when no widget and no drag holds it."""
        if settled:
            self.state.history.observe(take_snapshot(self.state.settings))

    def undo(self) -> None:
        self._step(self.state.history.undo, "Undid")

    def redo(self) -> None:
        self._step(self.state.history.redo, "Redid")

    def _step(self, step: Callable[[Snapshot], Snapshot | None], verb: str) -> None:
        history, settings = self.state.history, self.state.settings
        label = history.undo_label if verb == "Undid" else history.redo_label
        snapshot = step(take_snapshot(settings))
        if snapshot is None:
            self.state.messages.info("Nothing to undo" if verb == "Undid" else "Nothing to redo")
            return
        restore_snapshot(settings, snapshot)
        selected = self.state.selected
        if selected is not None and selected >= len(settings.lights):
            self.state.selected = None
        self.state.messages.info(f"{verb} {label}")

    # --- lights ----------------------------------------------------------------------------------

    def add_light(self, kind: str) -> None:
        lights = self.state.settings.lights
        if len(lights) >= MAX_LIGHTS:
            self.state.messages.error(f"A scene holds at most {MAX_LIGHTS} lights.")
            return
        if kind == "point":
            view = self.view()
            position = view.camera.target + view.up * 0.6 - view.forward * 0.6 + view.right * 0.6
            x, y, z = (float(v) for v in position)
            light = Light(kind="point", vector=(x, y, z), radius=1.5)
        else:
            light = Light(kind="directional", vector=(0.45, 0.55, 0.7))
        lights.append(light)
        self.state.selected = len(lights) - 1

    def remove_light(self, index: int) -> None:
        lights = self.state.settings.lights
        if 0 <= index < len(lights):
            del lights[index]
            self.state.viewport_input.forget_light(index)
