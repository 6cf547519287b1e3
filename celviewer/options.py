"""Every option a user can change, declared once.

The dataclasses below are the settings tree the renderer reads. Each field that a
user can set carries one declaration (``opt``): its default, CLI flag and help, the
values it accepts (``valid`` range, ``choices`` or a composite ``check``) and, where
the window offers a narrower slider than what is valid, that range (``gui``). The
session loader, the command line and the window's widgets all derive their checks,
flags, slider bounds and combo items from these declarations, so a value is accepted
or refused everywhere with the same sentence. Adding a setting is one declaration
plus its use in the renderer.

This module imports nothing from celviewer: ``core`` builds on it, and the session
files, the CLI and the app build on ``core``.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

Vec3 = tuple[float, float, float]
Color3 = tuple[float, float, float]
Color4 = tuple[float, float, float, float]

ShadingMode = Literal["flat", "cel", "textured"]
LightingPath = Literal["pixel", "vertex"]
CombineMode = Literal["max", "sum"]
OutlineMethod = Literal["silhouette", "backface", "hull"]
HullUnits = Literal["screen", "world"]
Projection = Literal["perspective", "orthographic"]
WindowAntialias = Literal["msaa2", "fxaa", "export"]
LightKind = Literal["directional", "point"]
UpAxis = Literal["+y", "-y", "+z", "-z", "+x", "-x"]
#: How a ramp's stops blend (Blender ColorRamp's names; ``core.shading.stops`` bakes them).
RampInterpolation = Literal["constant", "linear", "ease"]
#: A ramp stop: position in 0..1 along N.L, and its colour.
RampStop = tuple[float, tuple[float, float, float]]

#: The GPU path keeps lights in a fixed-size uniform array.
MAX_LIGHTS = 64
#: Largest coordinate accepted for lights and the camera (the mesh fits in the unit sphere).
MAX_COORDINATE = 1e6
#: Largest image side, for exports and screenshots.
MAX_IMAGE_SIDE = 16384
#: A ramp's texel count (article 2.2.1 uses 16).
MIN_TEXELS = 2
MAX_TEXELS = 256
#: The article's ramp (2.2.1): 1x16 texels in three tones, as ``(length, grey)`` runs. The
#: default ramp and ``core.ramp``'s "article" preset are both built from it.
ARTICLE_RAMP_RUNS: tuple[tuple[int, float], ...] = ((4, 0.2), (6, 0.5), (6, 1.0))


class OptionError(ValueError):
    """A value of the wrong type or out of range; ``str()`` is the problem, without the
    file or flag it came from (the caller adds those)."""


def article_texels() -> list[Color3]:
    """The default ramp: the article's three tones, as ``RampSettings.texels``."""
    return [(grey, grey, grey) for length, grey in ARTICLE_RAMP_RUNS for _ in range(length)]


def article_stops() -> list[RampStop]:
    """The same ramp as constant stops, one at each band's start."""
    starts = [sum(length for length, _ in ARTICLE_RAMP_RUNS[:k]) for k in range(3)]
    return [(start / 16, (grey,) * 3)
            for start, (_, grey) in zip(starts, ARTICLE_RAMP_RUNS, strict=True)]


# --- composite value checks ----------------------------------------------------------------------
# Each takes the value and the declared range of its components, and returns the problem as
# a phrase that follows the field's name ("must be ..."), or None.

Bounds = tuple[float, float]
_UNIT: Bounds = (0.0, 1.0)
_COORDINATES: Bounds = (-MAX_COORDINATE, MAX_COORDINATE)


def colour_problem(value: tuple[float, ...], valid: Bounds = _UNIT) -> str | None:
    low, high = valid
    if all(math.isfinite(v) and low <= v <= high for v in value):
        return None
    return f"must have components in {low:g}..{high:g}, got {list(value)}"


def vector_problem(value: tuple[float, ...], valid: Bounds = _COORDINATES) -> str | None:
    """Coordinates within ``valid``, written as ``+-high`` (the range is symmetric)."""
    low, high = valid
    if all(math.isfinite(v) and low <= v <= high for v in value):
        return None
    return f"must have coordinates within +-{high:g}, got {list(value)}"


