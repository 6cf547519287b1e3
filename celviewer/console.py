"""The ``celviewer`` command (and ``python -m celviewer``): Ctrl-C at any moment prints one
line and exits 130, and SIGTERM one line and 143, even while Python is still importing the
program or once its work is done and the process is on its way out.

Without this, Ctrl-C during the imports (about a second on a busy machine: numpy, Pillow,
the options) or while the interpreter shuts down ends in a bare ``KeyboardInterrupt``
traceback, and SIGTERM then in death by the signal with no word. This module imports nothing
of its own before its handlers are in place; ``cli.main`` answers both from then on
(``cli_exit.handle_termination``, ``cli_exit.exit_interrupted``).
"""

from __future__ import annotations

import contextlib
import gc
import os
import signal

#: What each signal says, and the exit status, before ``cli.main`` answers it (the same
#: lines and codes as ``cli_exit.exit_interrupted``).
_WHILE_STARTING = {signal.SIGINT: (b"celviewer: interrupted.\n", 128 + signal.SIGINT),
                   signal.SIGTERM: (b"celviewer: terminated.\n", 128 + signal.SIGTERM)}


def _stopped_while_starting(signum: int, _frame: object) -> None:
    """Ctrl-C or SIGTERM before ``cli.main`` answers it: nothing is written yet and no worker
    started, so the process only says so and ends."""
    line, code = _WHILE_STARTING[signal.Signals(signum)]
    with contextlib.suppress(OSError):
        os.write(2, line)
    os._exit(code)


def main() -> int:
    for number in _WHILE_STARTING:
        signal.signal(number, _stopped_while_starting)
    try:
        # the slow part: every import of the program (a KeyboardInterrupt raised in it, not
        # by the signal, is answered below too)
        from celviewer.cli import main as run

        # from here on Ctrl-C raises KeyboardInterrupt, which ``run`` answers (stopping
        # writes and workers); one coming before its own handler is reached is answered below.
        # SIGTERM keeps the handler above until ``run`` puts in its own, first thing.
        signal.signal(signal.SIGINT, signal.default_int_handler)
        code = run()
    except KeyboardInterrupt as interrupt:  # Ctrl-C, or SIGTERM (cli_exit.Terminated)
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C changes nothing
        from celviewer.cli_exit import exit_interrupted

        code = exit_interrupted(interrupt)
    # The work is done; Ctrl-C (or SIGTERM, which ``cli.main`` answers as Ctrl-C) now could
    # only interrupt Python's exit (the interpreter puts back the default handler while it
    # shuts down, and the signal would kill the process without a word), so both are ignored
    # for the few milliseconds that takes.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    # What is left dies with the process: taking every object out of the collector's reach
    # spares the interpreter's shutdown its passes over them, 0.6-0.9 s of CPU after a Dask
    # batch, whose modules leave a large heap (docs/benchmarks.md).
    gc.freeze()
    return code
