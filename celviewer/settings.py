"""The settings tree: the single source of truth for everything a user can change.

The window's panels, the CLI flags and the session files all read and write
these dataclasses. Precedence follows f3d: defaults < session file < CLI.

Options that the CLI exposes declare their flag here, once, in the field's
metadata (``cli=``, ``help=``, optional ``parse=`` for values that are not a
plain scalar); ``celviewer.cli`` builds its parser from that table.
"""

from __future__ import annotations

import dataclasses
import json
import math
import types
import typing
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from celviewer.core.errors import SessionError
from celviewer.core.files import atomic_write_text

SESSION_VERSION = 1
#: A session is a few kilobytes; refuse to read anything absurdly large into memory.
MAX_SESSION_BYTES = 64 * 1024 * 1024
SESSION_FORMAT = "celviewer-session"

Vec3 = tuple[float, float, float]
Color3 = tuple[float, float, float]
Color4 = tuple[float, float, float, float]

ShadingMode = Literal["flat", "cel", "textured"]
LightingPath = Literal["pixel", "vertex"]
CombineMode = Literal["max", "sum"]
OutlineMethod = Literal["silhouette", "backface", "hull"]
HullUnits = Literal["screen", "world"]
Projection = Literal["perspective", "orthographic"]
LightKind = Literal["directional", "point"]

#: The GPU path keeps lights in a fixed-size uniform array.
MAX_LIGHTS = 64


def _floats(text: str, count: int, what: str) -> tuple[float, ...]:
    parts = [p for p in text.replace(" ", "").split(",") if p]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise ValueError(f"{what} needs {count} comma-separated numbers, got {text!r}") from None
    if len(values) != count:
        raise ValueError(f"{what} needs {count} comma-separated numbers, got {text!r}")
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"{what} must be finite numbers, got {text!r}")
    return values


def parse_size(text: str) -> tuple[int, int]:
    """``"WxH"`` to ``(W, H)``."""
    try:
        w_text, h_text = text.lower().split("x")
        width, height = int(w_text), int(h_text)
    except ValueError:
        raise ValueError(f"size must look like 800x600, got {text!r}") from None
    if not (1 <= width <= 16384 and 1 <= height <= 16384):
        raise ValueError(f"size must be between 1x1 and 16384x16384, got {text!r}")
    return width, height


def parse_color(text: str) -> Color4:
    """``#rrggbb``, ``#rrggbbaa``, ``R,G,B`` or ``R,G,B,A`` (0..1) to RGBA."""
    text = text.strip()
    if text.startswith("#"):
        digits = text[1:]
        if len(digits) not in (6, 8) or any(c not in "0123456789abcdefABCDEF" for c in digits):
            raise ValueError(f"colour must look like #rrggbb, got {text!r}")
        values = [int(digits[i : i + 2], 16) / 255.0 for i in range(0, len(digits), 2)]
    else:
        parts = text.split(",")
        values = list(_floats(text, len(parts), "colour"))
        if len(values) not in (3, 4):
            raise ValueError(f"colour needs 3 or 4 numbers, got {text!r}")
    if len(values) == 3:
        values.append(1.0)
    if not all(0.0 <= v <= 1.0 for v in values):
        raise ValueError(f"colour components must be in 0..1, got {text!r}")
    return (values[0], values[1], values[2], values[3])


def parse_view(text: str) -> tuple[float, float]:
    azimuth, elevation = _floats(text, 2, "view")
    return azimuth, elevation


@dataclass
class Light:
    """A directional light (``vector`` points toward the light) or a
    positional light at ``vector`` whose reach ends at ``radius`` (2.3.2)."""

    kind: LightKind = "directional"
    vector: Vec3 = (0.45, 0.55, 0.7)
    radius: float = 2.0
    enabled: bool = True


