"""Command line: ``celviewer [MESH]`` opens the window, ``celviewer render`` exports.

The flags come from the option declarations (``celviewer.options.cli_options``):
argparse only turns text into values, and every value is then checked by its
declaration, so a flag is refused with the sentence a session or the window gives.
Precedence: defaults < session file < flags.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import glob
import io
import math
import os
import signal
import sys
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from types import UnionType
from typing import TYPE_CHECKING, Any, Literal, NoReturn, Union, get_args, get_origin

from celviewer import ASSETS_DIR, __version__
from celviewer.cli_exit import exit_interrupted, run_interruptible, say, write_stdout
from celviewer.cli_values import parse_light, parse_view
from celviewer.core.errors import CelviewerError, clean_message, format_error
from celviewer.core.files import write_problem
from celviewer.core.render import camera as camera_math
from celviewer.core.render.camera import FIRST_AZIMUTH, FIRST_ELEVATION
from celviewer.core.userfiles import file_name, os_problem, resolved
from celviewer.options import (
    LINE_TYPES,
    CliOption,
    Light,
    Settings,
    cli_options,
    dotted,
    parse_color,
    set_path,
    settings_problem,
)
from celviewer.session import load_session

if TYPE_CHECKING:
    from celviewer.export.jobs import Job, JobResult
    from celviewer.export.sheet import Variant

DEFAULT_SCENE = ASSETS_DIR / "default-scene.json"
EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad flag in one line, without the usage block."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, clean_message(f"celviewer: {message} (see {self.prog} --help)")
                  + "\n")


def _scalar_type(hint: Any) -> Any:
    """``str | None`` -> ``str``: the value a flag's text parses to (``none`` aside)."""
    if get_origin(hint) in (Union, UnionType):
        return next(arg for arg in get_args(hint) if arg is not type(None))
    return hint


def _optional(hint: Any) -> bool:
    return get_origin(hint) in (Union, UnionType) and type(None) in get_args(hint)


class _Cleared:
    """What ``--flag none`` parses to for an option whose default is None: the option goes
    back to that default even where a session or a look set it (``None`` itself means the
    flag was not given)."""

    def __repr__(self) -> str:
        return "none"


CLEARED = _Cleared()


def _or_none(parse: Any) -> Any:
    def parse_or_none(text: str) -> Any:
        return CLEARED if text.strip().lower() == "none" else parse(text)

    parse_or_none.__name__ = getattr(parse, "__name__", "value")
    return parse_or_none


def _add_settings_flags(parser: argparse.ArgumentParser,
                        repeatable: Sequence[str] = ()) -> None:
    """One flag per declared option; those in ``repeatable`` may be given several times
    (``celviewer render --ramp a --ramp b``: a comparison sheet)."""
    for option in cli_options():
        hint = _scalar_type(option.type)
        kwargs: dict[str, Any] = {"dest": "opt_" + "_".join(option.path), "default": None,
                                  "help": option.help}
        if option.flag in repeatable:
            kwargs["action"] = "append"
            kwargs["help"] += "; repeat it for a comparison sheet with a cell for each"
        if hint is bool:
            kwargs["action"] = argparse.BooleanOptionalAction
            kwargs["help"] += f" (default: {_default_text(option)})"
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
            if _optional(option.type) and "type" in kwargs:
                kwargs["type"] = _or_none(kwargs["type"])
            if "default:" not in kwargs["help"]:
                default = _default_text(option) if option.default is not None else \
                    "the mesh's own"
                kwargs["help"] += f" (default: {default})"
            if _optional(option.type) and "none" not in kwargs["help"]:
                kwargs["help"] += "; none goes back to the default over a session's value"
        parser.add_argument(option.flag, **kwargs)
    parser.add_argument("--light", action="append", type=_checked(parse_light), metavar="SPEC",
                        help="dir:X,Y,Z (vector toward the light) or point:X,Y,Z,R (position and "
                             "radius, unit-sphere space); repeat for several lights (default: "
                             "one key light from the camera's upper side)")
    parser.add_argument("--material", action="append", type=_checked(parse_material),
                        metavar="NAME:key=value,...",
                        help="override one material's look: ramp=PRESET|FILE, shade_color=, "
                             "outline_color=COLOR, outline_width=PX, casts_lines=yes|no; "
                             "repeat for several materials (default: none)")
    parser.add_argument("--view", type=_checked(parse_view), metavar="AZIMUTH,ELEVATION",
                        help="orbit the camera, in degrees; 0,0 looks at the front (+Z) "
                             f"(default for a mesh: {FIRST_AZIMUTH:g},{FIRST_ELEVATION:g}, "
                             "three-quarter front from above)")
    parser.add_argument("--zoom", type=_checked(parse_zoom), metavar="FACTOR",
                        help="frame the mesh, then come closer by FACTOR (1 = framed, 2 = twice "
                             "as large, 0.5 = half as large; default: 1 for a mesh without a "
                             "session)")
    parser.add_argument("--lines", type=_checked(parse_lines), metavar="TYPE,...",
                        help="line types drawn beside the silhouette: a comma list of "
                             f"{', '.join(LINE_TYPES)}, or none (default: boundary)")
    parser.add_argument("--session", metavar="FILE",
                        help="start from a saved session (default: none; without MESH, the "
                             "bundled default scene)")
    look_help = ("a look preset (article, nehe37, threejs-three-tone, threejs-five-tone, "
                 "mtoon, anime) or a saved look file: shading, ramp, light colours and "
                 "outline; flags given with it win (default: none)")
    if "--look" in repeatable:
        parser.add_argument("--look", action="append", metavar="NAME|FILE.json",
                            help=look_help + "; repeat it for a comparison sheet with a cell "
                                             "for each")
    else:
        parser.add_argument("--look", metavar="NAME|FILE.json", help=look_help)