def size_problem(value: tuple[int, int], valid: Bounds) -> str | None:
    width, height = value
    low, high = int(valid[0]), int(valid[1])
    if low <= width <= high and low <= height <= high:
        return None
    return f"must be between {low}x{low} and {high}x{high}, got {width}x{height}"


def texels_problem(texels: list[Color3], valid: Bounds = _UNIT) -> str | None:
    """The checks ``core.ramp.Ramp`` makes, worded as it words them."""
    count = len(texels)
    if count < MIN_TEXELS or count > MAX_TEXELS:
        plural = "texel" if count == 1 else "texels"
        return (f"are not usable: the ramp has {count} {plural}; a ramp needs {MIN_TEXELS} "
                f"to {MAX_TEXELS}")
    for k, texel in enumerate(texels):
        for value in texel:
            if not math.isfinite(value):
                return f"are not usable: ramp texel {k} is {float(value)}, not a finite number"
            if not valid[0] <= value <= valid[1]:
                return (f"are not usable: ramp texel {k} has value {value:g}, outside "
                        f"{valid[0]:g}..{valid[1]:g}")
    return None


def stops_problem(stops: list[RampStop], valid: Bounds = _UNIT) -> str | None:
    """Stops may come in any order (the bake sorts them); none means explicit texels."""
    if len(stops) > MAX_TEXELS:
        return f"must be at most {MAX_TEXELS} stops, got {len(stops)}"
    for k, (position, colour) in enumerate(stops):
        if not (math.isfinite(position) and valid[0] <= position <= valid[1]):
            return f"must have positions in 0..1, got stop {k} at {position!r}"
        if not all(math.isfinite(c) and valid[0] <= c <= valid[1] for c in colour):
            return f"must have colour components in 0..1, got stop {k} coloured {list(colour)}"
    return None


def text_problem(value: str | None, valid: Bounds | None = None) -> str | None:
    return "must not contain a NUL character" if value and "\0" in value else None


def _range_problem(value: float, low: float, high: float, unit: str) -> str | None:
    if math.isfinite(value) and low <= value <= high:
        return None
    return f"must be between {low:g} and {high:g}{' ' + unit if unit else ''}, got {value!r}"


# --- declarations --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Spec:
    """One declared field. ``name`` is its dotted path ("outline.width", "lights.radius"
    for every light)."""

    name: str = ""
    default: Any = None
    cli: str | None = None
    help: str = ""
    metavar: str | None = None
    #: Text to value for the CLI, for values that are not a plain scalar.
    parse: Callable[[str], Any] | None = None
    #: The accepted range: of the value, or of each component where ``check`` is given.
    valid: tuple[float, float] | None = None
    gui: tuple[float, float] | None = None
    unit: str = ""
    choices: tuple[Any, ...] | None = None
    #: The choices the window offers, where fewer than the valid ones.
    gui_choices: tuple[Any, ...] | None = None
    #: How a refusal names the choices, where the choice list reads badly ("0, 2 or 4").
    choices_text: str | None = None
    #: The check of a composite value: ``check(value, valid)``.
    check: Callable[[Any, Any], str | None] | None = None
    hint: Any = None

    @property
    def valid_range(self) -> tuple[float, float]:
        """What is accepted (of each component, for a composite); unbounded where only
        finiteness is required."""
        return self.valid or (-math.inf, math.inf)

    @property
    def gui_range(self) -> tuple[float, float]:
        """The slider's range: the declared GUI range, else the valid one."""
        bounds = self.gui or self.valid
        if bounds is None:
            raise LookupError(f"{self.name} declares no range")
        return bounds

    @property
    def gui_items(self) -> tuple[Any, ...]:
        """The choices the window offers, in its order."""
        items = self.gui_choices or self.choices
        if items is None:
            raise LookupError(f"{self.name} declares no choices")
        return items

    def problem(self, value: Any) -> str | None:
        """Why ``value`` (already of the field's type) is unusable, or None."""
        if self.choices is not None:
            if value in self.choices and type(value) is type(self.choices[0]):
                return None
            if self.choices_text:
                return f"must be {self.choices_text}, got {value!r}"
            names = ", ".join(repr(c) for c in self.choices)
            return f"must be one of {names} (invalid choice: {value!r})"
        if self.check is not None:  # composites: ``valid`` is then each component's range
            return self.check(value, self.valid)
        if self.valid is not None:
            return _range_problem(value, self.valid[0], self.valid[1], self.unit)
        if isinstance(value, float) and not math.isfinite(value):
            return f"must be a finite number{' of ' + self.unit if self.unit else ''}, " \
                   f"got {value!r}"
        return None


