"""Several meshes in one call: jobs in worker processes, each with its own EGL context.

Workers are spawned, not forked: a fork would copy the parent's OpenGL driver state (the
tests hold a context), which Mesa does not support. Each worker creates its context once
and keeps it for every job it is given. Results come back in the order the meshes were
named, whatever order the workers finish in.

Ctrl-C and SIGTERM: the calling process answers them (workers ignore both, which a terminal
or a job scheduler sends to the whole process group). It shuts the write gate it shares with
its workers (``core.files.stop_writes``), so from that moment no worker creates or completes a
file, then kills the workers and waits for them (``stop_workers``) and deletes the temporary
files they were writing. A calling process killed outright (SIGKILL, a crash) takes its
workers with it: each asks the kernel for a parent-death signal. Workers write their own
outputs, rather than sending pictures back for the calling process to write: a long frame
sequence then streams to disk from the worker instead of crossing a pipe, and the shared gate
is what makes "nothing written after Ctrl-C" hold.

A Dask batch (``export.dask_batch``) goes through the same way out: ``running_batch``
registers its output folders and a hook that cancels its tasks, which ``stop_workers`` runs
before it kills the worker processes of this machine.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import multiprocessing.util
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import TYPE_CHECKING

from celviewer.core.errors import CelviewerError, first_line
from celviewer.core.files import (
    WriteGate,
    WritesStopped,
    remove_stale_temporaries,
    shared_write_gate,
    use_write_gate,
    writes_stopped,
)
from celviewer.export.jobs import Job, JobResult, Progress, run_job

if TYPE_CHECKING:
    import moderngl

_WORKER_CONTEXT: moderngl.Context | None = None


def default_jobs() -> int:
    return os.cpu_count() or 1


def error_sentence(job: Job, error: BaseException) -> str:
    """The failure as one sentence that names the mesh."""
    if isinstance(error, CelviewerError):
        text = str(error)
    elif isinstance(error, OSError):
        where = error.filename or job.mesh
        text = f"{os.path.basename(str(where))}: {error.strerror or first_line(error)}."
    else:
        text = f"rendering failed ({type(error).__name__}: {first_line(error)})."
    name = os.path.basename(job.mesh)
    return text if name in text else f"{name}: {text}"


def _guarded(job: Job, ctx: moderngl.Context | None,
             progress: Progress | None = None) -> JobResult:
    try:
        return run_job(job, ctx, progress)
    except (CelviewerError, OSError, ValueError, RuntimeError) as error:
        return JobResult(job.mesh, error=error_sentence(job, error))


#: The output folders of the batches running in this process: where ``stop_workers`` looks
#: for the temporary files of the workers it killed.
_OUTPUT_FOLDERS: set[Path] = set()
#: What ``stop_workers`` runs first for each batch under way (a Dask batch cancels its tasks).
_STOP_HOOKS: list[Callable[[], None]] = []
#: The process pool and write gate of an interrupted batch, kept until the process exits: the
#: named semaphores in their queues and lock are then removed by ``release_semaphores`` on the
#: main thread. Dropped, they would be removed by whichever thread let go of them last (the
#: batch's thread unwinding, the pool's manager thread ending), racing the exit: a semaphore
#: removed but not yet struck off the resource tracker's list makes it warn on the terminal.
_KEPT_UNTIL_EXIT: list[object] = []


@contextlib.contextmanager
def running_batch(jobs: Sequence[Job],
                  stop_hook: Callable[[], None] | None = None) -> Iterator[None]:
    """While a batch runs: where its outputs go and what stops it, for ``stop_workers``. An
    interrupted batch stays registered, so the clean-up after the interrupt still finds it."""
    folders = {path.parent for job in jobs for path in job.outputs()}
    _OUTPUT_FOLDERS.update(folders)
    if stop_hook is not None:
        _STOP_HOOKS.append(stop_hook)
    try:
        yield
    finally:
        if not writes_stopped():
            _OUTPUT_FOLDERS.difference_update(folders)
            if stop_hook is not None:
                _STOP_HOOKS.remove(stop_hook)


_PR_SET_PDEATHSIG = 1


def _die_with_parent(parent: int) -> None:
    """Ask Linux to kill this worker when the process that started it ends, however it ends
    (SIGKILL, a crash): a worker must never go on writing files for a command that is gone.
    Elsewhere the worker notices only once it next reads its queue."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:  # it ended before the request was made
        os._exit(1)


