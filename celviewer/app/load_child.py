"""The loading child process (``python -m celviewer.app.load_child``, see
``app/load_process.py``): one request in, its steps out, then it exits."""

from __future__ import annotations

import contextlib
import sys

# the imports first, while the window waits to send a request (a spare child)
from celviewer.app.load_process import dump, load, read_message, write_message
from celviewer.app.loader import describe_failure, steps_for


def main(argv: list[str]) -> int:
    """The child: read one request, run its steps, send each; failures become one sentence."""
    read_fd, write_fd, prefix = int(argv[0]), int(argv[1]), argv[2]
    for name in ("scipy.sparse", "meshoptimizer"):  # imported by the build and the copy
        with contextlib.suppress(ImportError):
            __import__(name)
    message = read_message(read_fd)
    if message is None:
        return 0  # a spare the window no longer needs
    kind, path, arguments = load(message)
    try:
        for step in steps_for(kind, *arguments):
            write_message(write_fd, dump(step, prefix))
    except BrokenPipeError:
        return 0  # the window stopped waiting (it closed): nobody to tell
    except Exception as error:  # every failure becomes a sentence in the window
        with contextlib.suppress(BrokenPipeError):
            write_message(write_fd, dump(("error", describe_failure(path, error)), prefix))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
