"""Mesh loading off the GL thread, so a large file never freezes the window.

Each request is a series of steps (:func:`steps_for`): what the loader is doing now, a huge
mesh's first picture (``core.geometry.cluster``: a clustered copy of a third of the
triangle budget, cheap to make and to draw), the full render mesh, then its simplified copy
for moving frames (``core.geometry.simplify``). Small files run their steps on a daemon
thread; large ones (``process_bytes``, ``process_triangles``) in a child process
(``app.load_process``): Cancel can kill it, the build's peak memory goes back to the system
when it exits, and no long step of the build can hold the GIL the window's frames need
(docs/benchmarks.md, "Window loads", has the measurements). The window polls once per
frame, shows a spinner with the elapsed time meanwhile, and uploads results on the GL
thread; each result wakes it (``notify``). Only the newest request counts: a newer one (or
Cancel) kills the child process of the older one, and a thread's stale result is dropped
when it arrives.
"""

from __future__ import annotations

import itertools
import os
import queue
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from celviewer.app.loading.load_process import ChildLoad
from celviewer.core.cache import ArrayCache, default_cache
from celviewer.core.errors import CelviewerError, first_line, format_error
from celviewer.core.geometry.lines import line_edges
from celviewer.core.geometry.orient import reorient
from celviewer.core.geometry.simplify import (
    COARSE_SHARE,
    TRIANGLE_BUDGET,
    first_picture,
    reduced_mesh,
)
from celviewer.core.io import RenderMesh, SourceMesh, build_render_mesh
from celviewer.core.io.prepared import (
    MeshKey,
    cached_copy,
    cached_mesh,
    claim,
    mesh_key,
    read_source,
    store_mesh,
)
from celviewer.core.userfiles import file_name, os_problem
from celviewer.options import UpAxis

JobKind = Literal["open", "crease", "up"]
#: A step of a job: ("stage", text), ("preview", RenderMesh), ("mesh", RenderMesh),
#: ("reduced", RenderMesh or None), ("coarse", RenderMesh or None) or, from a child process,
#: ("error", sentence).
Step = tuple[str, Any]
#: The simplified copies' steps, and the level each is drawn as (``Renderer.render(reduced=)``).
COPY_LEVELS = {"reduced": 1, "coarse": 2}

#: Files from this size on load in a child process. Below it a process costs more than it
#: saves: starting one and importing numpy and trimesh take about a second, while a file of
#: this size (a binary PLY of about 400k triangles) builds in well under one.
PROCESS_BYTES = 8 * 2 ** 20
#: Rebuilds (crease angle, up axis) of meshes from this many triangles run in a child too.
PROCESS_TRIANGLES = 400_000
_prefixes = itertools.count()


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
    up: UpAxis = "+y"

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
    #: A first picture of a huge mesh (``cluster.clustered_source``); the job goes on and
    #: its full result follows.
    preview: bool = False


def describe_failure(path: str, error: BaseException) -> str:
    """One sentence for the user: the loader's own message, or a fallback naming the file."""
    if isinstance(error, CelviewerError):
        return str(error)
    name = file_name(path)
    if isinstance(error, MemoryError):
        return format_error(name, "is too large to load into memory")
    if isinstance(error, OSError):
        return format_error(name, f"cannot be read ({os_problem(error)})")
    return format_error(name, f"could not be loaded ({first_line(error)})")


def with_default_lines(mesh: RenderMesh | None) -> RenderMesh | None:
    """``mesh`` with the edges of the line type drawn by default (boundary) found here, on
    the loading side: otherwise the first frame finds them on the GL thread (0.5 s at 10M
    triangles) and the window's derived work again, whose end redraws the whole mesh."""
    if mesh is not None:
        line_edges(mesh, "boundary")
    return mesh


