"""The settings tree: the dataclasses the renderer reads, each field declared once."""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from celviewer.options.declare import (
    COORDINATE_RANGE,
    MAX_COORDINATE,
    MAX_IMAGE_SIDE,
    UNIT_RANGE,
    Color3,
    Color4,
    CombineMode,
    HullUnits,
    LightingPath,
    LightKind,
    OutlineMethod,
    Projection,
    RampInterpolation,
    RampStop,
    ShadingMode,
    UpAxis,
    Vec3,
    WindowAntialias,
    article_stops,
    article_texels,
    colour_problem,
    opt,
    parse_color,
    parse_size,
    parse_stops,
    range_problem,
    size_problem,
    stops_problem,
    texels_problem,
    text_problem,
    vector_problem,
)


@dataclass
class Light:
    """A directional light (``vector`` toward it) or a positional light at ``vector`` reaching
    ``radius`` (2.3.2); ``color`` x ``intensity`` scales its N.L before the ramp lookup."""

    kind: LightKind = opt("directional")
    vector: Vec3 = opt((0.45, 0.55, 0.7), check=vector_problem,
                       valid=COORDINATE_RANGE, gui=(-20.0, 20.0))
    radius: float = opt(2.0, valid=(0.0, MAX_COORDINATE), gui=(0.02, 50.0))
    enabled: bool = opt(True)
    color: Color3 = opt((1.0, 1.0, 1.0), check=colour_problem, valid=UNIT_RANGE)
    intensity: float = opt(1.0, valid=(0.0, 16.0), gui=(0.0, 4.0))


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
                             metavar="COLOR", check=colour_problem, valid=UNIT_RANGE,
                             help="colour of a mesh without vertex colours")
    band_softness: float = opt(0.0, cli="--band-softness", metavar="PX", valid=(0.0, 64.0),
                               unit="pixels",
                               help="anti-alias band edges over this many pixels "
                                    "(0: hard edges, as in the article)")
    shade_color: Color4 | None = opt(None, cli="--shade-color", metavar="COLOR", valid=UNIT_RANGE,
        parse=parse_color,
        check=lambda value, valid: None if value is None else colour_problem(value, valid),
        help="MToon's shade colour, mixed in by the ramp value (none: ramp x colour, "
             "also over a session's or a look's)")


@dataclass
class RampSettings:
    """The sharp lighting map: ``texels`` as RGB triples in [0, 1], what the shader samples.
    Where ``stops`` are given, ``texels`` are baked from them (``core.shading.stops``);
    without stops the texels are an explicit list. ``source`` is the label the editor
    shows ("article", "article (modified)", a file)."""

    texels: list[Color3] = opt(factory=article_texels, check=texels_problem, valid=UNIT_RANGE)
    source: str = opt("article", cli="--ramp", metavar="PRESET|FILE", check=text_problem,
                      help="the light ramp: a preset (listed below) or a .png/.txt/.json/.ggr file")
    stops: list[RampStop] = opt(factory=article_stops, cli="--ramp-stops", parse=parse_stops,
                                metavar="P:COLOR,...", check=stops_problem, valid=UNIT_RANGE,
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
                        metavar="COLOR", check=colour_problem, valid=UNIT_RANGE,
                        help="outline colour")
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
                             metavar="COLOR", check=colour_problem, valid=UNIT_RANGE,
                             help="background colour (#rrggbb or R,G,B[,A])")
    transparent: bool = opt(False, cli="--transparent",
                            help="transparent background in exported PNGs")
    #: None (the default): no multisampling; the outline and lines cover each pixel by their
    #: share of it and band edges blend over a pixel instead ("analytic"), a third of MSAA 4's
    #: cost on llvmpipe and nearer a 16-sample picture (docs/benchmarks.md). 0: no
    #: anti-aliasing at all; 2 or 4: multisampling. 1 sample is accepted (sessions and flags
    #: always have) but not offered.
    msaa: int | None = opt(None, cli="--msaa", metavar="N", choices=(None, 0, 1, 2, 4),
                           gui_choices=(None, 0, 2, 4), choices_text="0, 2 or 4",
                           help="multisampling: 2 or 4 samples, or 0 for no anti-aliasing at "
                                "all (default: none; the outline's and lines' own coverage "
                                "and one-pixel band edges instead)")
    #: The window only: while the camera or a light moves, draw without anti-aliasing and,
    #: above a triangle budget, a simplified copy of the mesh (exports always draw in full).
    adaptive: bool = opt(True)
    #: The window only: a moving frame's goal. Where the first simplified copy's frames take
    #: longer, moving frames draw a coarser copy (app/motion.py).
    moving_frame_ms: float = opt(50.0, unit="ms", valid=(5.0, 1000.0), gui=(10.0, 200.0))
    #: The window only, where anti-aliasing is on: the exports' (``msaa``), 2 samples, the
    #: FXAA pass, or "analytic" (the outline's and lines' coverage from their own quads and
    #: one-pixel band edges, no MSAA: core/render/edge_aa.py). On llvmpipe MSAA 2 draws the
    #: same pixels as 4 at the same cost; FXAA costs 0.4x MSAA 4 but leaves more pixels off an
    #: MSAA 4 picture than no AA does; analytic costs a third of MSAA 4 at 1.3M triangles and
    #: is nearer a 16-sample picture (docs/benchmarks.md): the default. Exports and
    #: screenshots keep ``msaa``.
    window_aa: WindowAntialias = opt("analytic")