def opt(default: Any = None, *, factory: Callable[[], Any] | None = None, **declaration: Any) \
        -> Any:
    """A dataclass field with its declaration (see ``Spec``) in the metadata."""
    metadata = {"spec": Spec(default=factory() if factory else default, **declaration)}
    if factory is not None:
        return field(default_factory=factory, metadata=metadata)
    return field(default=default, metadata=metadata)


# --- CLI text parsers -----------------------------------------------------------------------------
# Syntax only, then the declared check: a value is refused for the same reason everywhere.


def _floats(text: str, count: int, what: str) -> tuple[float, ...]:
    parts = [p for p in text.replace(" ", "").split(",") if p]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise ValueError(f"{what} needs {count} comma-separated numbers, got {text!r}") from None
    if len(values) != count:
        raise ValueError(f"{what} needs {count} comma-separated numbers, got {text!r}")
    return values


def parse_size(text: str) -> tuple[int, int]:
    """``"WxH"`` to ``(W, H)``."""
    try:
        w_text, h_text = text.lower().split("x")
        size = int(w_text), int(h_text)
    except ValueError:
        raise ValueError(f"size must look like 800x600, got {text!r}") from None
    problem = spec("export.size").problem(size)
    if problem:
        raise ValueError(f"size {problem}")
    return size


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
    colour = (values[0], values[1], values[2], values[3])
    problem = colour_problem(colour)
    if problem:
        raise ValueError(f"colour {problem}")
    return colour


def parse_stops(text: str) -> list[RampStop]:
    """``"P:COLOR,P:COLOR"``: each COLOR ``#rrggbb``, a grey, or ``R G B`` (0..1)."""
    stops: list[RampStop] = []
    for part in (p for p in text.split(",") if p.strip()):
        position_text, sep, colour_text = part.partition(":")
        try:
            position = float(position_text)
            if colour_text.strip().startswith("#"):
                colour = parse_color(colour_text)[:3]
            else:
                values = [float(v) for v in colour_text.split()]
                colour = tuple(values * 3 if len(values) == 1 else values)
            if not sep or len(colour) != 3:
                raise ValueError
        except ValueError:
            raise ValueError(f"ramp stops must look like 0:#303030,0.5:#909090 (position:colour"
                             f"), got {part.strip()!r}") from None
        stops.append((position, (colour[0], colour[1], colour[2])))
    problem = stops_problem(stops)
    if problem:
        raise ValueError(f"stops {problem}")
    return stops


# --- the settings tree ---------------------------------------------------------------------------
@dataclass
class Light:
    """A directional light (``vector`` toward it) or a positional light at ``vector`` reaching
    ``radius`` (2.3.2); ``color`` x ``intensity`` scales its N.L before the ramp lookup."""

    kind: LightKind = opt("directional")
    vector: Vec3 = opt((0.45, 0.55, 0.7), check=vector_problem,
                       valid=_COORDINATES, gui=(-20.0, 20.0))
    radius: float = opt(2.0, valid=(0.0, MAX_COORDINATE), gui=(0.02, 50.0))
    enabled: bool = opt(True)
    color: Color3 = opt((1.0, 1.0, 1.0), check=colour_problem, valid=_UNIT)
    intensity: float = opt(1.0, valid=(0.0, 16.0), gui=(0.0, 4.0))


def light_problem(light: Light) -> tuple[str, str] | None:
    """What makes a light unusable as a whole, as ``(field, problem)``: each field's own
    check, then a directional light without a direction or a point light without reach."""
    for name in ("kind", "vector", "radius", "color", "intensity"):
        problem = LIGHT_SPECS[name].problem(getattr(light, name))
        if problem:
            return name, problem
    if light.kind == "directional" and not any(light.vector):
        return "vector", "must not be zero for a directional light"
    if light.kind == "point" and light.radius <= 0:
        return "radius", f"must be above 0 for a point light, got {light.radius!r}"
    return None


