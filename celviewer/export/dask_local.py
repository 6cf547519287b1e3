"""The ``LocalCluster`` of ``--dask local:N``: its settings, the fork server its workers are
forked from, and its dashboard.

The start is ordered so that little of it waits on this process, which runs the scheduler
and the nannies: the fork server is started as soon as the flags are read
(``start_fork_server``), so that it imports the workers' modules on another core while this
process plans the jobs and imports distributed; and the scheduler starts with its HTTP server
but without its Bokeh dashboard, whose import (0.5-1.5 s of this process's CPU, most of the
scheduler's start) is done when the dashboard's address is first visited, if it is.
docs/benchmarks.md has the measurements.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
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
    environment of every worker process (a restarted one too). Its scheduler's dashboard is
    made when its address is first visited; its workers have none of their own (Dask's
    default)."""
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
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=":0" if find_spec("bokeh") else None,
            scheduler_kwargs={"dashboard": False},  # see _dashboard_on_first_visit
            silence_logs=logging.CRITICAL, preload=["celviewer.export.dask_tasks"],
            env={"LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS", str(threads)),
                 **(env or {})})
    if "dashboard" in cluster.scheduler.services:
        _dashboard_on_first_visit(cluster.scheduler)
    return cluster


def _dashboard_on_first_visit(scheduler: Any) -> None:
    """Make the scheduler's Bokeh dashboard when its address is first visited: until then a
    handler of our own answers every page the HTTP server does not have; the first visit
    imports bokeh (on a thread: the event loop goes on meanwhile), adds the dashboard's
    pages as the scheduler's own start does, takes the handler away and sends the browser
    back to the page it asked for. Called before the dashboard's address is given."""
    import asyncio
    import importlib

    from tornado import web

    application = scheduler.http_application
    first_visit = web.Application()
    made: asyncio.Future[None] | None = None

    async def make() -> None:
        module = await asyncio.get_running_loop().run_in_executor(
            None, importlib.import_module, "distributed.dashboard.scheduler")
        application.applications.remove(first_visit)
        module.connect(application, scheduler.http_server, scheduler, prefix="/")

    class FirstVisit(web.RequestHandler):
        async def get(self, *_path: str) -> None:
            nonlocal made
            if made is None:  # several pages asked for at once make it once
                made = asyncio.ensure_future(make())
            await asyncio.shield(made)
            self.redirect(self.request.uri or "/")

    first_visit.add_handlers(".*$", [(r"/(.*)", FirstVisit)])
    application.add_application(first_visit)
