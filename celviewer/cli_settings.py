"""The settings flags both commands take, one per declared option
(``celviewer.options.cli_options``) and the flags that are not one option, and the settings
they ask for. Precedence: defaults < session file < look < flags < per-material settings
(in the order given)."""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from celviewer import ASSETS_DIR
from celviewer.cli_flags import (
    CLEARED,
    SHEET_FLAGS,
    checked,
    flag_parser,
    optional_hint,
    parse_lines,
    parse_zoom,
    scalar_type,
)
from celviewer.cli_materials import add_material_flags, apply_material_steps
from celviewer.cli_values import parse_light, parse_view
from celviewer.core.errors import CelviewerError
from celviewer.core.render import camera as camera_math
from celviewer.core.render.camera import FIRST_AZIMUTH, FIRST_ELEVATION
from celviewer.core.userfiles import resolved
from celviewer.options import (
    LINE_TYPES,
    SPECS,
    CliOption,
    Light,
    Settings,
    assignments,
    cli_options,
    dotted,
    inapplicable,
    set_path,
    settings_problem,
    split_name,
)
from celviewer.session import load_session

if TYPE_CHECKING:
    from celviewer.core.io.opening import Opening

DEFAULT_SCENE = ASSETS_DIR / "default-scene.json"


def add_settings_flags(parser: argparse.ArgumentParser, repeatable: Sequence[str] = ()) -> None:
    """One flag per declared option, then the flags that are not one option; those in
    ``repeatable`` may be given several times (``celviewer render --ramp a --ramp b``: a
    comparison sheet)."""
    for option in cli_options():
        hint = scalar_type(option.type)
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
            parse = flag_parser(option)
            if parse is not None:
                # a declared parser words its refusal; argparse words a plain type's
                kwargs["type"] = checked(parse) if option.parse is not None else parse
            else:
                kwargs["metavar"] = "{" + ",".join(option.spec.choices or ()) + "}"
            if "default:" not in kwargs["help"]:
                default = _default_text(option) if option.default is not None else \
                    "the mesh's own"
                kwargs["help"] += f" (default: {default})"
            if optional_hint(option.type) and "none" not in kwargs["help"]:
                kwargs["help"] += "; none goes back to the default over a session's value"
        parser.add_argument(option.flag, **kwargs)
    parser.add_argument("--light", action="append", type=checked(parse_light), metavar="SPEC",
                        help="dir:X,Y,Z (vector toward the light) or point:X,Y,Z,R (position and "
                             "radius, unit-sphere space); repeat for several lights (default: "
                             "one key light from the camera's upper side)")
    add_material_flags(parser)
    parser.add_argument("--view", type=checked(parse_view), metavar="AZIMUTH,ELEVATION",
                        help="orbit the camera, in degrees; 0,0 looks at the front (+Z) "
                             f"(default for a mesh: {FIRST_AZIMUTH:g},{FIRST_ELEVATION:g}, "
                             "three-quarter front from above)")
    parser.add_argument("--zoom", type=checked(parse_zoom), metavar="FACTOR",
                        help="frame the mesh, then come closer by FACTOR (1 = framed, 2 = twice "
                             "as large, 0.5 = half as large; default: 1 for a mesh without a "
                             "session)")
    parser.add_argument("--lines", type=checked(parse_lines), metavar="TYPE,...",
                        help="line types drawn beside the silhouette: a comma list of "
                             f"{', '.join(LINE_TYPES)}, or none (default: boundary)")
    parser.add_argument("--session", metavar="FILE",
                        help="start from a saved session (default: none; without MESH, the "
                             "bundled default scene)")
    look_help = ("a look preset (article, nehe37, threejs-three-tone, threejs-five-tone, "
                 "mtoon, anime) or a saved look file: shading, ramp, light colours, outline, "
                 "lines and material looks; flags given with it win (default: none)")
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


def apply_option(settings: Settings, option: CliOption, value: Any) -> None:
    """Check ``value`` against its declaration, then set it (a ramp option through
    ``look.ramp_given``, a width whose 0 means off through ``options.assignments``)."""
    problem = option.spec.problem(value)
    if problem:
        raise CelviewerError(f"{option.flag} {problem}.")
    if option.path[0] == "ramp":
        from celviewer.look import ramp_given

        settings.ramp = ramp_given(settings.ramp, option.spec.name, value)
        return
    for name, assigned in assignments(option.spec.name, value):
        set_path(settings, split_name(name), assigned)




