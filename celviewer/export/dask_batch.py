"""A batch on a Dask cluster: ``--dask ADDRESS`` (a running scheduler, or its scheduler file) or
``--dask local:N`` (a ``LocalCluster`` of N single-thread worker processes, started for the
command and closed after it).

A task draws several meshes one after another (``meshes_per_task``: enough tasks to keep every
worker busy to the end, few enough that Dask's cost per task is paid once for several small
meshes), with a result per mesh; or one frame, when one mesh's turntable is the whole batch. The
workers run ``export.dask_tasks.render_chunk`` and ``render_task``. Workers write the outputs
where the cluster shares the filesystem (paths are sent absolute), or with
``--dask-return-bytes`` send the encoded files back for this process to write; an animated
turntable split into frames is always encoded here. Either way the bytes are those
``--jobs 1`` writes.

Failures are results, as in ``export.batch``: a mesh that fails has its sentence, a mesh past
``--task-timeout`` its own (its worker was replaced; the meshes its task drew before it are
kept, those after it go in a new task), a mesh whose task ended its worker process twice
(``allowed-failures`` 1 on a local cluster; a remote scheduler's own setting) is named as such,
and the others go on. A task of several meshes that ended its worker twice is split into a task
per mesh, so that only the mesh that kills its worker is left out. Ctrl-C or SIGTERM
(``batch.stop_workers``) cancels the tasks; a local cluster's workers are killed like a
``--jobs`` batch's, while a remote worker finishes the mesh it is drawing, which then is a
complete file."""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import math
import os
import threading
import uuid
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from importlib.util import find_spec
from pathlib import Path
from typing import Any

import numpy as np

from celviewer import __version__
from celviewer.core.errors import CelviewerError, first_line
from celviewer.core.files import WritesStopped, writes_stopped
from celviewer.export.batch import OnDone, error_sentence, release_semaphores, running_batch
from celviewer.export.dask_local import start_local_cluster
from celviewer.export.dask_tasks import (
    TaskOptions,
    TaskOutput,
    TaskTimedOut,
    render_chunk,
    render_task,
    worker_version,
)
from celviewer.export.jobs import Job, JobResult, encode_turntable
from celviewer.export.sheet import Variant
from celviewer.export.writers import write_bytes

DASK_HINT = "install the dask extra: pip install 'celviewer[dask]'"
LOCAL = "local"
#: How long a scheduler may take to answer before the command gives up on it.
CONNECT_SECONDS = 15


@dataclass(frozen=True)
class DaskTarget:
    """Where the batch runs: ``address`` of a scheduler (or its JSON scheduler file), or
    ``local_workers`` processes of a local cluster (``address`` None)."""

    address: str | None
    local_workers: int = 0

    def __str__(self) -> str:
        return self.address or f"{LOCAL}:{self.local_workers}"


def parse_target(text: str) -> DaskTarget:
    """``--dask``'s value: ``local``, ``local:N`` or a scheduler's address."""
    value = text.strip()
    if not value:
        raise ValueError("--dask needs a scheduler address (tcp://host:8786) or local:N")
    if value == LOCAL or value.startswith(f"{LOCAL}:"):
        count = value.partition(":")[2] or str(os.cpu_count() or 1)
        try:
            workers = int(count)
        except ValueError:
            raise ValueError(f"--dask local:N needs a whole number of workers, got "
                             f"{count!r}") from None
        if workers < 1:
            raise ValueError(f"--dask local:N needs at least 1 worker, got {workers}")
        return DaskTarget(None, workers)
    return DaskTarget(value)


@dataclass(frozen=True)
class DaskOptions:
    target: DaskTarget
    return_bytes: bool = False
    task_timeout: float | None = None
    #: ``--dask-meshes-per-task``; None: ``meshes_per_task`` chooses.
    meshes_per_task: int | None = None


#: Tasks per worker thread a batch is cut into: the last tasks to end then leave the other
#: workers idle for a small part of the batch only.
TASKS_PER_THREAD = 8
#: The most meshes in one task: a task's results (the manifest's lines, the progress bar)
#: arrive when it ends, and a task lost with its worker is drawn again whole.
MOST_MESHES_PER_TASK = 16


def meshes_per_task(meshes: int, threads: int) -> int:
    """How many meshes one task draws when the cluster's workers have ``threads`` threads
    between them (0: none yet)."""
    return max(1, min(MOST_MESHES_PER_TASK,
                      math.ceil(meshes / (TASKS_PER_THREAD * max(threads, 1)))))


def _require_distributed() -> None:
    if find_spec("distributed") is None or find_spec("dask") is None:
        raise CelviewerError(f"--dask needs the dask and distributed packages; {DASK_HINT}.")


@dataclass
class _Running:
    """What the stop hook needs of a batch under way."""

    client: Any = None
    cluster: Any = None
    futures: list[Any] = field(default_factory=list)