def _default_text(option: CliOption) -> str:
    """A default as it is typed on the command line (800x600, #b3b3b3, article)."""
    value = option.default
    if option.flag == "--size":
        return f"{value[0]}x{value[1]}"
    if isinstance(value, tuple):
        channels = value if len(value) == 3 or value[3] < 1.0 else value[:3]
        return ",".join(f"{c:g}" for c in channels)
    if isinstance(value, bool):
        return "on" if value else "off"
    return str(value)


def parse_zoom(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"--zoom: expected a number like 0.5 or 2, got {text!r}") from None
    if not (math.isfinite(value) and 1e-3 <= value <= 1e3):
        raise ValueError(f"--zoom: must be between 0.001 and 1000, got {text!r}")
    return value


def parse_lines(text: str) -> tuple[str, ...]:
    """``--lines crease,material`` to the line types to draw; ``none`` draws none of them."""
    names = [part.strip().lower() for part in text.split(",") if part.strip()]
    if names == ["none"]:
        return ()
    unknown = [name for name in names if name not in LINE_TYPES]
    if unknown or not names:
        raise ValueError(f"--lines takes a comma list of {', '.join(LINE_TYPES)} or none, "
                         f"got {text!r}")
    return tuple(name for name in LINE_TYPES if name in names)


# The syntax of --view and --light, which only the command line speaks.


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
        usage="celviewer [-h] {render} ... | celviewer [options] [MESH]",
        description="Cel-shading viewer. Opens a window on MESH (or the default scene). "
                    "'celviewer render MESH -o out.png' exports a PNG without a window: "
                    "see 'celviewer render --help' for its options.",
        epilog=_ramp_presets_text(),
    )
    parser.add_argument("mesh", nargs="?", help="mesh file (OBJ, PLY, STL, OFF, GLB, glTF)")
    parser.add_argument("--version", action="version", version=f"celviewer {__version__}")
    parser.add_argument("--restore", action="store_true",
                        help="start where the window was last closed (its saved session)")
    parser.add_argument("--watch", action="store_true",
                        help="reload the mesh when it or its texture changes on disk, keeping "
                             "the camera and the look (default: off; also in the View menu)")
    _add_settings_flags(parser)
    return parser


