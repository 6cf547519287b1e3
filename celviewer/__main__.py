"""``python -m celviewer`` and the ``celviewer`` command. Ctrl-C while the modules are still
loading (most of a second on a busy machine) is said in one line too, not as a traceback."""

import sys


def run() -> int:
    try:
        from celviewer.cli import main
    except KeyboardInterrupt:  # nothing was begun, so nothing is left to stop
        sys.stderr.write("celviewer: interrupted.\n")
        return 130
    return main()


if __name__ == "__main__":
    raise SystemExit(run())
