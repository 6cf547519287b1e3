"""Command line: ``celviewer [MESH]`` opens the window, ``celviewer render`` exports
(``cli_render``).

The settings flags come from the option declarations (``cli_flags``, per material
``cli_materials``); ``cli_settings`` resolves them: defaults < session file < look < flags
< per-material settings.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import signal
import sys
import threading
from collections.abc import Sequence

from celviewer import __version__
from celviewer.cli_exit import (
    exit_interrupted,
    handle_termination,
    run_interruptible,
    say,
    write_stdout,
)
from celviewer.cli_flags import EXIT_BAD_INPUT, Parser, ramp_presets_text
from celviewer.cli_render import run_render
from celviewer.cli_settings import add_settings_flags, opening_of, resolve_settings
from celviewer.core.errors import CelviewerError, format_error
from celviewer.core.files import write_problem
from celviewer.core.userfiles import file_name, os_problem


def build_viewer_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="celviewer",
        usage="celviewer [-h] {render,export} ... | celviewer [options] [MESH]",
        description="Cel-shading viewer. Opens a window on MESH (or the default scene). "
                    "'celviewer render MESH -o out.png' exports a PNG without a window: "
                    "see 'celviewer render --help' for its options; 'celviewer export --to "
                    "vrm|gltf MESH -o OUT' writes the look onto a VRM or glTF.",
        epilog=ramp_presets_text(),
    )
    parser.add_argument("mesh", nargs="?", help="mesh file (OBJ, PLY, STL, OFF, GLB, glTF, VRM)")
    parser.add_argument("--version", action="version", version=f"celviewer {__version__}")
    parser.add_argument("--restore", action="store_true",
                        help="start where the window was last closed (its saved session)")
    parser.add_argument("--watch", action="store_true",
                        help="reload the mesh when it or its texture changes on disk, keeping "
                             "the camera and the look (default: off; also in the View menu)")
    add_settings_flags(parser)
    return parser


NO_DISPLAY_HINT = ("to export without a window use: celviewer render [MESH] -o out.png")


def run_viewer(argv: Sequence[str]) -> int:
    args = build_viewer_parser().parse_args(argv)
    if args.restore:
        from celviewer.app.documents.config import last_session_path

        if args.session:
            raise CelviewerError("--restore and --session both name a session; give one.")
        if not last_session_path().exists():
            raise CelviewerError("--restore: no window session has been saved yet.")
        args.session = str(last_session_path())
    warnings: list[str] = []
    settings = resolve_settings(args, warnings=warnings)
    for warning in warnings:
        say(f"celviewer: {warning}")
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                 or os.environ.get("WAYLAND_DISPLAY")):
        raise CelviewerError(f"no display to open a window on (DISPLAY is not set); "
                             f"{NO_DISPLAY_HINT}.")
    try:
        from celviewer.app.launch import run_viewer as open_window
    except Exception as error:  # pyglet connects to the X server at import time
        if "display" in type(error).__name__.lower():
            display = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
            raise CelviewerError(f"cannot connect to the display {display}; "
                                 f"{NO_DISPLAY_HINT}.") from None
        raise
    extra = {"watch": True} if args.watch else {}  # the window's own default otherwise
    return open_window(settings, session_path=args.session, opening=opening_of(args), **extra)


#: Flags whose values may start with a minus sign.
_SIGNED_FLAGS = ("--up", "--view")


def _join_signed_values(argv: list[str]) -> list[str]:
    """``--up -z`` as ``--up=-z`` and ``--view -35,20`` as ``--view=-35,20``: argparse would
    take ``-z`` or ``-35,20`` for a flag."""
    joined: list[str] = []
    for word in argv:
        if joined and joined[-1] in _SIGNED_FLAGS and word[:1] == "-" and word != "--":
            joined[-1] = f"{joined[-1]}={word}"
        else:
            joined.append(word)
    return joined


def main(argv: Sequence[str] | None = None) -> int:
    argv = _join_signed_values(list(sys.argv[1:] if argv is None else argv))
    handle_termination()
    if hasattr(signal, "SIGXFSZ") and threading.current_thread() is threading.main_thread():
        # past a file-size limit (ulimit -f) a write then fails with EFBIG, which is reported,
        # instead of the signal killing the process mid-write
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    try:
        if argv and argv[0] == "export":
            from celviewer.cli_export import run_export

            code = run_interruptible(lambda: run_export(argv[1:]))
        elif argv and argv[0] == "render":
            # what the render prints is written once it is done, where a closed or full
            # stdout can still be reported as a sentence
            # (--help too: argparse prints it, then exits)
            captured = io.StringIO()
            try:
                with contextlib.redirect_stdout(captured):
                    code = run_interruptible(lambda: run_render(argv[1:]))
            finally:
                written = write_stdout(captured.getvalue())
            return code if written else EXIT_BAD_INPUT
        else:
            code = run_viewer(argv)
    except CelviewerError as error:
        say(f"celviewer: {error}")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt as interrupt:  # Ctrl-C, or SIGTERM (cli_exit.Terminated)
        return exit_interrupted(interrupt)
    except OSError as error:  # anything the checks above did not turn into a sentence
        if error.filename:
            problem = (write_problem(error) if isinstance(error, (IsADirectoryError,
                       NotADirectoryError)) else f"the system refused it ({os_problem(error)})")
            say(f"celviewer: {format_error(file_name(error.filename), problem)}")
        else:
            say(f"celviewer: {format_error(None, f'failed ({os_problem(error)})')}.")
        return EXIT_BAD_INPUT
    except MemoryError:
        say("celviewer: ran out of memory.")
        return EXIT_BAD_INPUT
    except SystemExit as exit_request:  # argparse: --help, --version, bad flags
        requested = exit_request.code
        return requested if isinstance(requested, int) \
            else (0 if requested is None else EXIT_BAD_INPUT)
    return code if write_stdout() else EXIT_BAD_INPUT


if __name__ == "__main__":
    raise SystemExit(main())