def _stop(running: _Running) -> None:
    """Ctrl-C or SIGTERM. A local cluster's nannies must not replace the workers that
    ``batch.stop_workers`` kills next, and their queues' semaphores are released now: once
    the workers die the nannies drop those queues on their own thread, and the process could
    exit halfway through one (the resource tracker would then warn on the terminal). A remote
    scheduler is told to drop the tasks (bounded: an unreachable scheduler must not hold the
    command up)."""
    if running.cluster is not None:
        from distributed.core import Status

        for nanny in list(running.cluster.workers.values()):
            with contextlib.suppress(Exception):
                nanny.status = Status.closing
        release_semaphores()
    elif running.client is not None and running.futures:
        cancel = threading.Thread(target=running.client.cancel, args=(list(running.futures),),
                                  daemon=True)
        cancel.start()
        cancel.join(1.0)


@contextlib.contextmanager
def _quiet_dask() -> Iterator[None]:
    """Dask's log lines and warnings (a worker restarted, versions of other packages) are not
    for this command's user: what matters comes back as one sentence per mesh."""
    logger = logging.getLogger("distributed")
    level = logger.level
    logger.setLevel(logging.CRITICAL)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        logger.setLevel(level)


def _connect(target: DaskTarget, running: _Running) -> None:
    from distributed import Client

    if target.address is None:
        try:
            running.cluster = start_local_cluster(target.local_workers)
        except Exception as error:
            raise CelviewerError(f"could not start a local Dask cluster "
                                 f"({first_line(error)}).") from None
        running.client = Client(running.cluster, set_as_default=False)
        return
    try:
        if target.address.endswith(".json") and Path(target.address).is_file():
            running.client = Client(scheduler_file=target.address, timeout=CONNECT_SECONDS,
                                    set_as_default=False)
        else:
            running.client = Client(target.address, timeout=CONNECT_SECONDS,
                                    set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as error:
        raise CelviewerError(f"cannot reach the Dask scheduler at {target.address} "
                             f"({first_line(error)}).") from None


def _close(running: _Running) -> None:
    with contextlib.suppress(Exception):
        running.client.close()
    if running.cluster is not None:
        with contextlib.suppress(Exception):
            running.cluster.close()


def _addresses(names: Sequence[str]) -> str:
    shown = ", ".join(names[:3])
    return shown + (f" and {len(names) - 3} more" if len(names) > 3 else "")


def version_problem(versions: dict[str, Any], mine: str) -> str | None:
    """The sentence refusing a cluster whose workers run another celviewer (or none) than
    ``mine``, from ``Client.run``'s answers (a version, or the exception a worker raised: an
    ImportError where celviewer is missing; a worker that went away meanwhile, being
    restarted, is no worker to refuse)."""
    missing = sorted(address for address, v in versions.items() if isinstance(v, ImportError))
    versions = {address: v for address, v in versions.items() if isinstance(v, str)}
    if missing:
        return (f"the Dask worker{'s' if len(missing) > 1 else ''} {_addresses(missing)} "
                f"cannot import celviewer; install celviewer {mine} on the cluster.")
    other = sorted((address, v) for address, v in versions.items() if v != mine)
    if other:
        found = sorted({v for _, v in other})
        return (f"the Dask worker{'s' if len(other) > 1 else ''} "
                f"{_addresses([a for a, _ in other])} run{'' if len(other) > 1 else 's'} "
                f"celviewer {', '.join(found)}, this command {mine}; install the same version "
                "on the cluster, so that every worker draws the same pictures.")
    return None


def _check_workers(client: Any, target: DaskTarget, tell: Callable[[str], None]) -> None:
    try:
        versions = client.run(worker_version, on_error="return")
    except Exception as error:
        raise CelviewerError(f"cannot ask the Dask workers at {target} for their celviewer "
                             f"version ({first_line(error)}).") from None
    problem = version_problem(versions, __version__)
    if problem:
        raise CelviewerError(problem)
    if not versions:
        tell(f"celviewer: the Dask cluster at {target} has no workers yet; the meshes wait "
             "for them.")
    with contextlib.suppress(Exception):
        if "dashboard" in client.scheduler_info().get("services", {}):
            tell(f"celviewer: the Dask dashboard is at {client.dashboard_link}")


def _absolute(job: Job) -> Job:
    """``job`` with every path absolute, as the workers must see them."""
    def absolute(path: str | None) -> str | None:
        return None if path is None else os.path.abspath(path)

    variants = []
    for variant in job.variants:
        # only the mesh section changes: a deep copy of the settings of every mesh took 1.5 ms
        # a mesh on the command's way to its first task (docs/benchmarks.md)
        mesh = variant.settings.mesh
        mesh = dataclasses.replace(mesh, path=absolute(mesh.path),
                                   texture=absolute(mesh.texture))
        variants.append(Variant(variant.label, dataclasses.replace(variant.settings, mesh=mesh)))
    return dataclasses.replace(job, mesh=os.path.abspath(job.mesh), variants=variants,
                               template=os.path.abspath(job.template))


def _frames_to_draw(jobs: Sequence[Job]) -> list[int] | None:
    """One mesh's turntable is split into a task per frame (the frames that are missing,
    with --skip-existing); otherwise None, a task per mesh."""
    frames = jobs[0].turntable if len(jobs) == 1 else None
    if frames is None:
        return None
    job = jobs[0]
    outputs = job.outputs()
    return [k for k in range(frames) if not (
        job.kind.kind == "frames" and job.skip_existing and outputs[k].exists())]


def count_tasks(jobs: Sequence[Job]) -> int:
    frames = _frames_to_draw(jobs)
    return len(jobs) if frames is None else len(frames)


class _Assembly:
    """One job's result, put together from its tasks as they end."""

    def __init__(self, job: Job, cluster_job: Job, frames: list[int] | None) -> None:
        self.job = job
        self.pending: set[int | None] = set(frames) if frames is not None else {None}
        self.split = frames is not None
        self.user_path = dict(zip(cluster_job.outputs(), job.outputs(), strict=True))
        self.result = JobResult(job.mesh)
        if frames is not None and job.kind.kind == "frames":
            self.result.kept = [p for k, p in enumerate(job.outputs()) if k not in frames]
        self.frames: dict[int, np.ndarray] = {}
        self.workers: list[str] = []

    def add(self, frame: int | None, output: TaskOutput) -> bool:
        """Take one task's output; True once the job is complete."""
        self.pending.discard(frame)
        if frame is not None and output.frame is not None:
            self.frames[frame] = output.frame
        got = output.result
        result = self.result
        if got.worker and got.worker not in self.workers:
            self.workers.append(got.worker)
        result.worker = ", ".join(self.workers)
        result.seconds += got.seconds
        if result.error is None:
            if got.error is not None:
                result.error, result.outcome = got.error, got.outcome
            else:
                result.warnings = result.warnings or got.warnings
                result.triangles = got.triangles
                self._take_files(got, output)
        if not self.split:
            result.kept = [self.user_path.get(p, p) for p in got.kept]
        if self.pending:
            return False
        if result.error is None and self.frames:
            self._write_animation()
        order = {path: k for k, path in enumerate(self.job.outputs())}
        result.written.sort(key=lambda path: order.get(path, len(order)))  # frames as named
        return True

    def _take_files(self, got: JobResult, output: TaskOutput) -> None:
        outputs = self.job.outputs()
        try:
            for index, data in sorted(output.files.items()):
                write_bytes(outputs[index], data, overwrite=self.job.force)
                self.result.written.append(outputs[index])
        except CelviewerError as error:
            self.result.error = error_sentence(self.job, error)
        self.result.written += [self.user_path.get(p, p) for p in got.written]

    def _write_animation(self) -> None:
        frames = [self.frames[k] for k in sorted(self.frames)]
        path = self.job.outputs()[0]
        try:
            write_bytes(path, encode_turntable(self.job, frames), overwrite=self.job.force)
            self.result.written = [path]
        except CelviewerError as error:
            self.result.error = error_sentence(self.job, error)
        self.frames.clear()


def _failure(job: Job, error: BaseException | None) -> JobResult:
    """The result of a task that did not return, by the ``error`` it ended with: past its
    time, its worker killed twice, an error outside the mesh's own (a worker that cannot
    unpickle the task), or lost (None, or cancelled)."""
    from distributed import KilledWorker

    if isinstance(error, TaskTimedOut):
        return JobResult(job.mesh, error=str(error), outcome="timeout", seconds=error.seconds,
                         worker=error.worker)
    if isinstance(error, KilledWorker):
        worker = getattr(getattr(error, "last_worker", None), "address", "")
        return JobResult(job.mesh, worker=worker, error=(
            f"{os.path.basename(job.mesh)}: the worker process drawing it ended each time it "
            "was tried (killed, crashed or out of memory), so it was left out."))
    if error is None or type(error).__name__ == "CancelledError":
        return JobResult(job.mesh, error=f"{os.path.basename(job.mesh)}: the Dask scheduler "
                                         "dropped its task (it restarted or was closed).")
    return JobResult(job.mesh, error=error_sentence(job, error))


def _task_error(future: Any) -> BaseException | None:
    try:
        error: BaseException | None = future.exception()
    except Exception as lost:  # cancelled: the scheduler forgot it (restarted, or closed)
        error = lost
    return error


@dataclass(frozen=True)
class _Task:
    """What one task draws: the meshes ``jobs`` (indices into the batch), or ``frame`` of
    the batch's one mesh."""

    jobs: tuple[int, ...]
    frame: int | None = None


def run_on_dask(jobs: Sequence[Job], options: DaskOptions, on_done: OnDone | None = None,
                on_step: Callable[[], None] | None = None,
                tell: Callable[[str], None] = lambda _text: None) -> list[JobResult]:
    """Run every job on the cluster; results in the order of ``jobs``. ``on_step`` is called
    as each task ends, ``on_done`` as each job does, ``tell`` with the lines to show once
    (the dashboard's address)."""
    _require_distributed()
    running = _Running()
    with _quiet_dask(), running_batch(jobs, lambda: _stop(running)):
        _connect(options.target, running)
        try:
            _check_workers(running.client, options.target, tell)
            return _run(jobs, options, running, on_done, on_step)
        finally:
            if not writes_stopped():
                _close(running)


def _run(jobs: Sequence[Job], options: DaskOptions, running: _Running,
         on_done: OnDone | None, on_step: Callable[[], None] | None) -> list[JobResult]:
    from distributed import KilledWorker, as_completed

    client = running.client
    token = uuid.uuid4().hex[:12]
    frames = _frames_to_draw(jobs)
    cluster_jobs = [_absolute(job) for job in jobs]
    assemblies = [_Assembly(job, cluster_job, frames)
                  for job, cluster_job in zip(jobs, cluster_jobs, strict=True)]
    task_options = TaskOptions(options.return_bytes, options.task_timeout, __version__,
                               job_key=f"{token}-0")
    tasks: dict[Any, _Task] = {}
    submitted = iter(range(1 << 62))

    def submit(task: _Task) -> Any:
        first = Path(cluster_jobs[task.jobs[0]].mesh).stem
        name = f"celviewer-{first}-{token}-{next(submitted)}"
        if task.frame is not None:
            future = client.submit(render_task, cluster_jobs[task.jobs[0]], task.frame,
                                   task_options, key=f"{name}-frame{task.frame}", pure=False)
        else:
            future = client.submit(render_chunk, [cluster_jobs[k] for k in task.jobs],
                                   task_options, key=name, pure=False)
        tasks[future] = task
        running.futures.append(future)
        return future

    if frames is not None:
        planned = [_Task((0,), frame) for frame in frames]
    else:
        size = options.meshes_per_task or meshes_per_task(len(jobs), _threads(client))
        planned = [_Task(tuple(range(start, min(start + size, len(jobs)))))
                   for start in range(0, len(jobs), size)]
    results: list[JobResult | None] = [None] * len(jobs)
    ended = as_completed([submit(task) for task in planned], loop=client.loop)

    def take(k: int, frame: int | None, output: TaskOutput) -> None:
        assembly = assemblies[k]
        if assembly.add(frame, output):
            results[k] = assembly.result
            if on_done:
                on_done(k, assembly.result)
        elif assembly.result.error is not None:  # the other frames of a failed mesh
            client.cancel([f for f, task in tasks.items() if task.jobs == (k,)
                           and not f.done()])
        if on_step:
            on_step()

    for future in ended:
        if writes_stopped():
            raise WritesStopped()
        task = tasks.pop(future)
        if future.status in ("lost", "pending"):
            # it ended, but its result was on a worker that went away before it was read
            # (another mesh crashed that process): the scheduler draws it again
            tasks[future] = task
            ended.add(future)
            continue
        if future.status == "finished":
            outputs = future.result()
            outputs = [outputs] if task.frame is not None else outputs
            error = None
        else:
            error = _task_error(future)
            # a mesh past its time ends its task: the meshes drawn before it are done, those
            # after it go in a task of their own
            outputs = list(error.finished) if isinstance(error, TaskTimedOut) else []
        future.release()
        for k, output in zip(task.jobs, outputs, strict=False):
            take(k, task.frame, output)
        rest = task.jobs[len(outputs):]
        if not rest:
            continue
        if isinstance(error, TaskTimedOut):
            take(rest[0], task.frame, TaskOutput(_failure(jobs[rest[0]], error)))
            if rest[1:]:
                ended.add(submit(_Task(rest[1:])))
        elif isinstance(error, KilledWorker) and len(rest) > 1:
            # one of them ends the worker process drawing it: each on its own, to find which
            for k in rest:
                ended.add(submit(_Task((k,))))
        else:
            for k in rest:
                take(k, task.frame, TaskOutput(_failure(jobs[k], error)))
    return [result if result is not None else assembly.result
            for result, assembly in zip(results, assemblies, strict=True)]


def _threads(client: Any) -> int:
    """The threads of the cluster's workers now (0 when it has none yet)."""
    try:
        return sum(int(count) for count in client.nthreads().values())
    except Exception:  # no answer: the chunks are sized as for one thread
        return 0