def parse_light(text: str) -> Light:
    """``dir:X,Y,Z`` or ``point:X,Y,Z,R`` (unit-sphere space)."""
    kind, _, rest = text.partition(":")
    kind = kind.strip().lower()
    if kind in ("dir", "directional"):
        x, y, z = _floats(rest, 3, "a directional light")
        if x == y == z == 0:
            raise ValueError("a directional light needs a non-zero direction")
        return Light(kind="directional", vector=(x, y, z))
    if kind in ("point", "pos", "positional"):
        x, y, z, r = _floats(rest, 4, "a point light")
        if r <= 0:
            raise ValueError(f"a point light needs a positive radius, got {r:g}")
        return Light(kind="point", vector=(x, y, z), radius=r)
    raise ValueError(f"a light must look like dir:X,Y,Z or point:X,Y,Z,R, got {text!r}")


def opt(default: Any = dataclasses.MISSING, *, cli: str | None = None, help: str = "",
        parse: Callable[[str], Any] | None = None, factory: Callable[[], Any] | None = None,
        metavar: str | None = None) -> Any:
    """A dataclass field that also declares its command-line flag."""
    metadata = {"cli": cli, "help": help, "parse": parse, "metavar": metavar}
    if factory is not None:
        return field(default_factory=factory, metadata=metadata)
    return field(default=default, metadata=metadata)


@dataclass
class MeshSettings:
    path: str | None = None
    texture: str | None = opt(None, cli="--texture", metavar="FILE",
                              help="base-colour texture for a mesh with UVs but no material")
    crease_angle: float = opt(60.0, cli="--crease-angle", metavar="DEG",
                              help="split normals at edges sharper than this (0 turns it off)")


@dataclass
class ShadingSettings:
    mode: ShadingMode = opt("cel", cli="--mode",
                            help="flat (2.1), cel (2.2) or textured cel shading (3.1)")
    lighting: LightingPath = opt("pixel", cli="--lighting",
                                 help="evaluate N.L per pixel, or per vertex as the article does")
    combine: CombineMode = opt("max", cli="--combine",
                               help="several lights: the brightest wins (6), or sum then quantise")
    base_color: Color4 = opt((0.95, 0.66, 0.42, 1.0), cli="--base-color", parse=parse_color,
                             metavar="COLOR", help="colour of a mesh without vertex colours")
    band_softness: float = opt(0.0, cli="--band-softness", metavar="PX",
                               help="anti-alias band edges over this many pixels "
                                    "(0: hard edges, as in the article)")


@dataclass
class RampSettings:
    """The sharp lighting map: ``texels`` as RGB triples in [0, 1]."""

    texels: list[Color3] = field(default_factory=lambda: _preset_texels("article"))
    source: str = opt("article", cli="--ramp", metavar="PRESET|FILE",
                      help="a ramp preset name, or a .png, .txt or .json ramp file")


def _preset_texels(name: str) -> list[Color3]:
    from celviewer.core.shading.ramp import PRESETS  # the ramp module imports nothing from here

    return PRESETS[name].to_settings()


@dataclass
class OutlineSettings:
    enabled: bool = True
    width: float = opt(3.0, cli="--outline", metavar="PX",
                       help="outline thickness in pixels at the silhouette (0 turns it off)")
    color: Color4 = opt((0.0, 0.0, 0.0, 1.0), cli="--outline-color", parse=parse_color,
                        metavar="COLOR", help="outline colour")
    method: OutlineMethod = opt("silhouette", cli="--outline-method",
                                help="silhouette: every edge between a front- and a back-facing "
                                     "triangle (the article's rule, 2.4.1); backface: the "
                                     "article's back-face wireframe trick (2.4.2); hull: "
                                     "inverted hull")
    hull_units: HullUnits = opt("screen", cli="--hull-units",
                                help="inverted hull width in screen pixels or world units")
    hull_world_width: float = opt(0.01, cli="--hull-world-width", metavar="UNITS",
                                  help="inverted hull width in unit-sphere units")


@dataclass
class ViewSettings:
    background: Color4 = opt((0.7, 0.7, 0.7, 1.0), cli="--background", parse=parse_color,
                             metavar="COLOR", help="background colour (#rrggbb or R,G,B[,A])")
    transparent: bool = opt(False, cli="--transparent",
                            help="transparent background in exported PNGs")
    msaa: int = opt(4, cli="--msaa", metavar="N", help="multisampling: 0, 2 or 4 samples")