@dataclass
class MeshSettings:
    path: str | None = opt(None, check=text_problem)
    texture: str | None = opt(None, cli="--texture", metavar="FILE", check=text_problem,
                              help="base-colour texture for a mesh with UVs but no material")
    crease_angle: float = opt(60.0, cli="--crease-angle", metavar="DEG", valid=(-360.0, 360.0),
                              gui=(0.0, 180.0), unit="degrees",
                              help="split normals at edges sharper than this (0 turns it off)")
    up: UpAxis = opt("+y", cli="--up", help="the model's up axis; +z stands a Z-up mesh upright")


@dataclass
class ShadingSettings:
    mode: ShadingMode = opt("cel", cli="--mode",
                            help="flat: unlit; cel: bands of the ramp; textured: texture in bands")
    lighting: LightingPath = opt("pixel", cli="--lighting",
                                 help="evaluate N.L per pixel, or per vertex as the article does")
    combine: CombineMode = opt("max", cli="--combine",
                               help="several lights: max, the brightest wins, or sum, banded once")
    base_color: Color4 = opt((0.95, 0.66, 0.42, 1.0), cli="--base-color", parse=parse_color,
                             metavar="COLOR", check=colour_problem, valid=_UNIT,
                             help="colour of a mesh without vertex colours")
    band_softness: float = opt(0.0, cli="--band-softness", metavar="PX", valid=(0.0, 64.0),
                               unit="pixels",
                               help="anti-alias band edges over this many pixels "
                                    "(0: hard edges, as in the article)")
    shade_color: Color4 | None = opt(None, cli="--shade-color", metavar="COLOR", valid=_UNIT,
        parse=lambda text: None if text.strip().lower() == "none" else parse_color(text),
        check=lambda value, valid: None if value is None else colour_problem(value, valid),
        help="MToon's shade colour, mixed in by the ramp value (none: ramp x colour)")


@dataclass
class HighlightSettings:
    size: float = opt(0.0, cli="--highlight", metavar="SIZE", valid=(0.0, 1.0), gui=(0.0, 0.2),
                      help="specular band where N.H >= 1 - SIZE (0 turns it off)")
    color: Color4 = opt((1.0,) * 4, cli="--highlight-color", parse=parse_color, metavar="COLOR",
                        check=colour_problem, valid=_UNIT, help="colour of the highlight band")
    softness: float = opt(0.0, cli="--highlight-softness", metavar="PX", valid=(0.0, 64.0),
                          unit="pixels", help="soften the highlight's edge over PX pixels")


@dataclass
class RimSettings:
    width: float = opt(0.0, cli="--rim", metavar="WIDTH", valid=(0.0, 1.0), gui=(0.0, 0.6),
                       help="rim band where N.V < WIDTH (0 turns it off)")
    color: Color4 = opt((1.0,) * 4, cli="--rim-color", parse=parse_color, metavar="COLOR",
                        check=colour_problem, valid=_UNIT, help="colour of the rim band")
    softness: float = opt(0.0, cli="--rim-softness", metavar="PX", valid=(0.0, 64.0),
                          unit="pixels", help="soften the rim's inner edge over PX pixels")
    light_mix: float = opt(0.0, cli="--rim-light-mix", metavar="0..1", valid=(0.0, 1.0),
                           help="0: the rim shows all round; 1: only where a light reaches")


@dataclass
class RampSettings:
    """The sharp lighting map: ``texels`` as RGB triples in [0, 1], what the shader samples.
    Where ``stops`` are given, ``texels`` are baked from them (``core.shading.stops``);
    without stops the texels are an explicit list. ``source`` is the label the editor
    shows ("article", "article (modified)", a file)."""

    texels: list[Color3] = opt(factory=article_texels, check=texels_problem, valid=_UNIT)
    source: str = opt("article", cli="--ramp", metavar="PRESET|FILE", check=text_problem,
                      help="the light ramp: a preset (listed below) or a .png/.txt/.json/.ggr file")
    stops: list[RampStop] = opt(factory=article_stops, cli="--ramp-stops", parse=parse_stops,
                                metavar="P:COLOR,...", check=stops_problem, valid=_UNIT,
                                help="ramp stops, e.g. 0:#303030,0.5:#909090,0.75:#ffffff "
                                     "(baked to the ramp's texels; default: the article's three)")
    interpolation: RampInterpolation = opt("constant", cli="--ramp-interp",
                                           help="how ramp stops blend: constant (Blender's "
                                                "rule: the stop at or below), linear or ease")


