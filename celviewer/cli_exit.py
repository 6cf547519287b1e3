"""How ``celviewer`` leaves: Ctrl-C and SIGTERM acted on at once (exit 130 and 143, every write
stopped, a batch's workers ended, temporary files removed), and stdout and stderr written where
their failure can still be one sentence.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Callable
from types import FrameType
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


#: 128 + the signal's number, as a shell reports a command the signal ended.
EXIT_INTERRUPTED = 128 + signal.SIGINT
EXIT_TERMINATED = 128 + signal.SIGTERM


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised on the main thread as Ctrl-C raises KeyboardInterrupt, so that one way
    out (``exit_interrupted``) serves both and code that lets Ctrl-C through lets it through."""


def _raise_terminated(_signum: int, _frame: FrameType | None) -> None:
    raise Terminated()


def handle_termination() -> None:
    """From now on SIGTERM (``kill``, ``timeout``, a scheduler cancelling the job) ends the
    command as Ctrl-C does. Only the main thread can set a handler; called elsewhere (a test
    running ``main`` on a thread) it changes nothing."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _raise_terminated)


def _ignore_further_signals() -> None:
    """A second Ctrl-C (or SIGTERM) while the first is handled must not end the clean-up
    with a traceback."""
    if threading.current_thread() is threading.main_thread():
        for number in (signal.SIGINT, signal.SIGTERM):
            signal.signal(number, signal.SIG_IGN)


def exit_interrupted(interrupt: BaseException | None = None) -> int:
    """Ctrl-C or SIGTERM (``interrupt`` is ``Terminated``): stop every write, remove any
    half-written output, end the worker processes of a batch (and cancel a Dask batch's tasks)
    and stop now, with 130 (128 + SIGINT) or 143 (128 + SIGTERM). The process exits without
    waiting for a render thread that may be inside a C call."""
    terminated = isinstance(interrupt, Terminated)
    _ignore_further_signals()
    stop_writes()
    # loaded only when several meshes run; a Ctrl-C during its import finds no stop_workers
    # yet, and no worker started either
    stop_workers = getattr(sys.modules.get("celviewer.export.batch"), "stop_workers", None)
    if stop_workers is not None:
        stop_workers()
    say("celviewer: terminated." if terminated else "celviewer: interrupted.")
    with contextlib.suppress(Exception):
        sys.stdout.flush()
    os._exit(EXIT_TERMINATED if terminated else EXIT_INTERRUPTED)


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