@dataclass
class CameraSettings:
    """An orbit camera around ``target``; azimuth 0, elevation 0 looks from +Z."""

    azimuth: float = 0.0
    elevation: float = 0.0
    distance: float = 3.6
    target: Vec3 = (0.0, 0.0, 0.0)
    fov: float = opt(38.0, cli="--fov", metavar="DEG", help="vertical field of view")
    projection: Projection = opt("perspective", cli="--projection", help="camera projection")


@dataclass
class ExportSettings:
    size: tuple[int, int] = opt((800, 600), cli="--size", parse=parse_size, metavar="WxH",
                                help="image size")
    folder: str = "screenshots"
    include_gui: bool = False


@dataclass
class Settings:
    mesh: MeshSettings = field(default_factory=MeshSettings)
    shading: ShadingSettings = field(default_factory=ShadingSettings)
    ramp: RampSettings = field(default_factory=RampSettings)
    lights: list[Light] = field(default_factory=lambda: [Light()])
    outline: OutlineSettings = field(default_factory=OutlineSettings)
    view: ViewSettings = field(default_factory=ViewSettings)
    camera: CameraSettings = field(default_factory=CameraSettings)
    export: ExportSettings = field(default_factory=ExportSettings)

    def copy(self) -> Settings:
        return from_dict(to_dict(self))


# --- the CLI table ---------------------------------------------------------------------------


@dataclass(frozen=True)
class CliOption:
    """One command-line flag and the settings field it writes."""

    flag: str
    path: tuple[str, ...]
    type: Any
    help: str
    parse: Callable[[str], Any] | None
    metavar: str | None
    default: Any


def cli_options() -> list[CliOption]:
    """Every settings field that declares a flag, in declaration order."""
    options: list[CliOption] = []
    for section in dataclasses.fields(Settings):
        section_type = _hints(Settings)[section.name]
        if not dataclasses.is_dataclass(section_type):
            continue
        hints = _hints(section_type)
        defaults = section_type()
        for f in dataclasses.fields(section_type):
            flag = f.metadata.get("cli")
            if flag:
                options.append(CliOption(flag, (section.name, f.name), hints[f.name],
                                         f.metadata.get("help", ""), f.metadata.get("parse"),
                                         f.metadata.get("metavar"), getattr(defaults, f.name)))
    return options


def set_path(settings: Settings, path: tuple[str, ...], value: Any) -> None:
    target: Any = settings
    for name in path[:-1]:
        target = getattr(target, name)
    setattr(target, path[-1], value)


def get_path(settings: Settings, path: tuple[str, ...]) -> Any:
    target: Any = settings
    for name in path:
        target = getattr(target, name)
    return target


# --- (de)serialisation ---------------------------------------------------------------------------


