"""Command line: ``celviewer [MESH]`` opens the window, ``celviewer render`` exports.

The flags come from the option declarations (``celviewer.options.cli_options``):
argparse only turns text into values, and every value is then checked by its
declaration, so a flag is refused with the sentence a session or the window gives.
Precedence: defaults < session file < flags.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from types import UnionType
from typing import Any, Literal, NoReturn, Union, get_args, get_origin

from celviewer import ASSETS_DIR, __version__
from celviewer.cli_values import parse_light, parse_view
from celviewer.core.errors import CelviewerError
from celviewer.options import (
    CliOption,
    Settings,
    cli_options,
    dotted,
    set_path,
    settings_problem,
)
from celviewer.session import load_session

DEFAULT_SCENE = ASSETS_DIR / "default-scene.json"
EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad flag in one line, without the usage block."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"celviewer: {message} (see celviewer --help)\n")


def _scalar_type(hint: Any) -> Any:
    """``str | None`` -> ``str``: the CLI never sets an option to None."""
    if get_origin(hint) in (Union, UnionType):
        return next(arg for arg in get_args(hint) if arg is not type(None))
    return hint


def _add_settings_flags(parser: argparse.ArgumentParser) -> None:
    for option in cli_options():
        hint = _scalar_type(option.type)
        kwargs: dict[str, Any] = {"dest": "opt_" + "_".join(option.path), "default": None,
                                  "help": option.help}
        if hint is bool:
            kwargs["action"] = argparse.BooleanOptionalAction
        else:
            kwargs["metavar"] = option.metavar
            choices = option.spec.choices
            if option.parse is not None:
                kwargs["type"] = _checked(option.parse)
            elif choices is not None and get_origin(hint) is Literal:
                # Checked by the declaration, not by argparse, for the shared sentence.
                kwargs["metavar"] = "{" + ",".join(choices) + "}"
            else:
                kwargs["type"] = hint
            if option.default is not None and not isinstance(option.default, (tuple, list)):
                kwargs["help"] += f" (default: {option.default})"
        parser.add_argument(option.flag, **kwargs)
    parser.add_argument("--light", action="append", type=_checked(parse_light), metavar="SPEC",
                        help="dir:X,Y,Z (vector toward the light) or point:X,Y,Z,R (position and "
                             "radius, unit-sphere space); repeat for several lights")
    parser.add_argument("--view", type=_checked(parse_view), metavar="AZIMUTH,ELEVATION",
                        help="orbit the default camera, in degrees")
    parser.add_argument("--session", metavar="FILE", help="start from a saved session")
    parser.add_argument("--look", metavar="NAME|FILE.json",
                        help="a look preset (article, nehe37, threejs-three-tone, "
                             "threejs-five-tone, mtoon, anime) or a saved look file: shading, "
                             "ramp, light colours and outline; flags given with it win")


def _checked(parse: Any) -> Any:
    """Turn a parser's ValueError into argparse's one-line error."""

    def wrapper(text: str) -> Any:
        try:
            return parse(text)
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None

    wrapper.__name__ = getattr(parse, "__name__", "value")
    return wrapper


def build_viewer_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="celviewer",
        description="Cel-shading viewer. Opens a window on MESH (or the default scene). "
                    "Use 'celviewer render MESH -o out.png' to export without a window.",
    )
    parser.add_argument("mesh", nargs="?", help="mesh file (OBJ, PLY, STL, OFF, GLB, glTF)")
    parser.add_argument("--version", action="version", version=f"celviewer {__version__}")
    parser.add_argument("--restore", action="store_true",
                        help="start where the window was last closed (its saved session)")
    _add_settings_flags(parser)
    return parser


def build_render_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="celviewer render",
                     description="Render MESH (or the default scene) to a PNG, without a display.")
    parser.add_argument("mesh", nargs="?", help="mesh file (OBJ, PLY, STL, OFF, GLB, glTF)")
    parser.add_argument("-o", "--output", required=True, metavar="OUT.png", help="PNG to write")
    parser.add_argument("--force", action="store_true", help="overwrite OUT.png if it exists")
    _add_settings_flags(parser)
    return parser


def resolve_settings(args: argparse.Namespace) -> Settings:
    """Defaults < session file < flags. No mesh and no session means the default scene."""
    session = args.session or (None if args.mesh else str(DEFAULT_SCENE))
    settings = load_session(session) if session else Settings()
    if args.mesh:
        if settings.mesh.path is None or Path(settings.mesh.path).resolve() != \
                Path(args.mesh).resolve():
            settings.mesh.texture = None  # the session's texture belonged to its own mesh
        settings.mesh.path = args.mesh
    if args.look:
        from celviewer.look import apply_look, look_from_spec

        name, look = look_from_spec(args.look)
        settings = apply_look(settings, look, name)
    for option in cli_options():
        value = getattr(args, "opt_" + "_".join(option.path))
        if value is not None:
            _apply_option(settings, option, value)
    if args.light:
        settings.lights = list(args.light)
    if args.view:
        settings.camera.azimuth, settings.camera.elevation = args.view
    problem = settings_problem(settings)  # e.g. --fov 0 or --outline nan
    if problem:
        path, text = problem
        raise CelviewerError(f"{_FLAGS.get(path) or dotted(path)} {text}.")
    if args.opt_ramp_stops is not None or args.opt_ramp_interpolation is not None:
        from celviewer.core.shading.stops import sync_texels

        sync_texels(settings.ramp)  # bake the flags' stops at the ramp's texel count
    return settings


#: The flag that writes each checked field, for error sentences.
_FLAGS: dict[tuple[str, ...], str] = {
    **{option.path: option.flag for option in cli_options()},
    ("lights",): "--light",
    ("camera", "azimuth"): "--view",
    ("camera", "elevation"): "--view",
}


def _apply_option(settings: Settings, option: CliOption, value: Any) -> None:
    """Check ``value`` against its declaration, then set it."""
    problem = option.spec.problem(value)
    if problem:
        raise CelviewerError(f"{option.flag} {problem}.")
    if option.path == ("ramp", "source"):
        from celviewer.core.shading.ggr import load_ramp_spec
        from celviewer.core.shading.stops import apply_loaded

        apply_loaded(settings.ramp, load_ramp_spec(value, len(settings.ramp.texels)), value)
    elif option.path == ("ramp", "stops"):
        settings.ramp.source = "stops"
    elif option.path == ("outline", "width"):
        settings.outline.enabled = value > 0
        if value == 0:  # --outline 0 turns the outline off and keeps its width
            return
    set_path(settings, option.path, value)


def run_render(argv: Sequence[str]) -> int:
    args = build_render_parser().parse_args(argv)
    output = Path(args.output)
    if output.suffix.lower() != ".png":
        raise CelviewerError(output.name, "the output must be a .png file")
    if output.exists() and not args.force:
        raise CelviewerError(output.name, "already exists; use --force to overwrite it")
    settings = resolve_settings(args)
    if settings.mesh.path is None:
        raise CelviewerError("no mesh given: name a mesh file or a --session that has one.")

    from celviewer.core.image import save_png
    from celviewer.core.io import load_mesh
    from celviewer.core.render.offscreen import render_image

    mesh = load_mesh(settings.mesh.path, texture=settings.mesh.texture,
                     crease_angle=settings.mesh.crease_angle)
    if settings.shading.mode == "textured" and mesh.texture is None:
        raise CelviewerError(f"{mesh.name}: has no texture for --mode textured; "
                             "name one with --texture FILE.")
    for warning in mesh.source.warnings:
        print(f"celviewer: {warning}", file=sys.stderr)
    image = render_image(settings, mesh, settings.export.size)
    save_png(output, image, overwrite=args.force, keep_alpha=settings.view.transparent)
    print(f"wrote {output} ({settings.export.size[0]}x{settings.export.size[1]}, "
          f"{mesh.triangle_count} triangles)")
    return 0


NO_DISPLAY_HINT = ("to export without a window use: celviewer render [MESH] -o out.png")


def run_viewer(argv: Sequence[str]) -> int:
    args = build_viewer_parser().parse_args(argv)
    if args.restore:
        from celviewer.app.config import last_session_path

        if args.session:
            raise CelviewerError("--restore and --session both name a session; give one.")
        if not last_session_path().exists():
            raise CelviewerError("--restore: no window session has been saved yet.")
        args.session = str(last_session_path())
    settings = resolve_settings(args)
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                 or os.environ.get("WAYLAND_DISPLAY")):
        raise CelviewerError(f"no display to open a window on (DISPLAY is not set); "
                             f"{NO_DISPLAY_HINT}.")
    try:
        from celviewer.app.window import run_viewer as open_window
    except Exception as error:  # pyglet connects to the X server at import time
        if "display" in type(error).__name__.lower():
            display = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
            raise CelviewerError(f"cannot connect to the display {display}; "
                                 f"{NO_DISPLAY_HINT}.") from None
        raise
    return open_window(settings, session_path=args.session)


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        if argv and argv[0] == "render":
            return run_render(argv[1:])
        return run_viewer(argv)
    except CelviewerError as error:
        print(f"celviewer: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        return 130
    except SystemExit as exit_request:  # argparse: --help, --version, bad flags
        code = exit_request.code
        return code if isinstance(code, int) else (0 if code is None else EXIT_BAD_INPUT)


if __name__ == "__main__":
    raise SystemExit(main())