def resolve_settings(args: argparse.Namespace, aspect: float = 4 / 3,
                     warnings: list[str] | None = None) -> Settings:
    """Defaults < session file < look < flags < per-material settings. No mesh and no
    session means the default scene. A mesh without a session is seen from the first view
    (three-quarter front, above) or ``--view``, with the key light from that camera's upper
    side; it is framed by the unit sphere here (``aspect`` is the picture's) and by its
    projected bounds once it is read (``opening_of``). What is left out (a look file's scene
    options given per material, a flag whose option has no effect) is said in ``warnings``."""
    # ``celviewer render`` takes several meshes: these are the first one's settings
    mesh = (args.mesh[0] if args.mesh else None) if isinstance(args.mesh, list) else args.mesh
    session = _session_of(args)
    settings = load_session(session) if session else Settings()
    if session is None:
        camera_math.reset(settings.camera, aspect)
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
        if option.flag in SHEET_FLAGS and isinstance(value, list):
            value = value[0]  # a repeatable sheet flag: the first cell's value
        if value is CLEARED:
            set_path(settings, option.path, None)
        elif value is not None:
            apply_option(settings, option, value)
    if args.view:
        settings.camera.azimuth, settings.camera.elevation = args.view
    if args.light:
        settings.lights = list(args.light)
    elif session is None:  # the default key light, from the camera the user asked for
        settings.lights = [Light(vector=camera_math.key_light_vector(settings.camera))]
    if args.zoom is not None:
        camera_math.frame(settings.camera, aspect)
        settings.camera.distance /= args.zoom
    if args.lines is not None:
        for kind in LINE_TYPES:
            setattr(settings.lines, kind, kind in args.lines)
    apply_material_steps(settings, args.material_steps or [],
                         warnings if warnings is not None else [])
    problem = settings_problem(settings)  # e.g. --fov 0 or --outline nan
    if problem:
        path, text = problem
        raise CelviewerError(f"{_FLAGS.get(path) or dotted(path)} {text}.")
    if warnings is not None:
        warnings += ignored_flags(args, settings)
    return settings


def ignored_flags(args: argparse.Namespace, settings: Settings) -> list[str]:
    """A sentence for each flag given whose option has no effect with the settings asked for
    (``--outline-taper`` with a hull outline: ``options.inapplicable``)."""
    said = []
    for option in cli_options():
        if getattr(args, "opt_" + "_".join(option.path)) is None:
            continue
        reason = inapplicable(settings, option.spec.name)
        if reason is not None:
            said.append(f"{option.flag} has no effect: {reason}.")
    return said


def _session_of(args: argparse.Namespace) -> str | None:
    """The session the settings start from: the one given, the default scene where no mesh
    is, else none."""
    mesh = args.mesh[0] if isinstance(args.mesh, list) and args.mesh else args.mesh
    return args.session or (None if mesh else str(DEFAULT_SCENE))


def given_options(args: argparse.Namespace) -> tuple[str, ...] | None:
    """The options the command line sets explicitly, which win over the look a file opens
    in (``core.io.opening``): each flag given, every look option where ``--look`` is given;
    None where a session is given (it wins whole)."""
    if getattr(args, "session", None):
        return None
    given = [option.spec.name for option in cli_options()
             if getattr(args, "opt_" + "_".join(option.path), None) is not None]
    if getattr(args, "look", None):
        given += [name for name in SPECS if "look" in (SPECS[name].roles or ())]
    if getattr(args, "lines", None) is not None:
        given += [f"lines.{kind}" for kind in LINE_TYPES]
    return tuple(dict.fromkeys(given))


def opening_of(args: argparse.Namespace) -> Opening:
    """What is left to the file when the mesh arrives (``core.io.opening``): without a
    session, its opening look (the options given, ``given_options``, winning), its framing
    (times ``--zoom``) and the key light (unless ``--light`` was given); with a session (the
    default scene's too), only the framing ``--zoom`` asks for."""
    from celviewer.core.io.opening import KEEP, Opening  # the readers: not on every start

    zoom = args.zoom
    given = given_options(args)
    if given is None or _session_of(args) is not None:
        return dataclasses.replace(KEEP, zoom=zoom)
    return Opening(given=given, zoom=1.0 if zoom is None else zoom, key_light=not args.light)


#: The flag that writes each checked field, for error sentences.
_FLAGS: dict[tuple[str, ...], str] = {
    **{option.path: option.flag for option in cli_options()},
    ("lights",): "--light",
    ("camera", "azimuth"): "--view",
    ("camera", "elevation"): "--view",
}
