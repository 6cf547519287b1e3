"""Faults a test plants in a batch's workers, to see what a cluster user sees when a mesh hangs
or kills the process drawing it.

Reachable only through the ``CELVIEWER_TEST_FAULTS`` environment variable, which names a JSON
file of ``{mesh stem: fault}``; no flag, session, mesh or file name can start one. Faults:
``hang`` (the render never returns, as a driver stuck in a C call), ``hang-once`` (the first
attempt hangs and writes its process id to ``STEM.hung`` beside the file, for the test to kill
it; a retry draws normally) and ``crash`` (the process dies, as an out-of-memory kill). Every
attempt at a mesh with a fault adds a line to ``STEM.started``, so a test can count them.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import threading
from pathlib import Path

ENVIRONMENT = "CELVIEWER_TEST_FAULTS"


def plant(mesh: str) -> None:
    """Act out the fault planted for ``mesh``, if a test planted one."""
    spec = os.environ.get(ENVIRONMENT)
    if not spec:
        return
    try:
        faults = json.loads(Path(spec).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return
    stem = Path(mesh).stem
    fault = faults.get(stem) if isinstance(faults, dict) else None
    if fault is None:
        return
    with open(Path(spec).with_name(f"{stem}.started"), "a", encoding="utf-8") as log:
        log.write(f"{os.getpid()}\n")
    if fault == "crash":
        os.kill(os.getpid(), signal.SIGKILL)
    if fault == "hang-once":
        try:
            marker = os.open(Path(spec).with_name(f"{stem}.hung"),
                             os.O_WRONLY | os.O_CREAT | os.O_EXCL)
        except FileExistsError:
            return  # the retry
        with contextlib.closing(os.fdopen(marker, "w")) as handle:
            handle.write(str(os.getpid()))
        fault = "hang"
    if fault == "hang":
        threading.Event().wait()
