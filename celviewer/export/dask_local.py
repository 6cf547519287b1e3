"""The ``LocalCluster`` of ``--dask local:N``: its settings, the fork server its workers are
forked from, and its dashboard.

The start is ordered so that little of it waits on this process, which runs the scheduler
and the nannies: the fork server is started as soon as the flags are read
(``start_fork_server``), so that it imports the workers' modules on another core while this
process plans the jobs and imports distributed; and the scheduler starts with its HTTP server
but without its Bokeh dashboard, whose import (0.5-1.5 s of this process's CPU, most of the
scheduler's start) is done once the tasks are submitted and the workers draw
(``add_dashboard``). docs/benchmarks.md has the measurements.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import threading
from concurrent.futures import Future
from importlib.util import find_spec
from typing import Any

#: Dask's settings for a local cluster: a mesh whose task ends its worker process is tried
#: once more, then reported; a worker holds one task at a time, so a worker that must leave
#: (a task past its time, a crash) takes no other mesh down with it; and no statistical
#: profiler sampling each worker's threads every 10 ms, nor event-loop health checks every
#: 20 ms in every process, which a batch of small meshes on a busy machine pays for in CPU
#: (docs/benchmarks.md).
LOCAL_CLUSTER_CONFIG = {
    "distributed.scheduler.allowed-failures": 1,
    "distributed.scheduler.worker-saturation": 1.0,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "500ms",
    "distributed.admin.system-monitor.interval": "2s",
}

_START_METHOD = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() \
    else "spawn"

#: What every worker imports before its first mesh drawn, imported once by the fork server
#: the workers are forked from rather than by each of them (a few tenths of a second of CPU
#: each).
_WORKER_MODULES = ["distributed", "celviewer.export.dask_tasks", "celviewer.core.io.reading",
                   "celviewer.core.render.renderer", "moderngl"]


def start_fork_server() -> None:
    """Start the fork server now, before this process plans the jobs, imports distributed
    and starts the scheduler: its imports (a second or more of CPU) then run on another core
    meanwhile, where they held up the workers' start when the first nanny started the
    server. Nothing without distributed, or where processes cannot be forked from a
    server."""
    if _START_METHOD != "forkserver" or find_spec("distributed") is None:
        return
    from multiprocessing import forkserver

    # not through Dask's context, whose first use imports distributed here; the list Dask
    # sets later does not change a server that runs
    multiprocessing.get_context("forkserver").set_forkserver_preload(_WORKER_MODULES)
    forkserver.ensure_running()


def _preload_fork_server() -> None:
    """The fork server's imports, in place of Dask's (distributed and what it needs, numpy),
    before the server starts; once it runs, its imports stay what they are."""
    from distributed.utils import get_mp_context

    context = get_mp_context()  # Dask sets its own list the first time only
    if context.get_start_method() == "forkserver":
        context.set_forkserver_preload(_WORKER_MODULES)


def start_local_cluster(workers: int, env: dict[str, str] | None = None) -> Any:
    """A ``LocalCluster`` of ``workers`` processes of one thread each, with the settings of
    ``LOCAL_CLUSTER_CONFIG``, each worker's share of llvmpipe's threads and ``env`` in the
    environment of every worker process (a restarted one too). Its scheduler's HTTP server
    listens (the dashboard's address is known) but serves the dashboard's pages only after
    ``add_dashboard``; its workers have no dashboards of their own (Dask's default)."""
    import dask
    from distributed import LocalCluster

    threads = max(1, (os.cpu_count() or 1) // workers)
    # Both are read long after the start, so they are set for good. The first whenever a
    # worker goes: a local cluster forgets a worker for good once it has been away this long,
    # though its nanny is still starting its replacement (seconds on a busy machine, past
    # Dask's 15 s default under load), and the cluster would shrink. The second whenever a
    # nanny starts a worker, a replacement too: forked from a server that has imported
    # distributed and numpy once, rather than spawned to import them itself, the workers
    # start (and the cluster closes) a second or so sooner on two cores (docs/benchmarks.md).
    dask.config.set({"distributed.deploy.lost-worker-timeout": "10 minutes",
                     "distributed.worker.multiprocessing-method": _START_METHOD})
    _preload_fork_server()
    with dask.config.set(LOCAL_CLUSTER_CONFIG):
        return LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=":0" if find_spec("bokeh") else None,
            scheduler_kwargs={"dashboard": False},  # see add_dashboard
            silence_logs=logging.CRITICAL, preload=["celviewer.export.dask_tasks"],
            env={"LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS", str(threads)),
                 **(env or {})})


def add_dashboard(cluster: Any) -> Future[bool]:
    """Add the Bokeh dashboard to the scheduler of ``cluster`` (from ``start_local_cluster``):
    bokeh is imported on a thread of its own, then the dashboard's pages are added to the
    listening HTTP server on the cluster's event loop, as the scheduler's own start does. The
    future's result: True once the pages are served; False without bokeh or a dashboard
    address, or if the cluster closed first (then it may never be done)."""
    done: Future[bool] = Future()
    scheduler = cluster.scheduler
    if find_spec("bokeh") is None or "dashboard" not in scheduler.services:
        done.set_result(False)
        return done

    def serve() -> None:  # on the event loop: bokeh's server starts on the current loop
        try:
            from distributed.dashboard.scheduler import connect

            connect(scheduler.http_application, scheduler.http_server, scheduler, prefix="/")
            done.set_result(True)
        except Exception:  # the cluster closing: no dashboard, nothing for the batch to say
            done.set_result(False)

    def load() -> None:
        try:
            import distributed.dashboard.scheduler  # noqa: F401  (the slow part)

            cluster.loop.add_callback(serve)
        except Exception:
            done.set_result(False)

    threading.Thread(target=load, name="celviewer-dask-dashboard", daemon=True).start()
    return done
