"""The window's Turntable...: frames rendered one per UI frame, so the window stays
responsive, then encoded on a thread; a progress bar and Cancel in the Screenshot section.

The run holds a copy of the settings taken at the start: editing the look meanwhile does
not change the frames already made. It writes ``folder/STEM-turntable-NNNN.EXT`` with the
first free number, atomically, never overwriting.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import moderngl
import numpy as np
from imgui_bundle import imgui

from celviewer.app.documents.files import write_failure
from celviewer.core.errors import CelviewerError
from celviewer.core.files import make_folder, next_free_path
from celviewer.export.jobs import Job
from celviewer.export.plan import output_kind
from celviewer.export.sheet import Variant
from celviewer.export.turntable import MAX_FRAMES
from celviewer.export.writers import encode_animated, encode_video, video_problem, write_bytes
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.app.actions import Actions
    from celviewer.app.state import UiState
    from celviewer.core.meshdata import RenderMesh
    from celviewer.core.render.renderer import Renderer

#: What the format combo offers, as file suffixes.
FORMATS = (".gif", ".png", ".webp", ".mp4", ".webm")
FORMAT_NAMES = ("GIF", "animated PNG", "WebP", "MP4 video", "WebM video")


@dataclass(eq=False)
class TurntableRun:
    """One export in progress: ``step`` renders the next frame; after the last, the file is
    encoded and written on a thread. ``status``: rendering, encoding, done, failed,
    cancelled. ``on_end`` is called from that thread once the status is final: the window
    sleeps between frames, and only a frame after the end reports the file."""

    job: Job
    mesh: RenderMesh
    path: Path
    frames: list[np.ndarray] = field(default_factory=list)
    status: str = "rendering"
    error: str | None = None
    on_end: Callable[[], None] | None = None
    _thread: threading.Thread | None = None
    _cancelled: bool = False

    @classmethod
    def start(cls, settings: Settings, mesh: RenderMesh, size: tuple[int, int], count: int,
              suffix: str, on_end: Callable[[], None] | None = None,
              elapsed: float = 0.0) -> TurntableRun:
        """Raises CelviewerError (or OSError for the folder) when it cannot start.
        ``elapsed``: the seconds the window's clock has added to ``export.time`` (its UV
        animation's moment on screen), where the first frame starts; each frame after it is
        a frame later (``export.jobs.render_frame``)."""
        snapshot = settings.copy()
        snapshot.export.size = size
        snapshot.export.time = float(snapshot.export.time) + float(elapsed)
        folder = make_folder(Path(snapshot.export.folder).expanduser())
        path = next_free_path(folder, f"{Path(mesh.name).stem}-turntable", suffix)
        kind = output_kind(str(path), count)
        job = Job(mesh.name, [Variant("", snapshot)], str(path), kind, count,
                  snapshot.export.fps)
        if kind.kind == "video":
            problem = video_problem(path.name, size)
            if problem is not None:
                raise problem
        return cls(job, mesh, path, on_end=on_end)

    @property
    def count(self) -> int:
        assert self.job.turntable is not None
        return self.job.turntable

    @property
    def progress(self) -> float:
        return len(self.frames) / self.count

    @property
    def busy(self) -> bool:
        return self.status in ("rendering", "encoding")

    def step(self, renderer: Renderer) -> None:
        """Render the next frame (the renderer holds ``mesh``), or start the encoding."""
        from celviewer.export.jobs import render_frame

        if self.status != "rendering":
            return
        # turned and a frame later each, as ``celviewer render --turntable`` draws them
        self.frames.append(render_frame(self.job, renderer, len(self.frames)))
        if len(self.frames) == self.count:
            self.status = "encoding"
            self._thread = threading.Thread(target=self._encode, name="turntable",
                                            daemon=True)
            self._thread.start()

    def _encode(self) -> None:
        try:
            suffix = self.job.kind.suffix
            if self.job.kind.kind == "video":
                data = encode_video(self.frames, suffix, self.job.fps)
            else:
                data = encode_animated(self.frames, suffix, self.job.fps,
                                       keep_alpha=self.job.settings.view.transparent)
            if not self._cancelled:
                write_bytes(self.path, data, overwrite=False)
        except (CelviewerError, OSError, ValueError, RuntimeError) as error:
            self.error = str(error)
            self.status = "failed"
        else:
            self.status = "cancelled" if self._cancelled else "done"
        finally:
            self.frames = []
            if self.on_end is not None:
                self.on_end()

    def cancel(self) -> None:
        """Stop now: no file is written (a write already under way completes)."""
        self._cancelled = True
        if self.status == "rendering":
            self.status = "cancelled"
            self.frames = []

    def wait(self, timeout: float | None = None) -> None:
        if self._thread is not None:
            self._thread.join(timeout)


def start_turntable(state: UiState, size: tuple[int, int],
                    on_end: Callable[[], None] | None = None, elapsed: float = 0.0) -> None:
    """Start a run of the current look on the current mesh; a refusal is a message.
    ``on_end``: called from the encoding thread when the run has ended; ``elapsed``: the
    seconds the window's animation clock shows (the run starts at that moment)."""
    assert state.mesh is not None
    try:
        state.turntable = TurntableRun.start(state.settings, state.mesh, size,
                                             state.turntable_frames, state.turntable_format,
                                             on_end, elapsed)
    except CelviewerError as error:
        state.messages.error(f"The turntable cannot start: {error}")
    except OSError as error:
        state.messages.error(f"The turntable cannot start: "
                             f"{write_failure(state.settings.export.folder, error)}")