def build_render_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="celviewer render",
                     description="Render meshes (or the default scene) to pictures, "
                                 "turntables and comparison sheets, without a display.",
                     epilog=_ramp_presets_text())
    parser.add_argument("mesh", nargs="*",
                        help="mesh files (OBJ, PLY, STL, OFF, GLB, glTF); quoted patterns "
                             "such as 'models/*.obj' are expanded")
    parser.add_argument("-o", "--output", required=True, metavar="OUT",
                        help="file to write: .png, or for a turntable .gif, .png, .webp, "
                             ".mp4, .webm or NAME{frame}.png (numbered frames); {stem} is "
                             "each mesh's name, needed for several meshes")
    parser.add_argument("--force", action="store_true",
                        help="overwrite files that exist (without it, nothing is written "
                             "when any output exists)")
    parser.add_argument("--turntable", type=_checked(_frame_count), metavar="N",
                        help="N frames of one full turn around the up axis, from the view "
                             "given; the last frame is one step before the first (default: "
                             "none, one picture)")
    parser.add_argument("--jobs", type=_checked(_job_count), metavar="N",
                        help="worker processes for several meshes (default: the number of "
                             "cores)")
    _add_settings_flags(parser, repeatable=(*_SHEET_FLAGS, "--look"))
    return parser


def _frame_count(text: str) -> int:
    from celviewer.export.turntable import MAX_FRAMES

    value = _whole_number(text, "--turntable")
    if not 2 <= value <= MAX_FRAMES:
        raise ValueError(f"--turntable must be between 2 and {MAX_FRAMES} frames, got {value}")
    return value


def _job_count(text: str) -> int:
    value = _whole_number(text, "--jobs")
    if value < 1:
        raise ValueError(f"--jobs must be at least 1, got {value}")
    return value