def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def to_dict(obj: Any) -> Any:
    """A JSON-ready copy of a settings object (tuples become lists)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    return obj


def _convert(value: Any, hint: Any, where: str) -> Any:
    """Check ``value`` (from JSON) against ``hint`` and convert it."""
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        non_none = [a for a in args if a is not type(None)]
        return _convert(value, non_none[0], where)
    if origin is Literal:
        if value not in args:
            choices = ", ".join(repr(a) for a in args)
            raise SessionError(f"{where} must be one of {choices}, got {value!r}")
        return value
    if dataclasses.is_dataclass(hint):
        if not isinstance(value, dict):
            raise SessionError(f"{where} must be an object, got {type(value).__name__}")
        return _from_mapping(hint, value, where)
    if origin is tuple:
        if not isinstance(value, list) or len(value) != len(args):
            raise SessionError(f"{where} must be a list of {len(args)} values, got {value!r}")
        pairs = enumerate(zip(value, args, strict=True))
        return tuple(_convert(v, a, f"{where}[{i}]") for i, (v, a) in pairs)
    if origin is list:
        if not isinstance(value, list):
            raise SessionError(f"{where} must be a list, got {type(value).__name__}")
        return [_convert(v, args[0], f"{where}[{i}]") for i, v in enumerate(value)]
    if hint is bool:
        if not isinstance(value, bool):
            raise SessionError(f"{where} must be true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise SessionError(f"{where} must be an integer, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise SessionError(f"{where} must be a finite number, got {value!r}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise SessionError(f"{where} must be a string, got {value!r}")
        return value
    return value


def _from_mapping(cls: type, data: dict[str, Any], where: str) -> Any:
    hints = _hints(cls)
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise SessionError(f"{where} has unknown key {unknown[0]!r}")
    kwargs = {name: _convert(value, hints[name], f"{where}.{name}" if where else name)
              for name, value in data.items()}
    return cls(**kwargs)


def from_dict(data: dict[str, Any]) -> Settings:
    """Settings from a dict; missing keys take their defaults."""
    return _from_mapping(Settings, data, "")


def iter_sections(settings: Settings) -> Iterator[tuple[str, Any]]:
    for f in dataclasses.fields(settings):
        yield f.name, getattr(settings, f.name)


# --- value checks ----------------------------------------------------------------------------

#: Largest coordinate accepted for lights and the camera (the mesh fits in the unit sphere).
MAX_COORDINATE = 1e6


def _range_problem(value: float, low: float, high: float, unit: str = "") -> str | None:
    if not (math.isfinite(value) and low <= value <= high):
        return f"must be between {low:g} and {high:g}{unit}, got {value!r}"
    return None


def settings_problem(settings: Settings) -> tuple[tuple[str, ...], str] | None:
    """The first value that is of the right type but unusable (a 0 degree field of view, a
    ramp of one texel, a colour component of 5), as ``(field path, problem)``; None if all is
    well. Sessions and command-line flags are both checked with this."""
    checks: list[tuple[tuple[str, ...], str | None]] = []

    def colour(path: tuple[str, ...], value: tuple[float, ...]) -> None:
        bad = [v for v in value if not (math.isfinite(v) and 0.0 <= v <= 1.0)]
        checks.append((path, f"must have components in 0..1, got {list(value)}" if bad else None))

    def vector(path: tuple[str, ...], value: tuple[float, ...]) -> None:
        bad = [v for v in value if not (math.isfinite(v) and abs(v) <= MAX_COORDINATE)]
        checks.append((path, f"must have coordinates within +-{MAX_COORDINATE:g}, got "
                             f"{list(value)}" if bad else None))

    checks.append((("mesh", "crease_angle"),
                   _range_problem(settings.mesh.crease_angle, -360.0, 360.0, " degrees")))
    colour(("shading", "base_color"), settings.shading.base_color)
    checks.append((("shading", "band_softness"),
                   _range_problem(settings.shading.band_softness, 0.0, 64.0, " pixels")))
    try:
        from celviewer.core.shading.ramp import Ramp, RampError

        Ramp.from_settings(settings.ramp.texels)
        checks.append((("ramp", "texels"), None))
    except RampError as error:
        checks.append((("ramp", "texels"), f"are not usable: {str(error).rstrip('.')}"))
    for index, light in enumerate(settings.lights):
        path = ("lights", f"[{index}]")
        vector((*path, "vector"), light.vector)
        checks.append(((*path, "radius"), _range_problem(light.radius, 0.0, MAX_COORDINATE)))
    checks.append((("outline", "width"), _range_problem(settings.outline.width, 0.0, 64.0,
                                                       " pixels")))
    colour(("outline", "color"), settings.outline.color)
    checks.append((("outline", "hull_world_width"),
                   _range_problem(settings.outline.hull_world_width, 0.0, 10.0)))
    colour(("view", "background"), settings.view.background)
    if settings.view.msaa not in (0, 1, 2, 4):
        checks.append((("view", "msaa"), f"must be 0, 2 or 4, got {settings.view.msaa}"))
    camera = settings.camera
    checks.append((("camera", "fov"), _range_problem(camera.fov, 1.0, 179.0, " degrees")))
    checks.append((("camera", "distance"), _range_problem(camera.distance, 1e-3,
                                                          MAX_COORDINATE)))
    vector(("camera", "target"), camera.target)
    for name in ("azimuth", "elevation"):
        angle = getattr(camera, name)
        checks.append((("camera", name), None if math.isfinite(angle) else
                       f"must be a finite number of degrees, got {angle!r}"))
    width, height = settings.export.size
    if not (1 <= width <= 16384 and 1 <= height <= 16384):
        checks.append((("export", "size"), f"must be between 1x1 and 16384x16384, got "
                                           f"{width}x{height}"))
    for path, text in ((("mesh", "path"), settings.mesh.path),
                       (("mesh", "texture"), settings.mesh.texture),
                       (("ramp", "source"), settings.ramp.source),
                       (("export", "folder"), settings.export.folder)):
        if text and "\0" in text:
            checks.append((path, "must not contain a NUL character"))
    for path, problem in checks:
        if problem:
            return path, problem
    return None


def _dotted(path: tuple[str, ...]) -> str:
    return ".".join(path).replace(".[", "[")


# --- session files ---------------------------------------------------------------------------


def session_to_json(settings: Settings, base_dir: Path | None = None) -> str:
    """A versioned JSON session. Paths are stored relative to ``base_dir`` when possible,
    so a session saved next to its mesh keeps working when the folder moves."""
    data = to_dict(settings)
    if base_dir is not None:
        for key in ("path", "texture"):
            value = data["mesh"][key]
            if value:
                data["mesh"][key] = _relative_to(Path(value), base_dir)
    return json.dumps({"format": SESSION_FORMAT, "version": SESSION_VERSION, **data}, indent=2)


def _relative_to(path: Path, base_dir: Path) -> str:
    try:
        return str(path.resolve().relative_to(base_dir.resolve()))
    except ValueError:
        return str(path.resolve())


def save_session(settings: Settings, path: str | Path) -> None:
    target = Path(path)
    atomic_write_text(target, session_to_json(settings, target.parent) + "\n")


def load_session(path: str | Path) -> Settings:
    """Read a session file; every problem is a ``SessionError`` naming the file."""
    source = Path(path)
    name = source.name
    try:
        if source.is_file() and source.stat().st_size > MAX_SESSION_BYTES:
            raise SessionError(f"{name}: is {source.stat().st_size // (1024 * 1024)} MB, far too "
                               "large to be a session file.")
        text = source.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SessionError(f"{name}: no such session file.") from None
    except IsADirectoryError:
        raise SessionError(f"{name}: is a folder, not a session file.") from None
    except UnicodeDecodeError:
        raise SessionError(f"{name}: is not a text file, so not a celviewer session.") from None
    except OSError as error:
        raise SessionError(f"{name}: cannot be read ({error.strerror}).") from None
    if not text.strip():
        raise SessionError(f"{name}: the session file is empty.")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise SessionError(f"{name}: is not valid JSON (line {error.lineno}: {error.msg}).") \
            from None
    except RecursionError:
        raise SessionError(f"{name}: is not valid JSON (nested too deeply).") from None
    except ValueError:  # Python refuses integers of more than 4300 digits
        raise SessionError(f"{name}: is not valid JSON (a number is too long).") from None
    if not isinstance(data, dict) or data.get("format") != SESSION_FORMAT:
        raise SessionError(f"{name}: is not a celviewer session "
                           f"(no \"format\": \"{SESSION_FORMAT}\").")
    version = data.pop("version", None)
    data.pop("format")
    if not isinstance(version, int) or isinstance(version, bool):
        raise SessionError(f"{name}: has no session version.")
    if version > SESSION_VERSION:
        raise SessionError(f"{name}: was written by a newer celviewer (session version {version}, "
                           f"this one reads up to {SESSION_VERSION}).")
    if version < 1:
        raise SessionError(f"{name}: has an unknown session version {version}.")
    try:
        settings = from_dict(data)
    except SessionError as error:
        raise SessionError(f"{name}: {error}.") from None
    if len(settings.lights) > MAX_LIGHTS:
        raise SessionError(f"{name}: has {len(settings.lights)} lights; at most {MAX_LIGHTS} "
                           "are drawn.")
    problem = settings_problem(settings)
    if problem:
        raise SessionError(f"{name}: {_dotted(problem[0])} {problem[1]}.")
    for key in ("path", "texture"):
        value = getattr(settings.mesh, key)
        if value and not Path(value).is_absolute():
            setattr(settings.mesh, key, str((source.parent / value).resolve()))
    return settings
