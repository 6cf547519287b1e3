"""What a Dask worker runs for a batch: a task of several meshes (``render_chunk``, one result
per mesh), or one frame of one mesh's turntable (``render_task``).

Imported on the workers (celviewer must be installed there, at the client's version: each task
checks). An OpenGL context belongs to the thread that made it, so each thread that draws keeps
one context for every task it runs (``_Drawing``); a frame task also finds its mesh already
loaded there when the previous frame was of the same mesh. Dask runs a worker's tasks on the
same few threads for the worker's life, so a task draws on its own thread.

Dask cannot stop a running task. With ``--task-timeout`` the task thread therefore hands the
render to a thread that owns the drawing (``_GLThread``) and waits for it with the timeout;
past it (each mesh of a task has its own), the task fails with ``TaskTimedOut``, which
carries the results of the task's meshes drawn before, and the worker process leaves
(``_leave_after_reporting``): it first pauses, so the scheduler sends it nothing more, then
waits for its report of the failure to be sent, then exits, and its nanny starts a fresh
worker. A failed task's exception is kept by the scheduler, not by the worker, so it survives
the exit and the mesh is not tried again.
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import os
import signal
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from queue import SimpleQueue
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

from celviewer import __version__
from celviewer.core.errors import CelviewerError
from celviewer.core.image import ExistsError
from celviewer.export import testhooks
from celviewer.export.batch import error_sentence
from celviewer.export.jobs import (
    Job,
    JobResult,
    Sink,
    open_variants,
    png_bytes,
    prepared_renderer,
    render_frame,
    run_job,
)
from celviewer.export.writers import write_bytes

if TYPE_CHECKING:
    import moderngl

    from celviewer.core.render.renderer import Renderer

T = TypeVar("T")

#: The exit status of a worker process that left after a task ran past its time.
EXIT_TIMED_OUT = 75


class TaskTimedOut(Exception):
    """A mesh (or frame) ran past ``--task-timeout``; its worker process was replaced.
    ``finished`` holds the outputs of the meshes its task drew before it."""

    def __init__(self, mesh: str, seconds: float, worker: str = "",
                 finished: list[TaskOutput] | None = None) -> None:
        super().__init__(mesh, seconds, worker, finished)
        self.mesh, self.seconds, self.worker = mesh, seconds, worker
        self.finished = finished or []

    def __str__(self) -> str:
        return (f"{os.path.basename(self.mesh)}: took longer than --task-timeout "
                f"{self.seconds:g} s, so it was abandoned (its worker process was restarted).")


@dataclass(frozen=True)
class TaskOptions:
    return_bytes: bool
    timeout: float | None
    version: str
    #: Names the job across its frame tasks, for the mesh kept loaded between them.
    job_key: str


@dataclass
class TaskOutput:
    result: JobResult
    #: ``--dask-return-bytes``: the finished files, by their index in ``job.outputs()``.
    files: dict[int, bytes] = field(default_factory=dict)
    #: A frame of an animated turntable, which the client encodes with the others.
    frame: np.ndarray | None = None


def dask_setup(worker: Any) -> None:
    """Dask's preload hook, for the workers of a local cluster (``--dask local:N``): they are in
    the command's process group, so Ctrl-C in the terminal (or SIGTERM to the group) reaches
    them too. As a ``--jobs`` worker does, they ignore both and the command stops them."""
    if threading.current_thread() is threading.main_thread():
        for number in (signal.SIGINT, signal.SIGTERM):
            signal.signal(number, signal.SIG_IGN)


def worker_version() -> str:
    """The celviewer version a worker runs (``Client.run`` asks every worker)."""
    return __version__


def render_task(job: Job, frame: int | None, options: TaskOptions) -> TaskOutput:
    """The Dask task of one mesh: ``job`` (paths absolute, as the workers see them), or one
    ``frame`` of its turntable."""
    return _render_each([(job, frame)], options)[0]


def render_chunk(jobs: list[Job], options: TaskOptions) -> list[TaskOutput]:
    """The Dask task of several meshes, drawn one after another: an output per job, in
    order. Dask's cost per task (tens of ms of CPU between the scheduler, the client and the
    worker) is then paid once for the lot, where a small mesh's render takes about as long."""
    return _render_each([(job, None) for job in jobs], options)


def _render_each(work: list[tuple[Job, int | None]], options: TaskOptions) -> list[TaskOutput]:
    worker = _dask_worker()
    address = getattr(worker, "address", "")
    if options.version != __version__:
        return [TaskOutput(JobResult(job.mesh, worker=address, error=(
            f"the Dask worker {address} runs celviewer {__version__}, this command "
            f"{options.version}; install the same version on every worker.")))
            for job, _ in work]
    outputs: list[TaskOutput] = []
    for job, frame in work:
        if options.timeout is None:  # drawn here: no hand-off to another thread and back
            output = _render(_drawing(), job, frame, options)
        else:
            gl = _gl_thread()
            try:
                output = gl.run(functools.partial(_render, gl.drawing, job, frame, options),
                                options.timeout)
            except _Overdue:
                if worker is not None:
                    from distributed.worker import thread_state

                    _leave_after_reporting(worker, getattr(thread_state, "key", None))
                raise TaskTimedOut(job.mesh, options.timeout, address, outputs) from None
        output.result.worker = address
        outputs.append(output)
    return outputs


