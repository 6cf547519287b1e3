"""Several meshes in one call: jobs in worker processes, each with its own EGL context.

Workers are spawned, not forked: a fork would copy the parent's OpenGL driver state (the
tests hold a context), which Mesa does not support. Each worker creates its context once
and keeps it for every job it is given. Results come back in the order the meshes were
named, whatever order the workers finish in.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import TYPE_CHECKING

from celviewer.core.errors import CelviewerError, first_line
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


def _worker_start(threads: int) -> None:
    """llvmpipe starts one rasteriser thread per core in every context: with a worker per
    core they would fight over the cores, so each worker gets its share (unless the user
    chose LP_NUM_THREADS). Read when the driver starts, so set before the first context."""
    os.environ.setdefault("LP_NUM_THREADS", str(threads))
    # Ctrl+C reaches the whole process group: the calling process answers it (exit 130)
    # and stops handing out jobs; a worker finishes the file it is writing, quietly.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _worker_run(job: Job) -> JobResult:
    global _WORKER_CONTEXT
    if _WORKER_CONTEXT is None:
        from celviewer.core.render.offscreen import create_context

        try:
            _WORKER_CONTEXT = create_context()
        except CelviewerError as error:
            return JobResult(job.mesh, error=error_sentence(job, error))
    return _guarded(job, _WORKER_CONTEXT)


def run_batch(jobs: Sequence[Job], workers: int,
              on_done: Callable[[JobResult], None] | None = None) -> list[JobResult]:
    """Run every job; a failing job is a result with its ``error`` sentence, the others
    still run. ``workers`` <= 1 runs them here, one after the other."""
    workers = max(1, min(workers, len(jobs)))
    if workers == 1:
        from celviewer.core.render.offscreen import create_context

        ctx = create_context()
        results = []
        try:
            for job in jobs:
                results.append(_guarded(job, ctx))
                if on_done:
                    on_done(results[-1])
        finally:
            ctx.release()
        return results
    ordered: list[JobResult | None] = [None] * len(jobs)
    context = multiprocessing.get_context("spawn")
    threads = max(1, (os.cpu_count() or 1) // workers)
    with ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_worker_start,
                             initargs=(threads,)) as pool:
        futures = {pool.submit(_worker_run, job): k for k, job in enumerate(jobs)}
        try:
            for future in as_completed(futures):
                k = futures[future]
                try:
                    ordered[k] = future.result()
                except Exception as error:  # a worker died (crash, killed): name its mesh
                    ordered[k] = JobResult(jobs[k].mesh, error=error_sentence(jobs[k], error))
                if on_done:
                    on_done(ordered[k])  # type: ignore[arg-type]
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    return [result for result in ordered if result is not None]
