"""``celviewer render``'s batch flags and the run of its planned jobs: here (one mesh), in
worker processes (``--jobs``) or on a Dask cluster (``--dask``), with a manifest
(``--manifest``), resumed (``--skip-existing``) or split into shards (``--shard``).

Every output is checked (names, formats, existing files) before the first is written; a mesh
that fails is a result with its sentence and the others go on (exit 2 at the end).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from celviewer.cli_flags import EXIT_BAD_INPUT, checked
from celviewer.core.errors import CelviewerError, clean_message

if TYPE_CHECKING:
    from celviewer.export.jobs import Job, JobResult
    from celviewer.export.manifest import Manifest

Report = Callable[["JobResult", "Job"], None]


def parse_dask(text: str) -> object:
    from celviewer.export.dask_batch import parse_target

    return parse_target(text)


def parse_timeout(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"--task-timeout must be a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"--task-timeout must be more than 0 seconds, got {text!r}")
    return value


def parse_meshes_per_task(text: str) -> int | None:
    """``--dask-meshes-per-task``: a whole number from 1, or ``auto`` (None)."""
    if text.strip() == "auto":
        return None
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise ValueError(f"--dask-meshes-per-task takes a whole number from 1, or auto; got "
                         f"{text!r}")
    return value


def parse_shard(text: str) -> tuple[int, int]:
    """``K/N``: the K-th of N shards, from 0 (SLURM: ``$SLURM_ARRAY_TASK_ID/N`` with
    ``--array=0-(N-1)``)."""
    k_text, slash, n_text = text.partition("/")
    try:
        if not slash:
            raise ValueError
        k, n = int(k_text), int(n_text)
    except ValueError:
        raise ValueError(f"--shard takes K/N (e.g. 0/4), got {text!r}") from None
    if not 0 <= k < n:
        raise ValueError(f"--shard K/N needs 0 <= K < N, got {text!r}")
    return k, n


def add_batch_flags(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--dask", type=checked(parse_dask), metavar="ADDRESS|local:N",
                        help="render on a Dask cluster: a scheduler's address (tcp://host:8786) "
                             "or scheduler file, or local:N for N local worker processes; a "
                             "task per few meshes (see --dask-meshes-per-task; per frame for "
                             "one mesh's turntable); needs pip install 'celviewer[dask]' "
                             "(default: none)")
    parser.add_argument("--dask-return-bytes", action="store_true",
                        help="with --dask: workers send the finished files back to be written "
                             "here, for a cluster that does not share -o's folder (default: "
                             "workers write them)")
    parser.add_argument("--task-timeout", type=checked(parse_timeout), metavar="S",
                        help="with --dask: abandon a mesh (or frame) still drawing after S "
                             "seconds; its worker process is restarted (default: none)")
    parser.add_argument("--dask-meshes-per-task", type=checked(parse_meshes_per_task),
                        metavar="N|auto",
                        help="with --dask: how many meshes one task draws, one after another "
                             "(results are still per mesh); auto: up to 16, so that each worker "
                             "thread gets about 8 tasks (default: auto)")
    parser.add_argument("--manifest", metavar="FILE.jsonl",
                        help="write a JSON line per mesh (input, outputs, status, seconds, "
                             "error, worker) as each ends; {shard} in the name is the shard's "
                             "number (default: none)")
    parser.add_argument("--skip-existing", action="store_true",
                        help="keep the outputs that exist and render only the missing ones, "
                             "to resume an interrupted batch (default: an existing output "
                             "stops the call, see --force)")
    parser.add_argument("--shard", type=checked(parse_shard), metavar="K/N",
                        help="render every N-th mesh from the K-th (from 0), for the N jobs "
                             "of a job array (default: every mesh)")


def _refuse_combinations(args: argparse.Namespace) -> None:
    if args.dask is not None and args.jobs is not None:
        raise CelviewerError("--jobs and --dask both say where the meshes render; give one.")
    for flag, given in (("--dask-return-bytes", args.dask_return_bytes),
                        ("--task-timeout", args.task_timeout is not None),
                        ("--dask-meshes-per-task", args.dask_meshes_per_task is not None)):
        if given and args.dask is None:
            raise CelviewerError(f"{flag} needs --dask.")
    if args.force and args.skip_existing:
        raise CelviewerError("--force and --skip-existing disagree about existing outputs; "
                             "give one.")


def start_engine(args: argparse.Namespace) -> None:
    """Once the flags are read, before the meshes are listed and planned: refuse flags that
    disagree, and start what a local Dask cluster's workers are forked from, so that it
    imports their modules on another core while this process plans the jobs."""
    _refuse_combinations(args)
    if args.dask is not None and args.dask.address is None:
        from celviewer.export.dask_local import start_fork_server

        start_fork_server()


def run_jobs(args: argparse.Namespace, jobs: Sequence[Job], report: Report) -> int:
    """Check, then run ``jobs`` as ``args`` say; ``report`` prints each result in the order
    of the meshes. Returns the exit code."""
    from celviewer.export.jobs import JobResult, check_job
    from celviewer.export.manifest import Manifest, manifest_path
    from celviewer.export.plan import check_outputs, select_shard

    _refuse_combinations(args)
    manifest_file = manifest_path(args.manifest, args.shard) if args.manifest else None
    jobs = select_shard(jobs, args.shard)
    for job in jobs:
        job.skip_existing = args.skip_existing
        check_job(job)
    check_outputs([(job.mesh, path) for job in jobs for path in job.outputs()], args.force,
                  keep_existing=args.skip_existing)
    complete = [args.skip_existing and all(path.exists() for path in job.outputs())
                for job in jobs]
    todo = [job for job, done in zip(jobs, complete, strict=True) if not done]
    manifest = Manifest(manifest_file, append=args.skip_existing, overwrite=args.force) \
        if manifest_file else None
    try:
        for job, done in zip(jobs, complete, strict=True):
            if done and manifest:
                manifest.record(job, JobResult(job.mesh, kept=job.outputs(), outcome="skipped"))
        results = _run(args, todo, manifest) if todo else []
    finally:
        if manifest:
            manifest.close()
    if args.shard and not jobs:
        print(clean_message(f"shard {args.shard[0]}/{args.shard[1]} has no meshes"))
    kept = [job for job, done in zip(jobs, complete, strict=True) if done]
    if len(kept) == 1:
        print(clean_message(f"kept {kept[0].outputs()[0]} (it exists)"))
    elif kept:
        print(f"kept the outputs of {len(kept)} meshes (they exist)")
    for result, job in zip(results, todo, strict=True):
        report(result, job)
    return EXIT_BAD_INPUT if any(r.status in ("failed", "timeout") for r in results) else 0


def _run(args: argparse.Namespace, jobs: Sequence[Job],
         manifest: Manifest | None) -> list[JobResult]:
    from celviewer.export.progress import ProgressBar

    def done(k: int, result: JobResult) -> None:
        if manifest:
            manifest.record(jobs[k], result)

    if args.dask is not None:
        from celviewer.export.dask_batch import DaskOptions, count_tasks, run_on_dask

        options = DaskOptions(args.dask, args.dask_return_bytes, args.task_timeout,
                              args.dask_meshes_per_task)
        tasks = count_tasks(jobs)
        with ProgressBar(tasks, "meshes" if tasks == len(jobs) else "frames",
                         "mesh" if tasks == len(jobs) else "frame") as bar:
            return run_on_dask(jobs, options, on_done=done,
                               on_step=lambda: bar.update(bar.done + 1), tell=bar.note)
    if len(jobs) == 1:
        return [_run_here(jobs[0], done)]
    from celviewer.export.batch import default_jobs, run_batch

    with ProgressBar(len(jobs), "meshes", "mesh") as bar:
        def done_and_counted(k: int, result: JobResult) -> None:
            done(k, result)
            bar.update(bar.done + 1)

        return run_batch(jobs, args.jobs or default_jobs(), on_done=done_and_counted)


def _run_here(job: Job, done: Callable[[int, JobResult], None]) -> JobResult:
    """One mesh, in this process: its errors propagate (one sentence and exit 2, as for a
    single render), after the manifest has their line."""
    from celviewer.export.batch import error_sentence
    from celviewer.export.jobs import JobResult, run_job
    from celviewer.export.progress import ProgressBar

    with ProgressBar(job.turntable or 1, Path(job.mesh).name, "frame") as bar:
        try:
            result = run_job(job, progress=lambda frames, _total: bar.update(frames))
        except (CelviewerError, OSError) as error:
            done(0, JobResult(job.mesh, error=error_sentence(job, error)))
            raise
    done(0, result)
    return result
