"""The window's test probe: a frame observer the window tests read.

With ``CELVIEWER_TEST_STATE=FILE`` set, the window calls :meth:`TestProbe.frame_drawn`
after every frame, and the probe writes a small JSON of what the tests check
there: mesh, selection, last error, last screenshot, where the gizmo handles and
ramp bars are on screen, and how many frames ended with an OpenGL error. Window
tests then drive the real window with real input and check real pixels without
OCR. Without the variable no probe exists and the window pays nothing.
"""

from __future__ import annotations

import faulthandler
import json
import os
import signal
import time
from typing import TYPE_CHECKING, Any, Protocol

from celviewer.app.state import UiState
from celviewer.app.viewport.input import DragMode, light_handles
from celviewer.core.files import atomic_write_chunks
from celviewer.options import to_dict

if TYPE_CHECKING:
    from celviewer.app.loading.controller import LoadingController
    from celviewer.app.viewport.controller import ViewportController
    from celviewer.app.viewport.scene import SceneView

ENVIRONMENT_VARIABLE = "CELVIEWER_TEST_STATE"
#: With the probe, every window frame that draws the scene takes at least this many more
#: milliseconds (a slow machine on purpose: the window tests of input under slow frames).
SLOW_FRAME_VARIABLE = "CELVIEWER_TEST_FRAME_MS"


class Observed(Protocol):
    """What the probe reads of the window."""

    state: UiState
    ctx: Any
    wnd: Any
    platform: Any
    frames: int
    dialogs: Any
    renderer: Any
    #: ``cache``: the kept GUI beside the viewport (``regions_drawn``), None when off.
    imgui_renderer: Any
    #: The viewport's rectangle (``rect``) and the camera seen through it (``view()``).
    viewport: ViewportController
    #: ``drawn_triangles``: what the last scene render drew (the simplified copy's while
    #: moving).
    scene: SceneView
    #: ``previewing``: a huge mesh's first picture is shown while its full build runs;
    #: ``loaded_at``: ``time.perf_counter()`` when the window last took in a load's result
    #: (after the upload).
    loading: LoadingController


