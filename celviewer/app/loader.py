"""Mesh loading off the GL thread, so a large file never freezes the window.

A worker thread reads and builds the mesh (pure numpy); the window polls once
per frame, shows a spinner with the elapsed time meanwhile, and uploads the
result on the GL thread. After a mesh above the triangle budget is handed over,
the same thread makes its simplified copy for moving frames
(``core.geometry.simplify``); each result wakes the window (``notify``).
Only the newest request counts: opening another file while one is loading makes the
older result be dropped when it arrives.
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from celviewer.core.errors import CelviewerError, first_line
from celviewer.core.geometry.orient import orient, reorient
from celviewer.core.geometry.simplify import TRIANGLE_BUDGET, preview_mesh, reduced_mesh
from celviewer.core.io import RenderMesh, SourceMesh, build_render_mesh, read_mesh

JobKind = Literal["open", "crease", "up"]


@dataclass(frozen=True)
class LoadJob:
    """What is being loaded: ``open`` reads a file, ``crease`` rebuilds normals
    from the mesh already read, ``up`` turns it for another up axis. ``up`` is the up axis
    the result is turned for (``core.geometry.orient``)."""

    number: int
    kind: JobKind
    path: str
    texture: str | None
    crease_angle: float
    started: float
    up: str = "+y"

    @property
    def name(self) -> str:
        return Path(self.path).name

    @property
    def elapsed(self) -> float:
        return time.monotonic() - self.started


@dataclass(frozen=True)
class LoadResult:
    job: LoadJob
    mesh: RenderMesh | None
    error: str | None
    #: A first picture of a huge mesh (``simplify.preview_mesh``); the job goes on and
    #: its full result follows.
    preview: bool = False


def describe_failure(path: str, error: BaseException) -> str:
    """One sentence for the user: the loader's own message, or a fallback naming the file."""
    if isinstance(error, CelviewerError):
        return str(error)
    if isinstance(error, MemoryError):
        return f"{Path(path).name}: is too large to load into memory."
    detail = first_line(error)
    return f"{Path(path).name}: could not be loaded ({detail})."


class MeshLoader:
    """Runs each request on a daemon thread of its own; :meth:`poll` hands back the
    newest request's result exactly once."""

    def __init__(self, notify: Callable[[], None] | None = None,
                 triangle_budget: int = TRIANGLE_BUDGET) -> None:
        #: Meshes above this many triangles also get a simplified copy of about this many.
        self.triangle_budget = triangle_budget
        #: Called from the worker thread when a result (or a reduced copy) is ready, so an
        #: idle window wakes for it (``RedrawScheduler.request``).
        self._notify = notify or (lambda: None)
        #: (job number, simplified copy) of the newest job, made after its full mesh.
        self._reduced: queue.Queue[tuple[int, RenderMesh | None]] = queue.Queue()
        self._results: queue.Queue[LoadResult] = queue.Queue()
        self._counter = 0
        self.job: LoadJob | None = None
        #: What the current job is doing ("reading the file", "building 10,000,000
        #: triangles"), set by the worker thread, shown next to the spinner.
        self.stage = ""

    def open(self, path: str, texture: str | None, crease_angle: float,
             up: str = "+y") -> LoadJob:
        """Start reading ``path`` (with an optional texture) and building it, turned so
        its ``up`` axis is +Y."""

        def work(job: LoadJob) -> RenderMesh:
            self._set_stage(job, "reading the file")
            source = orient(read_mesh(path, texture), up)
            if len(source.faces) > self.triangle_budget:
                # a huge mesh: show it from the parsed arrays while the full build runs
                self._results.put(LoadResult(job, preview_mesh(source), None, preview=True))
                self._notify()
            self._set_stage(job, f"building {len(source.faces):,} triangles")
            return build_render_mesh(source, crease_angle)

        return self._start("open", path, texture, crease_angle, work, up)

    def rebuild(self, source: SourceMesh, crease_angle: float, up: str = "+y") -> LoadJob:
        """Start rebuilding normals with a new crease angle, without rereading the file;
        ``up`` is the axis ``source`` is already turned for."""

        def work(job: LoadJob) -> RenderMesh:
            self._set_stage(job, f"building {len(source.faces):,} triangles")
            return build_render_mesh(source, crease_angle)

        return self._start("crease", source.path, None, crease_angle, work, up)

    def reorient(self, source: SourceMesh, from_up: str, to_up: str,
                 crease_angle: float) -> LoadJob:
        """Start turning ``source`` (turned for ``from_up``) for ``to_up`` instead."""

        def work(job: LoadJob) -> RenderMesh:
            self._set_stage(job, f"turning {len(source.faces):,} triangles")
            return build_render_mesh(reorient(source, from_up, to_up), crease_angle)

        return self._start("up", source.path, None, crease_angle, work, to_up)

    def _set_stage(self, job: LoadJob, stage: str) -> None:
        if self.job is not None and self.job.number == job.number:
            self.stage = stage

    def _start(self, kind: JobKind, path: str, texture: str | None, crease_angle: float,
               work: Callable[[LoadJob], RenderMesh], up: str) -> LoadJob:
        self._counter += 1
        job = LoadJob(self._counter, kind, path, texture, crease_angle, time.monotonic(), up)
        self.job = job
        self.stage = "starting"

        def run() -> None:
            try:
                result = LoadResult(job, work(job), None)
            except Exception as error:  # every failure becomes a sentence in the window
                result = LoadResult(job, None, describe_failure(path, error))
            self._results.put(result)
            self._notify()
            if result.mesh is not None:
                self._make_reduced(job, result.mesh)

        threading.Thread(target=run, name=f"mesh-load-{job.number}", daemon=True).start()
        return job

    def _make_reduced(self, job: LoadJob, mesh: RenderMesh) -> None:
        """After the full mesh is handed over, the simplified copy for moving frames
        (only for meshes above the triangle budget)."""
        try:
            copy = reduced_mesh(mesh.source, job.crease_angle, self.triangle_budget)
        except (MemoryError, ValueError, RuntimeError):
            copy = None  # moving frames then draw the full mesh
        if copy is not None:
            self._reduced.put((job.number, copy))
            self._notify()

    def poll_reduced(self) -> tuple[int, RenderMesh] | None:
        """(job number, copy) of a finished simplified copy, once."""
        try:
            number, copy = self._reduced.get_nowait()
        except queue.Empty:
            return None
        return None if copy is None else (number, copy)

    @property
    def busy(self) -> bool:
        return self.job is not None

    def poll(self) -> LoadResult | None:
        """The current job's result once it is done; stale results are discarded."""
        while True:
            try:
                result = self._results.get_nowait()
            except queue.Empty:
                return None
            if self.job is not None and result.job.number == self.job.number:
                if not result.preview:
                    self.job = None
                return result


def opened_summary(mesh: RenderMesh, mode: str) -> str:
    """The toast after a mesh opened: its size, its texture, or why textured mode is cel."""
    summary = f"Opened {mesh.name}: {mesh.triangle_count:,} triangles"
    if mesh.texture is not None and mesh.source.texture_name:
        summary += f", texture {Path(mesh.source.texture_name).name}"
    elif mode == "textured":
        summary += ". It has no texture, so it is drawn cel-shaded; attach one in the File " \
            "section."
    return summary