@dataclass
class OutlineSettings:
    enabled: bool = opt(True)
    width: float = opt(3.0, cli="--outline", metavar="PX", valid=(0.0, 64.0), gui=(0.0, 32.0),
                       unit="pixels",
                       help="outline thickness in pixels at the silhouette (0 turns it off)")
    color: Color4 = opt((0.0, 0.0, 0.0, 1.0), cli="--outline-color", parse=parse_color,
                        metavar="COLOR", check=colour_problem, valid=_UNIT, help="outline colour")
    method: OutlineMethod = opt("silhouette", cli="--outline-method",
                                gui_choices=("backface", "silhouette", "hull"),
                                help="silhouette: edges between front- and back-facing triangles; "
                                     "backface: the back faces' thick wireframe (the article's "
                                     "trick); hull: an inverted, enlarged copy of the mesh")
    hull_units: HullUnits = opt("screen", cli="--hull-units",
                                help="inverted hull width in screen pixels or world units")
    hull_world_width: float = opt(0.01, cli="--hull-world-width", metavar="UNITS",
                                  valid=(0.0, 10.0), gui=(0.0, 0.1),
                                  help="inverted hull width in unit-sphere units")


@dataclass
class ViewSettings:
    background: Color4 = opt((0.7, 0.7, 0.7, 1.0), cli="--background", parse=parse_color,
                             metavar="COLOR", check=colour_problem, valid=_UNIT,
                             help="background colour (#rrggbb or R,G,B[,A])")
    transparent: bool = opt(False, cli="--transparent",
                            help="transparent background in exported PNGs")
    # 1 sample is accepted (sessions and flags always have) but not offered.
    msaa: int = opt(4, cli="--msaa", metavar="N", choices=(0, 1, 2, 4), gui_choices=(0, 2, 4),
                    choices_text="0, 2 or 4", help="multisampling: 0, 2 or 4 samples")
    #: The window only: while the camera or a light moves, draw without anti-aliasing and,
    #: above a triangle budget, a simplified copy of the mesh (exports always draw in full).
    adaptive: bool = opt(True)
    #: The window only, where MSAA is on: the exports' MSAA, 2 samples, or the FXAA pass.
    #: On llvmpipe MSAA 2 draws the same pixels as 4 at the same cost, and FXAA costs
    #: 0.4x MSAA 4 but leaves more pixels off an MSAA 4 picture than no AA does
    #: (docs/benchmarks.md): so the default is the exports' MSAA.
    window_aa: WindowAntialias = opt("export")


@dataclass
class CameraSettings:
    """An orbit camera around ``target``; azimuth 0, elevation 0 looks from +Z."""

    azimuth: float = opt(0.0, unit="degrees", gui=(-180.0, 180.0))
    elevation: float = opt(0.0, unit="degrees", gui=(-89.9, 89.9))
    # The GUI range is core.camera's MIN_DISTANCE..MAX_DISTANCE, which zooming keeps to.
    distance: float = opt(3.6, valid=(1e-3, MAX_COORDINATE), gui=(0.05, 100.0))
    target: Vec3 = opt((0.0, 0.0, 0.0), check=vector_problem, valid=_COORDINATES)
    fov: float = opt(38.0, cli="--fov", metavar="DEG", valid=(1.0, 179.0), gui=(10.0, 100.0),
                     unit="degrees", help="vertical field of view")
    projection: Projection = opt("perspective", cli="--projection",
                                 help="camera projection")


@dataclass
class ExportSettings:
    size: tuple[int, int] = opt((800, 600), cli="--size", parse=parse_size, metavar="WxH",
                                check=size_problem, valid=(1, MAX_IMAGE_SIDE),
                                help="image size")
    folder: str = opt("~/Pictures/celviewer", check=text_problem)  # outside any checkout
    include_gui: bool = opt(False)
    fps: float = opt(24.0, cli="--fps", metavar="N", valid=(1.0, 120.0), gui=(1.0, 60.0),
                     unit="frames per second",
                     help="frame rate of a --turntable animation or video")


