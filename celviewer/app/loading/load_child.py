"""The loading child process (``python -m celviewer.app.loading.load_child``, see
``load_process.py``): one request in, its steps out, then it exits."""

from __future__ import annotations

import contextlib
import glob
import os
import sys
import threading

#: The child's niceness: on a machine whose cores the window shares with it (llvmpipe draws on
#: the CPU), the window's frames come first and the load takes what they leave. At the same
#: priority a 10M-triangle load left the window waiting over 100 ms for a core at times.
LOAD_NICENESS = 10

if __name__ == "__main__":  # before the imports, which are the child's first busy second
    with contextlib.suppress(AttributeError, OSError):  # no os.nice on Windows
        os.nice(LOAD_NICENESS)

# the imports first, while the window waits to send a request (a spare child)
from celviewer.app.loading.load_process import (  # noqa: E402 - after the priority is lowered
    SHARED_DIR,
    dump,
    load,
    read_message,
    write_message,
)
from celviewer.app.loading.loader import describe_failure, steps_for  # noqa: E402


def main(argv: list[str]) -> int:
    """The child: read one request, run its steps, send each; failures become one sentence."""
    read_fd, write_fd, prefix = int(argv[0]), int(argv[1]), argv[2]
    with contextlib.suppress(ImportError):  # the first picture's normals need it: a spare
        import scipy.sparse  # noqa: F401 - imports it while it waits for a request
    message = read_message(read_fd)
    if message is None:
        return 0  # a spare the window no longer needs
    kind, path, arguments = load(message)
    watcher = threading.Thread(target=_until_the_window_closes, args=(read_fd, prefix),
                               daemon=True)
    watcher.start()
    try:
        for step in steps_for(kind, *arguments):
            write_message(write_fd, dump(step, prefix))
    except BrokenPipeError:
        pass  # the window stopped reading: the watcher cleans up
    except Exception as error:  # every failure becomes a sentence in the window
        with contextlib.suppress(BrokenPipeError):
            write_message(write_fd, dump(("error", describe_failure(path, error)), prefix))
    os.close(write_fd)  # the window reads to here, then closes its end
    watcher.join()
    return 0


def _until_the_window_closes(read_fd: int, prefix: str) -> None:
    """Wait for the window to close the request pipe (it has read everything, or its process
    died); then remove the messages' files it did not take, and end this process even if a
    step is still running (nobody waits for it)."""
    while os.read(read_fd, 1 << 16):
        pass
    for left in glob.glob(os.path.join(SHARED_DIR, glob.escape(prefix) + "*")):
        with contextlib.suppress(OSError):
            os.unlink(left)
    os._exit(0)


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
