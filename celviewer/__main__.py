"""``python -m celviewer``: the ``celviewer`` command (``console.main``), where Ctrl-C or
SIGTERM at any moment, while the modules are still loading too, is one line and exit code 130
or 143."""

from celviewer.console import main as run

if __name__ == "__main__":
    raise SystemExit(run())