@dataclass
class MaterialOverride:
    """One material's look, by name; None or [] keeps the global setting, checked like it."""

    name: str = field(default="", metadata={"like": "ramp.source"})
    ramp: str = field(default="", metadata={"like": "ramp.source"})  # ramp_texels holds it
    ramp_texels: list[Color3] = field(default_factory=list, metadata={"like": "ramp.texels"})
    shade_color: Color4 | None = field(default=None, metadata={"like": "shading.shade_color"})
    outline_color: Color4 | None = field(default=None, metadata={"like": "outline.color"})
    outline_width: float | None = field(default=None, metadata={"like": "outline.width"})
    casts_lines: bool = field(default=True, metadata={"like": "outline.enabled"})


@dataclass
class Settings:
    mesh: MeshSettings = field(default_factory=MeshSettings)
    shading: ShadingSettings = field(default_factory=ShadingSettings)
    ramp: RampSettings = field(default_factory=RampSettings)
    lights: list[Light] = field(default_factory=lambda: [Light()])
    outline: OutlineSettings = field(default_factory=OutlineSettings)
    highlight: HighlightSettings = field(default_factory=HighlightSettings)
    rim: RimSettings = field(default_factory=RimSettings)
    view: ViewSettings = field(default_factory=ViewSettings)
    camera: CameraSettings = field(default_factory=CameraSettings)
    export: ExportSettings = field(default_factory=ExportSettings)
    materials: list[MaterialOverride] = field(default_factory=list)  # by material name

    def copy(self) -> Settings:
        return from_dict(to_dict(self))


# --- the declaration table -----------------------------------------------------------------------
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _collect(cls: type, prefix: str) -> dict[str, Spec]:
    """The declarations of ``cls``'s fields; a ``Literal`` type declares the choices."""
    hints = _hints(cls)
    specs = {}
    for f in dataclasses.fields(cls):
        if "spec" not in f.metadata:
            raise TypeError(f"{cls.__name__}.{f.name} has no declaration: define it with opt()")
        declared = dataclasses.replace(f.metadata["spec"], name=prefix + f.name,
                                       hint=hints[f.name])
        if declared.choices is None and typing.get_origin(declared.hint) is Literal:
            declared = dataclasses.replace(declared, choices=typing.get_args(declared.hint))
        specs[declared.name] = declared
    return specs


def _all_specs() -> dict[str, Spec]:
    specs: dict[str, Spec] = {}
    for section in dataclasses.fields(Settings):
        section_type = _hints(Settings)[section.name]
        if dataclasses.is_dataclass(section_type):
            specs.update(_collect(section_type, section.name + "."))
        elif section.name == "lights":  # one declaration per Light field, for every light
            specs.update(_collect(Light, section.name + "."))
    return specs


#: Every declared field by dotted name, in declaration order.
SPECS: dict[str, Spec] = _all_specs()
LIGHT_SPECS: dict[str, Spec] = {name.split(".")[1]: s for name, s in SPECS.items()
                                if name.startswith("lights.")}


def spec(name: str) -> Spec:
    """The declaration of ``name``: ``spec("outline.width").gui_range``."""
    try:
        return SPECS[name]
    except KeyError:
        raise KeyError(f"no declared option {name!r}") from None


def split_name(name: str) -> tuple[str, ...]:
    return tuple(name.split("."))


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
    spec: Spec


