"""How ``celviewer`` leaves: Ctrl-C acted on at once (exit 130, every write stopped, a batch's
workers ended), and stdout and stderr written where their failure can still be one sentence.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
from collections.abc import Callable
from typing import Any

from celviewer.core.errors import clean_message
from celviewer.core.files import stop_writes
from celviewer.core.userfiles import os_problem


def run_interruptible(work: Callable[[], int]) -> int:
    """``work()`` on a worker thread, so Ctrl-C is acted on at once even while the worker is
    deep in a long C call (parsing, drawing), where Python cannot raise it."""
    outcome: dict[str, Any] = {}

    def run() -> None:
        try:
            outcome["code"] = work()
        except BaseException as error:  # raised again on the main thread
            outcome["error"] = error

    worker = threading.Thread(target=run, name="celviewer-render", daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(0.05)
    if "error" in outcome:
        raise outcome["error"]
    return outcome["code"]


def exit_interrupted() -> int:
    """Ctrl-C: stop every write, remove any half-written output, end the worker processes of a
    batch and stop now, with 130 (128 + SIGINT). The process exits without waiting for a
    render thread that may be inside a C call."""
    stop_writes()
    # loaded only when several meshes run; a Ctrl-C during its import finds no stop_workers
    # yet, and no worker started either
    stop_workers = getattr(sys.modules.get("celviewer.export.batch"), "stop_workers", None)
    if stop_workers is not None:
        stop_workers()
    say("celviewer: interrupted.")
    with contextlib.suppress(Exception):
        sys.stdout.flush()
    os._exit(130)


def say(text: str) -> None:
    """One line on stderr; a closed or full stderr is not worth a traceback."""
    with contextlib.suppress(OSError, ValueError):
        print(clean_message(text), file=sys.stderr, flush=True)


def write_stdout(text: str = "") -> bool:
    """Write ``text`` to stdout and flush it now, where a failure (a closed pipe, /dev/full, no
    stdout at all) can still be reported as a sentence, rather than at exit as a traceback."""
    try:
        if sys.stdout is None:
            raise ValueError("it is closed")
        sys.stdout.write(text)
        sys.stdout.flush()
    except (OSError, ValueError) as error:
        problem = os_problem(error) if isinstance(error, OSError) else "it is closed"
        say(f"celviewer: cannot write to the standard output ({problem}).")
        with contextlib.suppress(OSError, ValueError, AttributeError):
            # whatever is still buffered goes nowhere, so the exit-time flush does not fail
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)
        return False
    return True
