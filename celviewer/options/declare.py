"""How an option is declared: the ``Spec`` each field carries (``opt``), the checks of
composite values, and the parsers of command-line text."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any, Literal, TypeVar

Vec3 = tuple[float, float, float]


Color3 = tuple[float, float, float]


Color4 = tuple[float, float, float, float]


ShadingMode = Literal["flat", "cel", "textured"]


LightingPath = Literal["pixel", "vertex"]


#: How several lights combine (6): ``max`` the brightest per point (the article), ``sum`` added
#: then banded once, ``merged`` one intensity-weighted direction banded once, ``key`` the light
#: of the largest N.L x intensity decides the band and the others tint it.
CombineMode = Literal["max", "sum", "merged", "key"]


OutlineMethod = Literal["silhouette", "backface", "hull", "screen"]


HullUnits = Literal["screen", "world"]


Projection = Literal["perspective", "orthographic"]


WindowAntialias = Literal["msaa2", "fxaa", "analytic", "export"]


LightKind = Literal["directional", "point"]


#: How the shade colour meets the lit colour: ``multiply`` (Unity Toon Shader's "base map as
#: 1st shade map": shade colour x lit colour, texture included) or ``replace`` (the shade
#: colour alone, as MToon's shadeColorFactor without a shade texture).
ShadeMode = Literal["multiply", "replace"]


#: Where the ramp's value mixes the shade and lit colours: ``srgb``, in the picture's
#: (sRGB-encoded) values, as every other term of celviewer's look; ``linear``, in linear light,
#: as VRMC_materials_mtoon-1.0's ``lerp(shadeColorTerm, baseColorTerm, shading)`` does (its
#: colours are linear), so an MToon gradient is lighter in its middle.
ShadeMix = Literal["srgb", "linear"]


#: What the ramp is indexed by: ``clamp`` is the article's max(N.L, 0); ``half-lambert`` is
#: N.L * 0.5 + 0.5, MToon's and lilToon's domain, which gives the unlit half a ramp of its own.
RampDomain = Literal["clamp", "half-lambert"]


#: The rim: ``band`` is celviewer's (a band where N.V < width, laid over the colour);
#: ``fresnel`` is MToon's parametric rim (colour x saturate(1 - N.V + lift) ^ power, added).
RimStyle = Literal["band", "fresnel"]


#: How an outline's width is given: ``pixels`` (celviewer's ``outline.width``, drawn by the
#: scene's outline method), or MToon's ``outlineWidthMode``: ``screen`` (a fraction of the
#: picture's height) and ``world`` (metres of the model), both drawn as an inverted hull.
OutlineWidthMode = Literal["pixels", "screen", "world"]


UpAxis = Literal["+y", "-y", "+z", "-z", "+x", "-x"]


#: How a ramp's stops blend (Blender ColorRamp's names; ``core.shading.stops`` bakes them).
RampInterpolation = Literal["constant", "linear", "ease"]


#: A ramp stop: position in 0..1 along N.L, and its colour.
RampStop = tuple[float, tuple[float, float, float]]


#: The GPU path keeps lights in a fixed-size uniform array.
MAX_LIGHTS = 64


#: At most this many lights cast shadows (each has a shadow map, a cube light six); the shaders
#: keep their shadow maps' matrices in arrays of this size (``core/render/shadow_maps.py``).
MAX_SHADOW_LIGHTS = 4


#: The shadow map sizes offered, in texels a side.
SHADOW_MAP_SIZES = (256, 512, 1024, 2048, 4096, 8192)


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


#: What an option takes part in, declared with it (``Spec.roles``):
#: ``look``: carried by look files and by Compare's Swap (what "the look" is);
#: ``material``: may be set per material (a ``MaterialLook`` may hold it);
#: ``undo``: an edit of it is an undo step;
#: ``session``: stored in session files.
Role = Literal["look", "material", "undo", "session"]


ROLES: tuple[Role, ...] = ("look", "material", "undo", "session")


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


Bounds = tuple[float, float]


#: What colour components, ramp values and stop positions may be.
UNIT_RANGE: Bounds = (0.0, 1.0)


#: What a light's or the camera target's coordinates may be.
COORDINATE_RANGE: Bounds = (-MAX_COORDINATE, MAX_COORDINATE)


def colour_problem(value: tuple[float, ...], valid: Bounds = UNIT_RANGE) -> str | None:
    low, high = valid
    if all(math.isfinite(v) and low <= v <= high for v in value):
        return None
    return f"must have components in {low:g}..{high:g}, got {list(value)}"


def vector_problem(value: tuple[float, ...], valid: Bounds = COORDINATE_RANGE) -> str | None:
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


def texels_problem(texels: list[Color3], valid: Bounds = UNIT_RANGE) -> str | None:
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


def stops_problem(stops: list[RampStop], valid: Bounds = UNIT_RANGE) -> str | None:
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


def range_problem(value: float, low: float, high: float, unit: str) -> str | None:
    """The sentence refusing ``value`` outside ``low..high`` (None: it is inside)."""
    if -1e308 <= value <= 1e308 and math.isfinite(value) and low <= value <= high:
        return None
    return f"must be between {low:g} and {high:g}{' ' + unit if unit else ''}, got {value!r:.60}"


#: The render passes ``--passes`` writes for compositing (core/render/render_passes.py), in the
#: order they are written: the picture, its lines alone on transparent, its fills without
#: lines, a flat colour per material, the view depth (16-bit) and the view-space normal.
RENDER_PASSES = ("color", "lines", "fills", "material-id", "depth", "normal")


def parse_passes(text: str) -> list[str]:
    """``"color,depth"`` -> ``["color", "depth"]`` (checked by ``passes_problem``)."""
    return [part.strip() for part in text.split(",") if part.strip()]


def passes_problem(value: list[str], valid: Bounds | None = None) -> str | None:
    unknown = [name for name in value if name not in RENDER_PASSES]
    if unknown:
        return (f"must name passes among {', '.join(RENDER_PASSES)}, got "
                f"{unknown[0]!r:.60}")
    if len(set(value)) != len(value):
        return f"names a pass twice: {', '.join(value):.60}"
    return None


#: The width curves a line may follow (``--outline-width-by``).
WIDTH_CURVES = ("constant", "distance", "vertex-color", "texture")
#: The vertex colour channels a ``vertex-color`` width curve reads.
COLOR_CHANNELS = "RGBA"


@dataclass(frozen=True)
class WidthCurve:
    """A line's width along it, parsed from ``--outline-width-by`` text.

    ``constant``: the line's own width. ``distance``: ``near_px`` at the distance ``near``
    from the camera to ``far_px`` at ``far`` (None: the mesh's nearest and farthest points),
    as Pencil+ 4 does. ``vertex-color``: the width times a vertex colour channel (0..1).
    ``texture``: the width times the texture's brightness at the line's uvs."""

    kind: str = "constant"
    near_px: float = 0.0
    far_px: float = 0.0
    near: float | None = None
    far: float | None = None
    channel: int = 0
    file: str = ""


WIDTH_CURVE_TEXT = "constant, distance:NEAR_PX,FAR_PX[,NEAR,FAR], vertex-color:R|G|B|A " \
                   "or texture:FILE"


def parse_width_curve(text: str) -> WidthCurve:
    """``constant``, ``distance:NEAR_PX,FAR_PX[,NEAR,FAR]``, ``vertex-color:R|G|B|A`` or
    ``texture:FILE``; ``ValueError`` with the sentence otherwise."""
    kind, _, rest = text.strip().partition(":")
    kind = kind.strip().lower().replace("_", "-")
    if kind == "constant" and not rest:
        return WidthCurve()
    if kind == "distance":
        parts = [p.strip() for p in rest.split(",")]
        try:
            numbers = [float(p) for p in parts]
        except ValueError:
            numbers = []
        if len(numbers) not in (2, 4) or not all(math.isfinite(n) for n in numbers):
            raise ValueError(f"distance needs NEAR_PX,FAR_PX or NEAR_PX,FAR_PX,NEAR,FAR, got "
                             f"{text!r:.60}")
        if min(numbers[:2]) < 0 or max(numbers[:2]) > 64:
            raise ValueError(f"distance widths must be between 0 and 64 pixels, got "
                             f"{text!r:.60}")
        if len(numbers) == 4:
            near, far = numbers[2:]
            if near < 0 or far <= near:
                raise ValueError(f"distance needs 0 <= NEAR < FAR, got {text!r:.60}")
            return WidthCurve("distance", numbers[0], numbers[1], near, far)
        return WidthCurve("distance", numbers[0], numbers[1])
    if kind == "vertex-color":
        channel = rest.strip().upper()
        if len(channel) != 1 or channel not in COLOR_CHANNELS:
            raise ValueError(f"vertex-color needs one channel, R, G, B or A, got {text!r:.60}")
        return WidthCurve("vertex-color", channel=COLOR_CHANNELS.index(channel))
    if kind == "texture":
        name = rest.strip()
        if not name or "\0" in name:
            raise ValueError(f"texture needs a file name, got {text!r:.60}")
        return WidthCurve("texture", file=name)
    raise ValueError(f"must be {WIDTH_CURVE_TEXT}, got {text!r:.60}")


def width_curve_problem(value: str | None, valid: Bounds | None = None) -> str | None:
    """The sentence refusing width-curve text (None: usable, or None: the outline's)."""
    if value is None:
        return None
    if not isinstance(value, str):
        return f"must be {WIDTH_CURVE_TEXT}, got {value!r:.60}"
    try:
        parse_width_curve(value)
    except ValueError as error:
        return str(error)
    return None


@dataclass(frozen=True)
class Applies:
    """Where an option has an effect: while the scene's option ``option`` is one of
    ``values``. ``why`` says why it has none otherwise (``{value}``: that option's value);
    the CLI warns with it and the window greys the option's widget with it as its tooltip
    (``options.table.inapplicable``)."""

    option: str
    values: tuple[Any, ...]
    why: str


#: Only the silhouette method's outline is drawn from edges, so only it has strokes to taper
#: or to widen along them (``core.render.material_looks.draws_strokes``).
STROKES_ONLY = (Applies("outline.method", ("silhouette",),
                        "the {value} outline has no strokes (only the silhouette outline is "
                        "drawn as strokes)"),)
HULL_ONLY = (Applies("outline.method", ("hull",),
                     "the {value} outline has no hull (only the hull outline is one)"),)
HULL_WORLD_ONLY = (*HULL_ONLY, Applies("outline.hull_units", ("world",),
                                       "the hull's width is in {value} pixels, the outline "
                                       "width (this one is for world units)"))
SCREEN_ONLY = (Applies("outline.method", ("screen",),
                       "the {value} outline is not the screen pass, whose threshold this is"),)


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
    #: The option's roles (``Role``); where a declaration gives none, its section's
    #: (``Section.roles``), filled in when the table is built.
    roles: frozenset[Role] | None = None
    #: The on/off option that a 0 of this one turns off (a width whose 0 means "off"): see
    #: ``options.table.assignments``.
    switch: str | None = None
    #: A file's path: sessions store it relative to themselves and absolute.
    file: bool = False
    #: For an option whose None means "as another option": that option ("outline.color"
    #: for a line type's colour).
    follows: str | None = None
    #: For an option whose None means "off": the value a widget switching it on starts from.
    start: Any = None
    #: Where it has an effect (all must hold); everywhere when empty.
    applies: tuple[Applies, ...] = ()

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
            if any(value == choice and type(value) is type(choice) for choice in self.choices):
                return None
            if self.choices_text:
                return f"must be {self.choices_text}, got {value!r:.60}"
            names = ", ".join(repr(c) for c in self.choices)
            return f"must be one of {names} (invalid choice: {value!r:.60})"
        if self.check is not None:  # composites: ``valid`` is then each component's range
            return self.check(value, self.valid)
        if self.valid is not None:
            return range_problem(value, self.valid[0], self.valid[1], self.unit)
        if isinstance(value, float) and not math.isfinite(value):
            return f"must be a finite number{' of ' + self.unit if self.unit else ''}, " \
                   f"got {value!r:.60}"
        return None


def opt(default: Any = None, *, factory: Callable[[], Any] | None = None,
        roles: Iterable[Role] | None = None, **declaration: Any) -> Any:
    """A dataclass field with its declaration (see ``Spec``) in the metadata; ``roles``
    replace its section's."""
    declared = Spec(default=factory() if factory else default,
                    roles=None if roles is None else frozenset(roles), **declaration)
    metadata = {"spec": declared}
    if factory is not None:
        return field(default_factory=factory, metadata=metadata)
    return field(default=default, metadata=metadata)


@dataclass(frozen=True)
class Section:
    """What a settings section declares for all its options: ``label`` names an edit of it
    ("Undo ramp edit"), ``roles`` are its options' roles where they give none."""

    label: str
    roles: frozenset[Role]


SectionType = TypeVar("SectionType", bound=type)


def section(label: str, roles: Iterable[Role]) -> Callable[[SectionType], SectionType]:
    """Declares a settings dataclass's ``Section`` (as its ``SECTION`` attribute)."""

    def declare(cls: SectionType) -> SectionType:
        cls.SECTION = Section(label, frozenset(roles))  # type: ignore[attr-defined]
        return cls

    return declare


class ChangeCounted:
    """A section that counts the changes of its options' values (``generation``), so that a
    reader can tell whether it changed since it last looked from one integer instead of
    comparing its values (the viewport asks every frame whether the camera moved). The count
    is kept by the assignment itself, so every writer is seen (a drag, a menu, a widget, the
    CLI, a bench) without any of them saying so; a section replaced as a whole (a session
    opened) is another object, which the reader tells by its identity."""

    #: Changes since the section was made: not a field, so not saved, shown or compared.
    generation: int = 0

    def __setattr__(self, name: str, value: Any) -> None:
        values = self.__dict__
        # an assignment of the value it has is no change (zooming at the limit)
        if name in values and values[name] != value:
            values["generation"] = self.generation + 1
        object.__setattr__(self, name, value)


def floats_from_text(text: str, count: int, what: str) -> tuple[float, ...]:
    parts = [p for p in text.replace(" ", "").split(",") if p]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()  # refused below, with the same sentence
    if len(values) != count:
        raise ValueError(f"{what} needs {count} comma-separated numbers, got {text!r:.60}")
    return values


def parse_size(text: str) -> tuple[int, int]:
    """``"WxH"`` to ``(W, H)``."""
    try:
        w_text, h_text = text.lower().split("x")
        size = int(w_text), int(h_text)
    except ValueError:
        raise ValueError(f"size must look like 800x600, got {text!r:.60}") from None
    problem = size_problem(size, (1, MAX_IMAGE_SIDE))  # export.size's declaration
    if problem:
        raise ValueError(f"size {problem}")
    return size


def parse_color(text: str) -> Color4:
    """``#rrggbb``, ``#rrggbbaa``, ``R,G,B`` or ``R,G,B,A`` (0..1) to RGBA."""
    text = text.strip()
    if text.startswith("#"):
        digits = text[1:]
        if len(digits) not in (6, 8) or any(c not in "0123456789abcdefABCDEF" for c in digits):
            raise ValueError(f"colour must look like #rrggbb, got {text!r:.60}")
        values = [int(digits[i : i + 2], 16) / 255.0 for i in range(0, len(digits), 2)]
    else:
        parts = text.split(",")
        values = list(floats_from_text(text, len(parts), "colour"))
        if len(values) not in (3, 4):
            raise ValueError(f"colour needs 3 or 4 numbers, got {text!r:.60}")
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
            colour: tuple[float, ...]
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


def when_set(check: Callable[[Any, Any], str | None]) -> Callable[[Any, Any], str | None]:
    """``check`` for an optional value: None (the outline's) always passes."""
    return lambda value, bounds: None if value is None else check(value, bounds)