def cli_options() -> list[CliOption]:
    """Every declared field with a flag, in declaration order."""
    return [CliOption(s.cli, split_name(s.name), s.hint, s.help, s.parse, s.metavar, s.default, s)
            for s in SPECS.values() if s.cli]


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
def to_dict(obj: Any) -> Any:
    """A JSON-ready copy of a settings object (tuples become lists)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    return obj


def convert(value: Any, hint: Any, where: str) -> Any:
    """Check that ``value`` (from JSON or a widget) has the type ``hint`` and convert it
    (lists to tuples, integers to floats). Ranges are not checked here but by the
    declarations, so a NaN is refused by the same sentence as any value out of range."""
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        non_none = [a for a in args if a is not type(None)]
        return convert(value, non_none[0], where)
    if origin is Literal:
        if not isinstance(value, str):
            raise OptionError(f"{where} must be a string, got {value!r}")
        return value
    if dataclasses.is_dataclass(hint):
        if not isinstance(value, dict):
            raise OptionError(f"{where} must be an object, got {type(value).__name__}")
        return _from_mapping(hint, value, where)
    if origin is tuple:
        if not isinstance(value, (list, tuple)) or len(value) != len(args):
            raise OptionError(f"{where} must be a list of {len(args)} values, got "
                              f"{list(value) if isinstance(value, tuple) else value!r}")
        pairs = enumerate(zip(value, args, strict=True))
        return tuple(convert(v, a, f"{where}[{i}]") for i, (v, a) in pairs)
    if origin is list:
        if not isinstance(value, list):
            raise OptionError(f"{where} must be a list, got {type(value).__name__}")
        return [convert(v, args[0], f"{where}[{i}]") for i, v in enumerate(value)]
    if hint is bool:
        if not isinstance(value, bool):
            raise OptionError(f"{where} must be true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise OptionError(f"{where} must be an integer, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise OptionError(f"{where} must be a finite number, got {value!r}")
        try:
            return float(value)
        except OverflowError:  # an integer beyond any float
            raise OptionError(f"{where} must be a finite number, got a huge integer") from None
    if hint is str:
        if not isinstance(value, str):
            raise OptionError(f"{where} must be a string, got {value!r}")
        return value
    return value


def _from_mapping(cls: type, data: dict[str, Any], where: str) -> Any:
    hints = _hints(cls)
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise OptionError(f"{where} has unknown key {unknown[0]!r}")
    kwargs = {name: convert(value, hints[name], f"{where}.{name}" if where else name)
              for name, value in data.items()}
    return cls(**kwargs)


def from_dict(data: dict[str, Any]) -> Settings:
    """Settings from a dict; missing keys take their defaults. Types are checked
    (``OptionError``), ranges are not: see ``settings_problem``."""
    return _from_mapping(Settings, data, "")


# --- the validator -------------------------------------------------------------------------------
def dotted(path: tuple[str, ...]) -> str:
    """``("lights", "[0]", "radius")`` -> ``"lights[0].radius"``."""
    return ".".join(path).replace(".[", "[")


def settings_problem(settings: Settings) -> tuple[tuple[str, ...], str] | None:
    """The first value that is of the right type but unusable (a 0 degree field of view, a
    ramp of one texel, a colour component of 5), as ``(field path, problem)``; None if all is
    well. Sessions, command-line flags and typed GUI values are all checked with this."""
    for name, declared in SPECS.items():
        if name.startswith("lights."):
            continue
        path = split_name(name)
        problem = declared.problem(get_path(settings, path))
        if problem:
            return path, problem
    if len(settings.lights) > MAX_LIGHTS:
        return ("lights",), f"has {len(settings.lights)} entries; at most {MAX_LIGHTS} are drawn"
    for index, light in enumerate(settings.lights):
        found = light_problem(light)
        if found:
            return ("lights", f"[{index}]", found[0]), found[1]
    overrides = ((("materials", f"[{i}]", f.name), f.metadata["like"], getattr(o, f.name))
                 for i, o in enumerate(settings.materials) for f in dataclasses.fields(o))
    return next(((path, problem) for path, like, value in overrides if value not in (None, [])
                 and (problem := SPECS[like].problem(value))), None)


def set_checked(settings: Settings, name: str, value: Any, index: int | None = None) -> str | None:
    """Set the declared field ``name`` (of light ``index`` for "lights.*") to ``value`` if it
    has the right type and passes the declaration; otherwise leave ``settings`` as they are
    and return the sentence, e.g. "outline.width must be between 0 and 64 pixels, got 65.0"."""
    declared = spec(name)
    section, key = split_name(name)
    path: tuple[str, ...] = (section, f"[{index}]", key) if section == "lights" else (section, key)
    where = dotted(path)
    try:
        converted = convert(value, declared.hint, where)
    except OptionError as error:
        return str(error)
    if section == "lights":
        if index is None or not 0 <= index < len(settings.lights):
            return f"{where} names no light"
        target: Any = dataclasses.replace(settings.lights[index], **{key: converted})
        found = light_problem(target)
        if found:
            return f"{dotted((*path[:2], found[0]))} {found[1]}"
        settings.lights[index] = target
        return None
    problem = declared.problem(converted)
    if problem:
        return f"{where} {problem}"
    set_path(settings, path, converted)
    return None