class TestProbe:
    """Writes the window's state to ``path`` whenever it changed since the last frame."""

    __test__ = False  # not a pytest test class, whatever its name

    def __init__(self, path: str) -> None:
        self.path = path
        self._written = ""
        self._last: dict[str, Any] | None = None
        #: OpenGL's error flag is read after every frame, only while a probe exists.
        self.gl_errors = 0
        self.last_gl_error: str | None = None
        self.load_gaps = LoadFrameGaps()
        self.frame_seconds = float(os.environ.get(SLOW_FRAME_VARIABLE) or 0.0) / 1000.0

    def slow_down(self) -> None:
        """A scene frame's extra time (``CELVIEWER_TEST_FRAME_MS``)."""
        if self.frame_seconds > 0.0:
            time.sleep(self.frame_seconds)

    @classmethod
    def from_environment(cls) -> TestProbe | None:
        """The probe, if the variable asks for one. A window under test also prints every
        thread's stack on ``SIGUSR1`` (to stderr, the test's log), so a test that saw the
        window stop drawing can say where it stands."""
        path = os.environ.get(ENVIRONMENT_VARIABLE) or None
        if not path:
            return None
        if hasattr(signal, "SIGUSR1"):
            faulthandler.register(signal.SIGUSR1, all_threads=True)
        return cls(path)

    def frame_drawn(self, window: Observed) -> None:
        self.load_gaps.frame_drawn(window)
        error = window.ctx.error  # one glGetError per frame
        if error != "GL_NO_ERROR":
            self.gl_errors += 1
            self.last_gl_error = error
        self._last = {**self.snapshot(window), "idle": False}
        self._write(self._last)

    def waiting(self, idle: bool) -> None:
        """The loop goes to wait for the next frame; ``idle``: none is due, only an event
        will bring one. Said in the state (the last frame's, marked idle), so that a test
        waits for the window to have gone idle instead of sleeping."""
        if idle and self._last is not None and not self._last["idle"]:
            self._last = {**self._last, "idle": True}
            self._write(self._last)

    def _write(self, snapshot: dict[str, Any]) -> None:
        text = json.dumps(snapshot)
        if text != self._written:
            # whole for the reader, never fsynced: an fsync a frame cost the window 13-25 ms
            # of each frame the tests and the bench measure, on a busy disk
            atomic_write_chunks(self.path, [text.encode("utf-8")], durable=False)
            self._written = text

    def snapshot(self, window: Observed) -> dict[str, Any]:
        state = window.state
        settings = state.settings
        view = window.viewport.view()
        viewport = window.viewport.rect
        handles = [[h.light, h.part, h.pixel[0] + viewport.x, h.pixel[1] + viewport.y]
                   for h in light_handles(settings.lights, view, state.selected)]
        drag = state.viewport_input.drag_mode
        return {
            "frame": window.frames,
            "window": list(window.wnd.size),
            "viewport": [viewport.x, viewport.y, viewport.width, viewport.height],
            "mesh": state.mesh.name if state.mesh is not None else None,
            "mesh_path": settings.mesh.path,
            "loading": state.loader.busy,
            "loading_stage": state.loader.stage if state.loader.busy else None,
            "last_error": state.messages.last_error,
            "messages": [message.text for message in state.messages.visible()],
            "recent": list(state.recent.paths),
            "native_dialogs": state.native_dialogs,
            "file_dialog_open": window.dialogs.busy,
            "typing": window.platform.wants_text,
            "open_field": state.fields.open.text,
            "last_screenshot": state.last_screenshot,
            "turntable": getattr(state.turntable, "status", None),
            "compare": state.compare_mode if state.compare_saved is not None else None,
            "selected_light": state.selected,
            "dragging": drag.value if isinstance(drag, DragMode) else None,
            "light_handles": handles,
            "ramp_bars": list(state.ramp_editor.bars_rect),
            "cancel_load": list(state.cancel_load_rect) if state.loader.busy else None,
            "tabs": {name: list(rect) for name, rect in state.tab_rects.items()},
            "light_rects": {name: list(rect) for name, rect in state.light_rects.items()},
            "material_rects": {name: list(rect)
                               for name, rect in state.material_rects.items()},
            "last_export": state.last_export,
            "shown_tab": state.shown_tab,
            "picked_material": state.picked_material,
            "show_gizmos": state.show_gizmos,
            "path_fields": {name: {"text": field.text,
                                   "rects": {part: list(rect)
                                             for part, rect in field.rects.items()}}
                            for name, field in vars(state.fields).items()},
            "ramp_stops": list(state.ramp_editor.stop_strip.rect),
            "frame_ms": round(state.frame_ms, 2),
            "reduced_frame": state.reduced_frame,
            "drawn_triangles": window.scene.drawn_triangles,
            # a light drag's frames: laid kept lines, relit kept surfaces (kept_lines.py)
            "kept_layers": window.scene.kept_lines.layers_drawn,
            "relit_frames": window.scene.kept_lines.frames_relit,
            "not_relit": window.scene.kept_lines.not_relit,
            "animating": window.scene.animation.playing,
            "animation_seconds": round(window.scene.animation.elapsed, 3),
            "previewing": window.loading.previewing,
            "shown_up": window.loading.shown_up,
            "reduced_triangles": _triangles(window.renderer.reduced_mesh),
            "coarse_triangles": _triangles(window.renderer.coarse_mesh),
            "load_frame_gap_ms": round(1000 * self.load_gaps.longest, 1),
            "load_frames": self.load_gaps.frames,
            "first_full_frame_ms": (round(1000 * self.load_gaps.full_frame, 1)
                                    if self.load_gaps.full_frame is not None else None),
            "gl_errors": self.gl_errors,
            "last_gl_error": self.last_gl_error,
            "reduced_resolution_frames": window.scene.reduced.frames,
            "gui_regions_drawn": (dict(window.imgui_renderer.cache.regions_drawn)
                                  if window.imgui_renderer.cache is not None else None),
            "settings": to_dict(settings),
        }


class LoadFrameGaps:
    """The longest time between two UI frames while the current load runs (issue 16).

    A gap runs from the end of a frame that ended with the loader busy to the end of the
    next frame; for the frame that takes in the full mesh it ends when the mesh is in (the
    upload included), and that frame's own drawing of the full mesh is ``full_frame``: the
    cost of a still frame of the mesh, not of loading it."""

    def __init__(self) -> None:
        self.longest, self.frames = 0.0, 0
        self.full_frame: float | None = None
        self._job: int | None = None
        self._busy_end: float | None = None

    def frame_drawn(self, window: Observed) -> None:
        now, loader = time.perf_counter(), window.state.loader
        if loader.job is not None and loader.job.number != self._job:
            self._job, self.longest, self.frames, self.full_frame = loader.job.number, 0.0, 0, None
        if self._busy_end is not None:
            end = now
            loaded_at = window.loading.loaded_at
            if not loader.busy and loaded_at > self._busy_end:
                end, self.full_frame = loaded_at, now - loaded_at
            self.longest = max(self.longest, end - self._busy_end)
            self.frames += 1
        self._busy_end = now if loader.busy else None


def _triangles(mesh: Any) -> int | None:
    return mesh.triangle_count if mesh is not None else None
