"""What the window writes, and when: a screenshot at the end of the frame that asked for it
(after the GUI is drawn, so "include the interface" has it), and a turntable's frames, one per
window frame, until it is encoded on its thread.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import moderngl

from celviewer.app.documents.files import write_failure
from celviewer.app.output.look_export import export_look, save_model
from celviewer.app.output.screenshots import (
    pass_screenshot_files,
    save_pass_screenshots,
    save_screenshot,
    screenshot_pixels,
)
from celviewer.app.output.turntable import start_turntable, step_turntable
from celviewer.core.errors import CelviewerError

if TYPE_CHECKING:
    from celviewer.app.redraw import RedrawScheduler
    from celviewer.app.state import UiState
    from celviewer.core.render.renderer import Renderer

class OutputController:
    """``viewport_pixels`` is the viewport's size in device pixels: a screenshot or
    turntable "at the window's size" has it. ``wake`` asks the window for a frame from any
    thread: a turntable's encoding thread calls it when the file is written (or not)."""

    def __init__(self, ctx: moderngl.Context, wnd: Any, renderer: Renderer, state: UiState,
                 viewport_pixels: Callable[[], tuple[int, int]],
                 wake: Callable[[], None],
                 elapsed: Callable[[], float] = lambda: 0.0) -> None:
        self.ctx = ctx
        self.wnd = wnd
        self.renderer = renderer
        self.state = state
        self.viewport_pixels = viewport_pixels
        self.wake = wake
        #: The seconds the window's UV animation has played (a screenshot shows that moment,
        #: a turntable starts at it).
        self.elapsed = elapsed
        #: A screenshot is taken at the end of this frame (a full one: no moving frame).
        self.screenshot_requested = False

    def request_screenshot(self) -> None:
        self.screenshot_requested = True

    @property
    def turntable_busy(self) -> bool:
        run = self.state.turntable
        return run is not None and run.busy

    def start_turntable(self) -> None:
        if self.state.mesh is not None and not self.turntable_busy:
            size = self.viewport_pixels() if self.state.screenshot_at_window_size else \
                self.state.settings.export.size
            # from the moment on screen: the window's animation clock, not export.time
            start_turntable(self.state, size, self.wake, self.elapsed())

    def cancel_turntable(self) -> None:
        if self.turntable_busy:
            self.state.turntable.cancel()
            self.state.messages.info("Turntable cancelled; nothing was written")

    def export_look(self, target: str) -> None:
        """The Output tab's Export: the look for another program (``export.targets``)."""
        export_look(self.state, target)

    def save_model(self, target: str, path: str, replace: bool = False) -> None:
        """Save as VRM / GLB (``look_export.save_model``)."""
        save_model(self.state, target, path, replace)

    def end_frame(self, previewing: bool) -> None:
        """After the GUI is drawn: the screenshot asked for (always of the full mesh, so not
        while a first picture stands in for it), and the turntable's next frame."""
        if self.screenshot_requested and not previewing:
            self.screenshot_requested = False
            self._take_screenshot()
        step_turntable(self.state, self.renderer)

    def request_frames(self, redraw: RedrawScheduler) -> None:
        """A turntable renders a frame per window frame. Its encoding's end wakes the window
        itself (``wake``): a poll that asked for frames only while the run was busy missed an
        end that came between a frame's look at the run and its request, and the window
        then slept with the run unreported."""
        run = self.state.turntable
        if run is not None and run.status == "rendering":
            redraw.request(0.0)

    def _take_screenshot(self) -> None:
        state = self.state
        mesh, export = state.mesh, state.settings.export
        if export.passes and mesh is not None:
            self._take_pass_screenshots()
            return
        try:
            rgba, transparent = screenshot_pixels(
                self.ctx, self.wnd, self.renderer, state.settings, mesh,
                state.screenshot_at_window_size, self.viewport_pixels(), self.elapsed())
            stem = Path(mesh.name).stem if mesh is not None else "celviewer"
            path = save_screenshot(rgba, export.folder, stem, keep_alpha=transparent)
        except (CelviewerError, moderngl.Error, OSError) as error:
            self._screenshot_failed(error)
            return
        state.last_screenshot = str(path)
        height, width = rgba.shape[:2]
        state.messages.info(f"Saved screenshot {path} ({width}x{height})")

    def _take_pass_screenshots(self) -> None:
        """The render passes the Screenshot section asks for, one file each."""
        state = self.state
        mesh, export = state.mesh, state.settings.export
        assert mesh is not None
        try:
            files = pass_screenshot_files(self.renderer, state.settings,
                                          state.screenshot_at_window_size,
                                          self.viewport_pixels())
            paths = save_pass_screenshots(files, export.folder, Path(mesh.name).stem)
        except (CelviewerError, moderngl.Error, OSError) as error:
            self._screenshot_failed(error)
            return
        state.last_screenshot = str(paths[0])
        state.messages.info(f"Saved {len(paths)} render passes {paths[0].name} .. "
                            f"{paths[-1].name} in {paths[0].parent}")

    def _screenshot_failed(self, error: Exception) -> None:
        """One sentence for a screenshot that failed: the render's error, or why the OS
        refused the file."""
        messages = self.state.messages
        if isinstance(error, OSError):
            folder = self.state.settings.export.folder
            messages.error(f"The screenshot was not saved: {write_failure(folder, error)}")
        else:
            messages.error(f"The screenshot failed: {error}")