def _worker_start(threads: int, gate: WriteGate, parent: int) -> None:
    """llvmpipe starts one rasteriser thread per core in every context: with a worker per
    core they would fight over the cores, so each worker gets its share (unless the user
    chose LP_NUM_THREADS). Read when the driver starts, so set before the first context."""
    os.environ.setdefault("LP_NUM_THREADS", str(threads))
    # Ctrl+C reaches the whole process group, and so does SIGTERM from a job scheduler or
    # `kill -- -PGID`: the calling process answers both (exit 130 or 143) and stops the
    # workers through the gate they share with it and then by killing them.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    _die_with_parent(parent)
    use_write_gate(gate)


def stop_workers(timeout: float = 1.0) -> None:
    """Ctrl-C or SIGTERM, after ``core.files.stop_writes`` has shut the gate the workers pass
    to write: run the stop hooks of the batches under way, kill every worker process at once
    (a render may sit for seconds in the driver), wait up to ``timeout`` seconds for them to
    end, then delete the temporary files they left."""
    for hook in list(_STOP_HOOKS):
        with contextlib.suppress(Exception):
            hook()
    workers = multiprocessing.active_children()
    for worker in workers:
        worker.kill()
    for worker in workers:
        worker.join(timeout)
    for folder in list(_OUTPUT_FOLDERS):
        remove_stale_temporaries(folder)
    release_semaphores()


def release_semaphores() -> None:
    """The pool's queues and the gate hold named semaphores, removed at a normal exit by
    multiprocessing's finalizers; an interrupted process leaves with os._exit, which skips
    them, and the resource tracker would then print a leak warning on the user's terminal.
    Run what a normal exit runs (each finalizer runs once: later calls do nothing)."""
    run_finalizers = getattr(multiprocessing.util, "_run_finalizers", None)
    if run_finalizers is not None:
        run_finalizers(0)


def _check_interrupted() -> None:
    if writes_stopped():
        raise WritesStopped()


def _worker_run(job: Job) -> JobResult:
    global _WORKER_CONTEXT
    if writes_stopped():  # the batch was interrupted: its outputs would never be written
        return JobResult(job.mesh, error="interrupted.")
    if _WORKER_CONTEXT is None:
        from celviewer.core.render.offscreen import create_context

        try:
            _WORKER_CONTEXT = create_context()
        except CelviewerError as error:
            return JobResult(job.mesh, error=error_sentence(job, error))
    return _guarded(job, _WORKER_CONTEXT)


#: Called as each job ends, with its index in the batch and its result.
OnDone = Callable[[int, JobResult], None]


def run_batch(jobs: Sequence[Job], workers: int,
              on_done: OnDone | None = None) -> list[JobResult]:
    """Run every job; a failing job is a result with its ``error`` sentence, the others
    still run. ``workers`` <= 1 runs them here, one after the other."""
    workers = max(1, min(workers, len(jobs)))
    if workers == 1:
        from celviewer.core.render.offscreen import create_context

        ctx = create_context()
        results = []
        try:
            for k, job in enumerate(jobs):
                _check_interrupted()
                results.append(_guarded(job, ctx))
                if on_done:
                    on_done(k, results[-1])
        finally:
            ctx.release()
        return results
    context = multiprocessing.get_context("spawn")
    gate = shared_write_gate(context)
    previous = use_write_gate(gate)
    try:
        with running_batch(jobs):
            return _run_in_pool(jobs, workers, context, gate, on_done)
    finally:
        if writes_stopped():
            _KEPT_UNTIL_EXIT.append(gate)
        use_write_gate(previous)


def _run_in_pool(jobs: Sequence[Job], workers: int, context: multiprocessing.context.SpawnContext,
                 gate: WriteGate, on_done: OnDone | None) -> list[JobResult]:
    ordered: list[JobResult | None] = [None] * len(jobs)
    threads = max(1, (os.cpu_count() or 1) // workers)
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=_worker_start, initargs=(threads, gate, os.getpid()))
    try:
        futures = {pool.submit(_worker_run, job): k for k, job in enumerate(jobs)}
        for future in as_completed(futures):
            _check_interrupted()  # the killed workers' jobs are not failures to report
            k = futures[future]
            try:
                ordered[k] = future.result()
            except Exception as error:  # a worker died (crash, killed): name its mesh
                ordered[k] = JobResult(jobs[k].mesh, error=error_sentence(jobs[k], error))
            if on_done:
                on_done(k, ordered[k])  # type: ignore[arg-type]
    except BaseException:
        if writes_stopped():  # interrupted: stop_workers ends the workers, the exit the rest
            _KEPT_UNTIL_EXIT.append(pool)
            raise
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    finally:
        if not writes_stopped():
            pool.shutdown()
    return [result for result in ordered if result is not None]