def _whole_number(text: str, flag: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise ValueError(f"{flag} must be a whole number, got {text!r}") from None


def _ramp_presets_text() -> str:
    from celviewer.core.shading.ramp import preset_names

    return ("ramp presets for --ramp: " + ", ".join(preset_names()) +
            ". Output: an existing file is kept unless --force is given.")


def resolve_settings(args: argparse.Namespace, aspect: float = 4 / 3) -> Settings:
    """Defaults < session file < flags. No mesh and no session means the default scene.
    A mesh without a session is framed from the first view (three-quarter front, above)
    with the key light from the camera's upper side; ``aspect`` is the picture's."""
    # ``celviewer render`` takes several meshes: these are the first one's settings
    mesh = (args.mesh[0] if args.mesh else None) if isinstance(args.mesh, list) else args.mesh
    session = args.session or (None if mesh else str(DEFAULT_SCENE))
    settings = load_session(session) if session else Settings()
    if session is None:
        camera_math.reset(settings.camera, aspect)
        settings.lights = [Light(vector=camera_math.key_light_vector(settings.camera))]
    if mesh:
        if settings.mesh.path is None or resolved(settings.mesh.path) != resolved(mesh):
            settings.mesh.texture = None  # the session's texture belonged to its own mesh
        settings.mesh.path = mesh
    if args.look:
        from celviewer.look import apply_look, look_from_spec

        # ``celviewer render`` takes --look repeated (a sheet): the first cell's look
        spec = args.look[0] if isinstance(args.look, list) else args.look
        name, look = look_from_spec(spec)
        settings = apply_look(settings, look, name)
    for option in cli_options():
        value = getattr(args, "opt_" + "_".join(option.path))
        if option.flag in _SHEET_FLAGS and isinstance(value, list):
            value = value[0]  # a repeatable sheet flag: the first cell's value
        if value is CLEARED:
            set_path(settings, option.path, None)
        elif value is not None:
            _apply_option(settings, option, value)
    if args.light:
        settings.lights = list(args.light)
    if args.view:
        settings.camera.azimuth, settings.camera.elevation = args.view
    if args.zoom is not None:
        camera_math.frame(settings.camera, aspect)
        settings.camera.distance /= args.zoom
    if args.lines is not None:
        for kind in LINE_TYPES:
            setattr(settings.lines, kind, kind in args.lines)
    for name, values in args.material or []:
        apply_material(settings, name, values)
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


def parse_material(text: str) -> tuple[str, dict[str, Any]]:
    """``--material NAME:key=value,...`` -> (NAME, {field: value}). Keys are the override's
    fields (``shade_color``, ``outline_color``, ``outline_width``, ``casts_lines``, ``ramp``);
    a colour may be written R,G,B[,A] (words without ``=`` continue the previous value)."""
    name, colon, rest = text.rpartition(":")
    if not colon or not name.strip():
        raise ValueError(f"expected NAME:key=value,... (a material name, a colon, then "
                          f"settings), got {text!r}")
    pairs: list[list[str]] = []
    for word in rest.split(","):
        if "=" in word:
            key, _, value = word.partition("=")
            pairs.append([key.strip().replace("-", "_"), value.strip()])
        elif pairs:
            pairs[-1][1] += "," + word.strip()
        else:
            raise ValueError(f"expected key=value after the material name, got {word!r}")
    values: dict[str, Any] = {}
    from celviewer.core.render.materials import OVERRIDE_KEYS, override_spec

    keys = OVERRIDE_KEYS
    for key, value in pairs:
        if key not in keys:
            raise ValueError(f"unknown material setting {key!r}; use one of "
                              f"{', '.join(keys)}")
        if key == "casts_lines":
            lowered = value.lower()
            if lowered not in ("yes", "no", "true", "false", "on", "off", "1", "0"):
                raise ValueError(f"casts_lines must be yes or no, got {value!r}")
            values[key] = lowered in ("yes", "true", "on", "1")
        elif key == "outline_width":
            try:
                values[key] = float(value)
            except ValueError:
                raise ValueError(f"outline_width must be a number, got {value!r}") from None
        elif key in ("shade_color", "outline_color"):
            try:
                values[key] = parse_color(value)
            except ValueError as error:
                raise ValueError(f"{key}: {error}") from None
        else:
            values[key] = value
        problem = override_spec(key).problem(values[key])
        if problem:
            raise ValueError(f"{key} {problem}")
    return name.strip(), values


def apply_material(settings: Settings, name: str, values: dict[str, Any]) -> None:
    """Set the overrides of material ``name``; ``ramp`` is resolved to its texels here."""
    from celviewer.core.render.materials import material_override

    override = material_override(settings, name, create=True)
    assert override is not None
    for key, value in values.items():
        if key == "ramp":
            if value.lower() in ("", "global"):
                override.ramp, override.ramp_texels = "", []
                continue
            from celviewer.core.shading.ggr import load_ramp_spec

            override.ramp_texels = load_ramp_spec(value).ramp.to_settings()
        setattr(override, key, value)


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


#: Flags that, repeated, make a comparison sheet (see ``_sheet_variants``).
_SHEET_FLAGS = ("--ramp",)


#: A repeated flag's values and how one value changes a cell's settings.
SheetAxis = tuple[list[str], Callable[[Settings, str], None]]


def _sheet_axes(args: argparse.Namespace) -> list[SheetAxis]:
    """The sheet flags given more than once. Each value goes through the same check and
    application as the flag given once."""
    axes: list[SheetAxis] = []
    for option in cli_options():
        values = getattr(args, "opt_" + "_".join(option.path))
        if option.flag in _SHEET_FLAGS and isinstance(values, list) and len(values) > 1:
            axes.append((values, lambda s, v, option=option: _apply_option(s, option, v)))
    if isinstance(args.look, list) and len(args.look) > 1:
        # First, so that the other axes' values apply over each look, as flags given with a
        # single --look win over it
        axes.insert(0, (args.look, lambda s, v: _apply_look_cell(args, s, v)))
    return axes


def _apply_look_cell(args: argparse.Namespace, settings: Settings, spec: str) -> None:
    """Make ``settings`` (a sheet cell) what ``--look spec`` alone resolves to: the look over
    the session, then every other flag; the cell keeps its mesh."""
    looked = resolve_settings(argparse.Namespace(**{**vars(args), "look": spec}))
    looked.mesh = settings.mesh
    for item in dataclasses.fields(Settings):
        setattr(settings, item.name, getattr(looked, item.name))


def _sheet_variants(args: argparse.Namespace, settings: Settings) -> list[Variant]:
    """The cells of a comparison sheet: one per value of each repeated sheet flag (their
    product where several are repeated), or the one picture."""
    from celviewer.export.sheet import Variant

    cells = [Variant("", settings)]
    for values, apply in _sheet_axes(args):
        grown = []
        for cell in cells:
            for value in values:
                variant = cell.settings.copy()
                apply(variant, value)
                label = " / ".join(filter(None, (cell.label, _variant_label(value))))
                grown.append(Variant(label, variant))
        cells = grown
    return cells


def _variant_label(value: str) -> str:
    """A preset's name as given; a ramp or look file by its name without the folder."""
    path = Path(value)
    return path.stem if path.suffix else value


def _expand_meshes(names: Sequence[str]) -> list[str]:
    """The meshes named, with patterns the shell did not expand (quoted, or on Windows)
    expanded in sorted order; a file whose name merely looks like a pattern is kept."""
    meshes: list[str] = []
    for name in names:
        if glob.has_magic(name) and not Path(name).exists():
            found = sorted(glob.glob(os.path.expanduser(name), recursive=True))
            if not found:
                raise CelviewerError(name, "no file matches this pattern")
            meshes.extend(found)
        else:
            meshes.append(name)
    return meshes


def _jobs(args: argparse.Namespace) -> list[Job]:
    from celviewer.export.jobs import Job
    from celviewer.export.plan import into_folder, needs_stem, output_kind

    args.output = into_folder(args.output, args.turntable)
    kind = output_kind(args.output, args.turntable)
    meshes = _expand_meshes(args.mesh) or [None]
    needs_stem(args.output, meshes)
    jobs = []
    for mesh in meshes:
        size = args.opt_export_size
        settings = resolve_settings(argparse.Namespace(**{**vars(args), "mesh": mesh}),
                                    aspect=(size[0] / size[1]) if size else 4 / 3)
        if settings.mesh.path is None:
            raise CelviewerError("no mesh given: name a mesh file or a --session that has one.")
        jobs.append(Job(settings.mesh.path, _sheet_variants(args, settings), args.output,
                        kind, args.turntable, settings.export.fps, args.force))
    return jobs


def _report(result: JobResult, job: Job) -> None:
    for warning in result.warnings:
        print(clean_message(f"celviewer: {warning}"), file=sys.stderr)
    if result.error is not None:
        print(clean_message(f"celviewer: {result.error}"), file=sys.stderr)
        return
    width, height = job.size
    what = f"{width}x{height}, {result.triangles} triangles"
    if job.is_sheet:
        what = f"a sheet of {len(job.variants)} cells of {what}"
    if job.turntable is not None:
        what = f"{job.turntable} frames, {what}"
    first = result.written[0]
    if len(result.written) > 1:
        print(clean_message(f"wrote {first} .. {result.written[-1].name} ({what})"))
    else:
        print(clean_message(f"wrote {first} ({what})"))


def run_render(argv: Sequence[str]) -> int:
    """Every output is planned and checked (formats, names, existing files) before the
    first is written; then one mesh renders here, several in worker processes."""
    args = build_render_parser().parse_args(argv)
    from celviewer.export.batch import default_jobs, run_batch
    from celviewer.export.jobs import check_job, run_job
    from celviewer.export.plan import check_outputs
    from celviewer.export.progress import ProgressBar

    jobs = _jobs(args)
    for job in jobs:
        check_job(job)
    check_outputs([(job.mesh, path) for job in jobs for path in job.outputs()], args.force)
    if len(jobs) == 1:  # errors propagate: one sentence and exit code 2, as always
        job = jobs[0]
        with ProgressBar(job.turntable or 1, Path(job.mesh).name, "frame") as bar:
            result = run_job(job, progress=lambda done, _total: bar.update(done))
        _report(result, job)
        return 0
    with ProgressBar(len(jobs), "meshes", "mesh") as bar:
        results = run_batch(jobs, args.jobs or default_jobs(),
                            on_done=lambda _result: bar.update(bar.done + 1))
    for result, job in zip(results, jobs, strict=True):
        _report(result, job)
    return EXIT_BAD_INPUT if any(result.error for result in results) else 0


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
        from celviewer.app.launch import run_viewer as open_window
    except Exception as error:  # pyglet connects to the X server at import time
        if "display" in type(error).__name__.lower():
            display = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
            raise CelviewerError(f"cannot connect to the display {display}; "
                                 f"{NO_DISPLAY_HINT}.") from None
        raise
    extra = {"watch": True} if args.watch else {}  # the window's own default otherwise
    return open_window(settings, session_path=args.session, **extra)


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
    if hasattr(signal, "SIGXFSZ") and threading.current_thread() is threading.main_thread():
        # past a file-size limit (ulimit -f) a write then fails with EFBIG, which is reported,
        # instead of the signal killing the process mid-write
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    try:
        if argv and argv[0] == "render":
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
    except KeyboardInterrupt:
        return exit_interrupted()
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
        code = exit_request.code
        return code if isinstance(code, int) else (0 if code is None else EXIT_BAD_INPUT)
    return code if write_stdout() else EXIT_BAD_INPUT


if __name__ == "__main__":
    raise SystemExit(main())