@dataclass
class CameraSettings:
    """An orbit camera around ``target``; azimuth 0, elevation 0 looks from +Z."""

    azimuth: float = opt(0.0, unit="degrees", gui=(-180.0, 180.0))
    elevation: float = opt(0.0, unit="degrees", gui=(-89.9, 89.9))
    # The GUI range is core.camera's MIN_DISTANCE..MAX_DISTANCE, which zooming keeps to.
    distance: float = opt(3.6, valid=(1e-3, MAX_COORDINATE), gui=(0.05, 100.0))
    target: Vec3 = opt((0.0, 0.0, 0.0), check=vector_problem, valid=COORDINATE_RANGE)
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


#: Line types beside the silhouette (core/render/lines.py), in the order ``--lines`` names them.
LINE_TYPES = ("crease", "boundary", "material", "intersection")


def _when_set(check: Callable[[Any, Any], str | None]) -> Callable[[Any, Any], str | None]:
    """``check`` for an optional value: None (the outline's) always passes."""
    return lambda value, bounds: None if value is None else check(value, bounds)


def _line_color(kind: str) -> dict[str, Any]:
    """The declaration of a line type's colour."""
    return dict(cli=f"--{kind}-line-color", parse=parse_color, metavar="COLOR",
                valid=UNIT_RANGE, check=_when_set(colour_problem),
                help=f"colour of {kind} lines (default: outline's)")


def _line_width(kind: str) -> dict[str, Any]:
    """The declaration of a line type's width."""
    return dict(cli=f"--{kind}-line-width", metavar="PX", valid=(0.0, 64.0), gui=(0.0, 32.0),
                unit="pixels",
                check=_when_set(lambda v, b: range_problem(v, b[0], b[1], "pixels")),
                help=f"width of {kind} lines (default: outline's)")


@dataclass
class LinesSettings:
    """Each line type's switch (boundary: on, as always), colour and width (None: the
    outline's), in ``LINE_TYPES`` order."""

    crease: bool = opt(False)
    crease_color: Color4 | None = opt(None, **_line_color("crease"))
    crease_width: float | None = opt(None, **_line_width("crease"))
    boundary: bool = opt(True)
    boundary_color: Color4 | None = opt(None, **_line_color("boundary"))
    boundary_width: float | None = opt(None, **_line_width("boundary"))
    material: bool = opt(False)
    material_color: Color4 | None = opt(None, **_line_color("material"))
    material_width: float | None = opt(None, **_line_width("material"))
    intersection: bool = opt(False)
    intersection_color: Color4 | None = opt(None, **_line_color("intersection"))
    intersection_width: float | None = opt(None, **_line_width("intersection"))
    crease_angle: float = opt(60.0, cli="--crease-line-angle", metavar="DEG", unit="degrees",
                              valid=(0.0, 180.0),
                              help="crease lines where faces meet at more than this angle")
    reference_height: float = opt(0.0, cli="--outline-reference-height", metavar="H",
                                  gui=(0.0, 4320.0), valid=(0.0, float(MAX_IMAGE_SIDE)),
                                  unit="pixels", help="line widths are pixels at an image H "
                                  "pixels tall, scaled to its height (0: exact)")


@dataclass
class SmoothingSettings:
    normals: int = opt(0, cli="--normal-smoothing", metavar="N", valid=(0, 200), gui=(0, 50),
                       help="smooth shading normals N times (0: off)")


@dataclass
class HighlightSettings:
    size: float = opt(0.0, cli="--highlight", metavar="SIZE", valid=(0.0, 1.0), gui=(0.0, 0.2),
                      help="specular band where N.H >= 1 - SIZE (0 turns it off)")
    color: Color4 = opt((1.0,) * 4, cli="--highlight-color", parse=parse_color, metavar="COLOR",
                        check=colour_problem, valid=UNIT_RANGE, help="colour of the highlight band")
    softness: float = opt(0.0, cli="--highlight-softness", metavar="PX", valid=(0.0, 64.0),
                          unit="pixels", help="soften the highlight's edge over PX pixels")


@dataclass
class RimSettings:
    width: float = opt(0.0, cli="--rim", metavar="WIDTH", valid=(0.0, 1.0), gui=(0.0, 0.6),
                       help="rim band where N.V < WIDTH (0 turns it off)")
    color: Color4 = opt((1.0,) * 4, cli="--rim-color", parse=parse_color, metavar="COLOR",
                        check=colour_problem, valid=UNIT_RANGE, help="colour of the rim band")
    softness: float = opt(0.0, cli="--rim-softness", metavar="PX", valid=(0.0, 64.0),
                          unit="pixels", help="soften the rim's inner edge over PX pixels")
    light_mix: float = opt(0.0, cli="--rim-light-mix", metavar="0..1", valid=(0.0, 1.0),
                           help="0: the rim shows all round; 1: only where a light reaches")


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
    lines: LinesSettings = field(default_factory=LinesSettings)
    smoothing: SmoothingSettings = field(default_factory=SmoothingSettings)
    view: ViewSettings = field(default_factory=ViewSettings)
    camera: CameraSettings = field(default_factory=CameraSettings)
    export: ExportSettings = field(default_factory=ExportSettings)
    materials: list[MaterialOverride] = field(default_factory=list)  # by material name

    def copy(self) -> Settings:
        # a deep copy is what a round trip through plain data gives, without leaving the tree
        return copy.deepcopy(self)