def _built(source: SourceMesh, crease_angle: float, budget: int, verb: str,
           kept: tuple[ArrayCache | None, MeshKey | None, str, list[Any]] | None = None
           ) -> Iterator[Step]:
    """The full render mesh, then its copies; with ``kept`` (cache, key, path, inputs), a
    mesh read from a file, all of them are stored in the cache once the window has them."""
    yield "stage", f"{verb} {len(source.faces):,} triangles"
    mesh = with_default_lines(build_render_mesh(source, crease_angle))
    assert mesh is not None
    yield "mesh", mesh
    cache, key, path, inputs = kept or (None, None, "", [])
    claimed = claim(cache, key, path, mesh)
    yield from _copies(mesh, source, crease_angle, budget)
    if claimed and cache is not None and key is not None:
        store_mesh(cache, key.text, mesh, inputs)


def _copies(mesh: RenderMesh, source: SourceMesh, crease_angle: float,
            budget: int) -> Iterator[Step]:
    """Above the budget the simplified copy, and above a third of it a coarser copy, made
    from the first copy where there is one; from a sixth of the budget up, a copy of a third
    of the mesh (what moving frames draw when the mesh's own are slower than the window's
    goal: a textured, multi-material 95k-triangle asset moves at 0.6x the cost). Kept in the
    cache with a mesh read from a file."""
    cache = default_cache() if mesh.cache_key is not None else None
    coarse = max(budget // COARSE_SHARE, 1)

    def copy_of(source: SourceMesh, kind: str, triangles: int) -> RenderMesh | None:
        return cached_copy(cache, mesh, kind, triangles, lambda: with_default_lines(
            reduced_mesh(source, crease_angle, triangles)))

    try:
        if len(source.faces) > budget:
            copy = copy_of(source, "reduced", budget)
            yield "reduced", copy
            source = copy.source if copy is not None else source
        if len(source.faces) > coarse:
            yield "coarse", copy_of(source, "coarse", coarse)
        elif len(source.faces) >= coarse // 2:
            yield "coarse", copy_of(source, "coarse", len(source.faces) // COARSE_SHARE)
    except (MemoryError, ValueError, RuntimeError):
        pass  # moving frames then draw the finest mesh there is


def open_steps(path: str, texture: str | None, crease_angle: float, up: str,
               budget: int) -> Iterator[Step]:
    yield "stage", "reading the file"
    cache = default_cache()
    key = mesh_key(path, texture, crease_angle, up) if cache is not None else None
    found = cached_mesh(cache, key.text, path) if cache is not None and key is not None \
        else None
    if found is not None:  # opened before: nothing to read or build
        yield "mesh", found
        yield from _copies(found, found.source, crease_angle, budget)
        return
    source, inputs = read_source(path, texture, up)
    first = first_picture(source, budget)
    if first is not None:  # drawn while the full build runs (outlines follow with it)
        yield "preview", first
    yield from _built(source, crease_angle, budget, "building", (cache, key, path, inputs))


def rebuild_steps(source: SourceMesh, crease_angle: float, budget: int) -> Iterator[Step]:
    yield from _built(source, crease_angle, budget, "building")


def reorient_steps(source: SourceMesh, from_up: str, to_up: str, crease_angle: float,
                   budget: int) -> Iterator[Step]:
    yield "stage", f"turning {len(source.faces):,} triangles"
    yield from _built(reorient(source, from_up, to_up), crease_angle, budget, "building")


def budget_from_environment() -> int:
    """``CELVIEWER_TRIANGLE_BUDGET`` (tests lower it), else ``simplify.TRIANGLE_BUDGET``."""
    text = os.environ.get("CELVIEWER_TRIANGLE_BUDGET")
    try:
        return int(text) if text else TRIANGLE_BUDGET
    except ValueError:
        raise CelviewerError(f"CELVIEWER_TRIANGLE_BUDGET: {text!r} is not a whole number.") \
            from None


def steps_for(kind: JobKind, *arguments: Any) -> Iterator[Step]:
    """The steps of a job, by kind (how a child process is told what to do)."""
    steps: dict[JobKind, Callable[..., Iterator[Step]]] = {
        "open": open_steps, "crease": rebuild_steps, "up": reorient_steps}
    return steps[kind](*arguments)


def _new_child() -> ChildLoad:
    return ChildLoad(f"celviewer-load-{os.getpid()}-{next(_prefixes)}-")


class MeshLoader:
    """Runs each request on a daemon thread of its own (which, for large meshes, waits on a
    child process); :meth:`poll` hands back the newest request's result exactly once."""

    def __init__(self, notify: Callable[[], None] | None = None,
                 triangle_budget: int = TRIANGLE_BUDGET, process_bytes: int = PROCESS_BYTES,
                 process_triangles: int = PROCESS_TRIANGLES, spare: bool = False) -> None:
        #: Meshes above this many triangles also get a simplified copy of about this many.
        self.triangle_budget = triangle_budget
        self.process_bytes, self.process_triangles = process_bytes, process_triangles
        #: Called from the worker thread when a result (or a reduced copy) is ready, so an
        #: idle window wakes for it (``RedrawScheduler.request``).
        self._notify = notify or (lambda: None)
        #: (job number, simplified copy, level) of the newest job, made after its full mesh.
        self._reduced: queue.Queue[tuple[int, RenderMesh, int]] = queue.Queue()
        self._results: queue.Queue[LoadResult] = queue.Queue()
        self._counter = 0
        self.job: LoadJob | None = None
        #: What the current job is doing ("reading the file", "building 10,000,000
        #: triangles"), set by the worker, shown next to the spinner.
        self.stage = ""
        self._lock = threading.Lock()
        self._child: ChildLoad | None = None
        #: With ``spare``, once a child process has loaded a file another is kept started (its
        #: imports done, about a second), so the next large file does not wait for Python to
        #: start. Not before: most windows never open a large file, and a viewer's first load
        #: starts its child while the window itself is still starting.
        self._keep_spare = spare
        self._spare: ChildLoad | None = None
        #: A full result waiting for :meth:`poll`'s ``prepare``.
        self._held: LoadResult | None = None

    def open(self, path: str, texture: str | None, crease_angle: float,
             up: UpAxis = "+y") -> LoadJob:
        """Start reading ``path`` (with an optional texture) and building it, turned so
        its ``up`` axis is +Y."""
        try:
            large = os.stat(path).st_size >= self.process_bytes
        except (OSError, ValueError):
            large = False  # the thread's read says what is wrong with it
        arguments = (path, texture, crease_angle, up, self.triangle_budget)
        return self._start("open", path, texture, crease_angle, up, arguments, large)

    def rebuild(self, source: SourceMesh, crease_angle: float, up: UpAxis = "+y") -> LoadJob:
        """Start rebuilding normals with a new crease angle, without rereading the file;
        ``up`` is the axis ``source`` is already turned for."""
        return self._start("crease", source.path, None, crease_angle, up,
                           (source, crease_angle, self.triangle_budget),
                           len(source.faces) >= self.process_triangles)

    def reorient(self, source: SourceMesh, from_up: UpAxis, to_up: UpAxis,
                 crease_angle: float) -> LoadJob:
        """Start turning ``source`` (turned for ``from_up``) for ``to_up`` instead."""
        return self._start("up", source.path, None, crease_angle, to_up,
                           (source, from_up, to_up, crease_angle, self.triangle_budget),
                           len(source.faces) >= self.process_triangles)

    def _start(self, kind: JobKind, path: str, texture: str | None, crease_angle: float,
               up: UpAxis, arguments: tuple[Any, ...], in_process: bool) -> LoadJob:
        self._counter += 1
        job = LoadJob(self._counter, kind, path, texture, crease_angle, time.monotonic(), up)
        self._stop_child()  # an older job's result would be dropped anyway
        self.job = job
        self.stage = "starting"
        run = self._run_in_child if in_process else self._run_here
        threading.Thread(target=run, args=(job, arguments), name=f"mesh-load-{job.number}",
                         daemon=True).start()
        return job

    def _run_here(self, job: LoadJob, arguments: tuple) -> None:
        try:
            for step in steps_for(job.kind, *arguments):
                self._deliver(job, step)
        except Exception as error:  # every failure becomes a sentence in the window
            self._deliver(job, ("error", describe_failure(job.path, error)))

    def _start_spare(self) -> None:
        with self._lock:
            if self._keep_spare and self._spare is None:
                self._spare = _new_child()

    def _run_in_child(self, job: LoadJob, arguments: tuple) -> None:
        with self._lock:
            child, self._spare = self._spare, None
        if child is None or child.exit_code is not None:
            child = _new_child()
        with self._lock:
            if self.job is job:
                self._child = child
            else:  # cancelled or replaced while the child started
                child.kill()
        finished = False
        try:
            for step in child.messages((job.kind, job.path, arguments)):
                finished = finished or step[0] in ("error", "mesh")
                self._deliver(job, step)
        except Exception as error:  # a message that does not unpickle, memory
            if not finished:
                self._deliver(job, ("error", describe_failure(job.path, error)))
            finished = True
        with self._lock:
            if self._child is child:
                self._child = None
        if not finished and not child.killed:
            code = child.exit_code
            how = f"signal {-code}" if code is not None and code < 0 else f"code {code}"
            problem = "is too large to load into memory (its loading process was stopped)" \
                if code == -9 else f"could not be loaded (its loading process ended with {how})"
            self._deliver(job, ("error", format_error(file_name(job.path), problem)))
        self._start_spare()  # for the next large file

    def _stop_child(self) -> None:
        with self._lock:
            child, self._child = self._child, None
        if child is not None:
            child.kill()

    def _deliver(self, job: LoadJob, step: Step) -> None:
        kind, value = step
        if kind == "stage":
            self._set_stage(job, value)
            return
        if kind in COPY_LEVELS:
            if value is not None:
                self._reduced.put((job.number, value, COPY_LEVELS[kind]))
        elif kind == "error":
            self._results.put(LoadResult(job, None, value))
        else:
            self._results.put(LoadResult(job, value, None, preview=kind == "preview"))
        self._notify()

    def _set_stage(self, job: LoadJob, stage: str) -> None:
        if self.job is not None and self.job.number == job.number:
            self.stage = stage

    def poll_reduced(self) -> tuple[int, RenderMesh, int] | None:
        """(job number, copy, level) of a finished simplified copy, once (not before its
        job's full mesh is handed over); level 1 is the first copy, 2 the coarser one."""
        if self._held is not None:
            return None
        try:
            return self._reduced.get_nowait()
        except queue.Empty:
            return None

    @property
    def busy(self) -> bool:
        return self.job is not None

    def cancel(self) -> LoadJob | None:
        """Stop the current job (the loading overlay's Cancel): the window keeps the mesh it
        shows. A child process is killed; a thread cannot be stopped from outside, but it only
        runs small files and every read it makes is bounded (regular files only, sizes
        checked first), so it ends on its own and its result is dropped. Returns the
        cancelled job."""
        job, self.job = self.job, None
        self.stage = ""
        self._stop_child()
        return job

    def shutdown(self) -> None:
        """Kill a child process still loading, and the spare (the window is closing)."""
        self.job, self._keep_spare = None, False
        self._stop_child()
        with self._lock:
            spare, self._spare = self._spare, None
        if spare is not None:
            spare.kill()
            spare.close()

    def poll(self, prepare: Callable[[LoadResult | None], bool] | None = None
             ) -> LoadResult | None:
        """The current job's result once it is done; stale results are discarded.

        With ``prepare``, a full mesh is held back (the job stays busy, Cancel still works)
        until ``prepare(result)``, called once per poll, returns True: the window's upload
        spread over frames (``uploads.py``). A held result that goes stale (cancelled,
        replaced) is dropped with ``prepare(None)``."""
        held = self._held
        if held is not None:
            if self.job is None or held.job.number != self.job.number:
                self._held = None
                if prepare is not None:
                    prepare(None)
            elif prepare is None or prepare(held):
                self._held, self.job = None, None
                return held
            else:
                return None
        while True:
            try:
                result = self._results.get_nowait()
            except queue.Empty:
                return None
            if self.job is not None and result.job.number == self.job.number:
                if result.preview:
                    return result
                if prepare is not None and result.mesh is not None and not prepare(result):
                    self._held = result
                    return None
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