def _render(gl: _Drawing, job: Job, frame: int | None, options: TaskOptions) -> TaskOutput:
    testhooks.plant(job.mesh)
    started = time.perf_counter()
    output = TaskOutput(JobResult(job.mesh))
    outputs = job.outputs()
    sink = _collecting_sink(outputs, output.files) if options.return_bytes else _shared_sink(job)
    try:
        if frame is None:
            output.result = run_job(job, gl.context(), sink=sink)
        else:
            renderer, output.result = gl.renderer_for(job, options.job_key)
            image = render_frame(job, renderer, frame)
            if job.kind.kind == "frames":
                sink(outputs[frame], png_bytes(job, image))
                output.result.written = [outputs[frame]]
            else:
                output.frame = image
    except (CelviewerError, OSError, ValueError, RuntimeError) as error:
        output.result = JobResult(job.mesh, error=error_sentence(job, error))
    if options.return_bytes:
        output.result.written = []  # the client writes them
    output.result.seconds = time.perf_counter() - started
    return output


def _collecting_sink(outputs: list[Path], files: dict[int, bytes]) -> Sink:
    index = {path: k for k, path in enumerate(outputs)}

    def collect(path: Path, data: bytes) -> None:
        files[index[path]] = data

    return collect


def _shared_sink(job: Job) -> Sink:
    """Write on the shared filesystem. A task the scheduler runs again (its worker died before
    the client collected the result) finds the file it wrote the first time: the same bytes
    there are a success, not an existing file to refuse."""
    def write(path: Path, data: bytes) -> None:
        try:
            write_bytes(path, data, overwrite=job.force)
        except ExistsError:
            with contextlib.suppress(OSError):
                if path.stat().st_size == len(data) and path.read_bytes() == data:
                    return
            raise

    return write


class _Overdue(Exception):
    pass


class _Drawing:
    """One thread's OpenGL context, made on its first use and kept for the life of the worker
    process, and the renderer of the last mesh it drew frames of. Used only on that thread."""

    def __init__(self) -> None:
        self._context: moderngl.Context | None = None
        self._kept: tuple[str, Renderer | None, JobResult | BaseException] | None = None

    def context(self) -> moderngl.Context:
        if self._context is None:
            from celviewer.core.render.offscreen import create_context

            self._context = create_context()
        return self._context

    def renderer_for(self, job: Job, key: str) -> tuple[Renderer, JobResult]:
        """A renderer holding ``job``'s mesh (kept from the previous frame task of the same
        job) and a fresh copy of the result its loading gave; a mesh that failed to load
        fails every frame with the same error."""
        if self._kept is None or self._kept[0] != key:
            if self._kept is not None and self._kept[1] is not None:
                self._kept[1].release()
            self._kept = None
            try:
                renderer, result = prepared_renderer(job, self.context())
                self._kept = (key, renderer, result)
            except (CelviewerError, OSError, ValueError, RuntimeError) as error:
                self._kept = (key, None, error)
        else:
            reused = self._kept[1]
            if reused is not None and reused.mesh is not None:
                open_variants(job, reused.mesh)  # this task's copy of the job
        _, kept, loaded = self._kept
        if isinstance(loaded, BaseException):
            raise loaded
        assert kept is not None
        return kept, JobResult(job.mesh, warnings=list(loaded.warnings),
                               triangles=loaded.triangles)


class _GLThread:
    """A thread that owns a ``_Drawing`` for the life of the worker process and runs the
    renders a task thread hands it, so that the task thread can stop waiting for one."""

    def __init__(self) -> None:
        self._work: SimpleQueue[tuple[Callable[[], Any], dict[str, Any],
                                      threading.Event]] = SimpleQueue()
        self.drawing = _Drawing()
        threading.Thread(target=self._serve, name="celviewer-gl", daemon=True).start()

    def run(self, work: Callable[[], T], timeout: float | None) -> T:
        """``work()`` on this thread; ``_Overdue`` after ``timeout`` seconds (the work goes on,
        stuck, and the process must go)."""
        box: dict[str, Any] = {}
        done = threading.Event()
        self._work.put((work, box, done))
        if not done.wait(timeout):
            raise _Overdue()
        if "error" in box:
            raise box["error"]
        return box["value"]

    def _serve(self) -> None:
        while True:
            work, box, done = self._work.get()
            try:
                box["value"] = work()
            except BaseException as error:  # raised again on the task's thread
                box["error"] = error
            finally:
                done.set()


_LOCAL = threading.local()


def _drawing() -> _Drawing:
    """The calling thread's own drawing (a worker with several threads has one each)."""
    drawing = getattr(_LOCAL, "drawing", None)
    if drawing is None:
        drawing = _LOCAL.drawing = _Drawing()
    return drawing


def _gl_thread() -> _GLThread:
    """The GL thread of the calling task thread, for renders it may stop waiting for."""
    gl = getattr(_LOCAL, "gl", None)
    if gl is None:
        gl = _LOCAL.gl = _GLThread()
    return gl


def _dask_worker() -> Any:
    try:
        from distributed import get_worker

        return get_worker()
    except (ImportError, ValueError):  # called outside a Dask task (a test, a plain call)
        return None


def _leave_after_reporting(worker: Any, key: Any) -> None:
    """The render of task ``key`` is stuck in this process for good: stop taking tasks, let
    the scheduler hear that the task failed, then exit for the nanny to start a fresh
    process."""
    from distributed.core import Status

    async def leave() -> None:
        worker.status = Status.paused
        deadline = time.monotonic() + 10.0
        # the failure is reported once the worker's state machine has taken it
        while time.monotonic() < deadline:
            task = worker.state.tasks.get(key)
            if task is None or task.state not in ("executing", "long-running"):
                break
            await asyncio.sleep(0.01)
        with contextlib.suppress(Exception):
            await worker.batched_stream.close(timeout=5)  # flushes what is queued
        os._exit(EXIT_TIMED_OUT)

    worker.loop.add_callback(leave)