def step_turntable(state: UiState, renderer: Renderer) -> None:
    """One frame of a running turntable per window frame; its result when it ends."""
    run: TurntableRun | None = state.turntable
    if run is None:
        return
    if run.status == "rendering":
        if run.mesh is not state.mesh:  # the renderer now holds another mesh
            run.cancel()
            state.messages.error("Turntable cancelled: another mesh was opened")
            return
        try:
            run.step(renderer)
        except (CelviewerError, moderngl.Error) as error:
            run.cancel()
            state.messages.error(f"The turntable failed: {error}")
    elif run.status == "done":
        state.last_screenshot = str(run.path.resolve())
        state.messages.info(f"Saved turntable {run.path.resolve()} ({run.count} frames)")
        state.turntable = None
    elif run.status == "failed":
        state.messages.error(f"The turntable failed: {run.error}")
        state.turntable = None


def draw_turntable(state: UiState, actions: Actions) -> None:
    """The Screenshot section's Turntable...: options, then a progress bar and Cancel."""
    run: TurntableRun | None = state.turntable
    if run is not None and run.busy:
        done = len(run.frames) if run.status == "rendering" else run.count
        label = f"{done}/{run.count} frames" if run.status == "rendering" else "encoding..."
        imgui.progress_bar(done / run.count, imgui.ImVec2(-1, 0), label)
        if imgui.button("Cancel"):
            actions.commands.cancel_turntable()
        return
    if imgui.button("Turntable..."):
        state.turntable_open = not state.turntable_open
    if not state.turntable_open:
        return
    changed, count = imgui.input_int("frames", state.turntable_frames)
    if changed:
        state.turntable_frames = max(2, min(MAX_FRAMES, count))
    index = FORMATS.index(state.turntable_format) if state.turntable_format in FORMATS else 0
    changed, picked = imgui.combo("format", index, list(FORMAT_NAMES))
    if changed:
        state.turntable_format = FORMATS[picked]
    from celviewer.app.panels.option_widgets import slider_option

    problem = slider_option(state.settings, "export.fps", "fps", "%.0f")
    if problem:
        state.messages.error(f"{problem}.")
    imgui.text_disabled(f"{state.turntable_frames} frames at {state.settings.export.fps:g} fps,"
                        " window or chosen size as above")
    if imgui.button("Start turntable"):
        actions.commands.start_turntable()
