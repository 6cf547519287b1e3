"""The settings tree: the dataclasses the renderer reads, each field declared once."""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

from celviewer.options.declare import (
    COORDINATE_RANGE,
    HULL_ONLY,
    HULL_WORLD_ONLY,
    MAX_COORDINATE,
    MAX_IMAGE_SIDE,
    RENDER_PASSES,
    SCREEN_ONLY,
    SHADOW_MAP_SIZES,
    STROKES_ONLY,
    UNIT_RANGE,
    ChangeCounted,
    Color3,
    Color4,
    CombineMode,
    HullUnits,
    LightingPath,
    LightKind,
    OutlineMethod,
    OutlineWidthMode,
    Projection,
    RampDomain,
    RampInterpolation,
    RampStop,
    RimStyle,
    Role,
    Section,
    ShadeMix,
    ShadeMode,
    ShadingMode,
    UpAxis,
    Vec3,
    WindowAntialias,
    article_stops,
    article_texels,
    colour_problem,
    opt,
    parse_color,
    parse_passes,
    parse_size,
    parse_stops,
    passes_problem,
    range_problem,
    section,
    size_problem,
    stops_problem,
    texels_problem,
    text_problem,
    vector_problem,
    when_set,
    width_curve_problem,
)
from celviewer.options.material_look import MaterialLook

#: Roles of the look's options: in look files and Compare's Swap, undoable, in sessions.
LOOK: tuple[Role, ...] = ("look", "undo", "session")
#: ... and per material too.
MATERIAL_LOOK: tuple[Role, ...] = ("look", "material", "undo", "session")
#: The scene's options the window edits: undoable, in sessions, not in a look.
SCENE: tuple[Role, ...] = ("undo", "session")
#: Stored in sessions only: the mesh, the camera and the export options (moving the view or
#: opening a file is not something to undo).
STORED: tuple[Role, ...] = ("session",)


@section("light edit", SCENE)
@dataclass
class Light:
    """A directional light (``vector`` toward it) or a positional light at ``vector`` reaching
    ``radius`` (2.3.2); ``color`` x ``intensity`` scales its N.L before the ramp lookup."""

    kind: LightKind = opt("directional")
    vector: Vec3 = opt((0.45, 0.55, 0.7), check=vector_problem,
                       valid=COORDINATE_RANGE, gui=(-20.0, 20.0))
    radius: float = opt(2.0, valid=(0.0, MAX_COORDINATE), gui=(0.02, 50.0))
    enabled: bool = opt(True)
    color: Color3 = opt((1.0, 1.0, 1.0), check=colour_problem, valid=UNIT_RANGE, roles=LOOK)
    intensity: float = opt(1.0, valid=(0.0, 16.0), gui=(0.0, 4.0), roles=LOOK)
    #: Casts a shadow where ``shadows.enabled`` is on (``;shadow=no`` on the command line).
    shadow: bool = opt(True)


@section("mesh", STORED)
@dataclass
class MeshSettings:
    path: str | None = opt(None, check=text_problem, file=True)
    texture: str | None = opt(None, cli="--texture", metavar="FILE", check=text_problem, file=True,
                              help="base-colour texture for a mesh with UVs but no material")
    crease_angle: float = opt(60.0, cli="--crease-angle", metavar="DEG", valid=(-360.0, 360.0),
                              gui=(0.0, 180.0), unit="degrees",
                              help="split normals at edges sharper than this (0 turns it off)")
    up: UpAxis = opt("+y", cli="--up", help="the model's up axis; +z stands a Z-up mesh upright")


@section("shading", MATERIAL_LOOK)
@dataclass
class ShadingSettings:
    # The mode is not in a look (a textured mode needs a textured mesh) but a material's own.
    mode: ShadingMode = opt("cel", cli="--mode", roles=("material", "undo", "session"),
                            help="flat: unlit; cel: bands of the ramp; textured: texture in bands")
    lighting: LightingPath = opt("pixel", cli="--lighting", roles=SCENE,  # a speed choice
                                 help="evaluate N.L per pixel, or per vertex as the article does")
    combine: CombineMode = opt("max", cli="--combine", roles=LOOK,
                               help="several lights: max, the brightest wins; sum, banded once; "
                                    "merged, one weighted direction banded once; key, the "
                                    "light of the largest N.L x intensity decides the band")
    base_color: Color4 = opt((0.95, 0.66, 0.42, 1.0), cli="--base-color", parse=parse_color,
                             metavar="COLOR", check=colour_problem, valid=UNIT_RANGE,
                             help="colour of a mesh without vertex colours")
    band_softness: float = opt(0.0, cli="--band-softness", metavar="PX", valid=(0.0, 64.0),
                               unit="pixels",
                               help="anti-alias band edges over this many pixels "
                                    "(0: hard edges, as in the article)")
    # the switch starts from UniVRM MToon's default _ShadeColor
    shade_color: Color4 | None = opt(None, cli="--shade-color", metavar="COLOR", valid=UNIT_RANGE,
        parse=parse_color, start=(0.97, 0.81, 0.86, 1.0),
        check=lambda value, valid: None if value is None else colour_problem(value, valid),
        help="MToon's shade colour, mixed in by the ramp value (none: ramp x colour, "
             "also over a session's or a look's)")
    # multiply is Unity Toon Shader's "base map as 1st shade map"; a file written before shade
    # modes existed draws replace (look.before_shade_modes)
    shade_mode: ShadeMode = opt("multiply", cli="--shade-mode",
                                help="multiply: the shade colour times the lit colour, texture "
                                     "included, so the dark side keeps the texture's detail; "
                                     "replace: the flat shade colour")
    shade_mix: ShadeMix = opt("srgb", cli="--shade-mix", help="where the ramp mixes the shade "
                              "and lit colours: srgb, the picture's values; linear light, MToon's")
    shade_texture: str | None = opt(None, cli="--shade-texture", metavar="FILE", file=True,
                                    check=text_problem,
                                    help="image the shade colour is multiplied by (MToon's "
                                         "shadeMultiplyTexture; none: the file's own, if any)")
    second_shade_color: Color4 | None = opt(
        None, cli="--second-shade-color", metavar="COLOR", valid=UNIT_RANGE, parse=parse_color,
        start=(0.55, 0.45, 0.6, 1.0),
        check=lambda value, valid: None if value is None else colour_problem(value, valid),
        help="a second shade colour below --second-shade-position (Unity Toon Shader's 2nd "
             "shade; none: off)")
    second_shade_position: float = opt(0.25, cli="--second-shade-position", metavar="0..1",
                                       valid=(0.0, 1.0),
                                       help="where along the ramp the second shade colour "
                                            "starts (below it: the second shade)")
    ramp_domain: RampDomain = opt("clamp", cli="--ramp-domain",
                                  help="clamp: the ramp is indexed by max(N.L, 0), as the "
                                       "article; half-lambert: by N.L * 0.5 + 0.5, as MToon "
                                       "and lilToon, which lifts the unlit half")
    shift_texture: str | None = opt(None, cli="--shading-shift-texture", metavar="FILE",
                                    file=True, check=text_problem,
                                    help="image whose red channel, times "
                                         "--shading-shift-scale, is added to N.L before the "
                                         "ramp (MToon's shadingShiftTexture; none: the file's "
                                         "own, if any)")
    shift_scale: float = opt(1.0, cli="--shading-shift-scale", metavar="K", valid=(-4.0, 4.0),
                             gui=(-2.0, 2.0),
                             help="how much the shading shift texture moves the band edge "
                                  "(in units of N.L)")
    emissive_color: Color4 | None = opt(
        None, cli="--emissive-color", metavar="COLOR", valid=UNIT_RANGE, parse=parse_color,
        start=(1.0, 1.0, 1.0, 1.0),
        check=lambda value, valid: None if value is None else colour_problem(value, valid),
        help="light the surface gives off, added to its colour (times its emissive texture; "
             "none: the file's emissive colour)")
    # the scene's light: one for the whole picture
    ambient: float = opt(0.0, cli="--ambient", metavar="K", valid=(0.0, 1.0), roles=LOOK,
                         help="flat ambient light added as K x the lit colour (MToon's global "
                              "illumination, equalized)")


@section("ramp edit", MATERIAL_LOOK)
@dataclass
class RampSettings:
    """The sharp lighting map: ``texels`` as RGB triples in [0, 1], what the shader samples.
    Where ``stops`` are given, ``texels`` are baked from them (``core.shading.stops``) and
    the stops are drawn where they are, unless ``quantize`` puts them on the texel grid;
    without stops the texels are an explicit list, drawn as they are. ``source`` is the
    label the editor shows ("article", "article (modified)", a file)."""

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
    quantize: bool = opt(False, cli="--ramp-quantize",
                         help="draw ramp stops on the texel grid, band edges in 1/N steps of "
                              "N.L as the article's N-texel map has them; off, each stop's edge "
                              "is where the stop is")


#: Where the window's switch for a line colour from the base colour starts: a darker base.
_FROM_BASE_START = 0.5


@section("outline", MATERIAL_LOOK)
@dataclass
class OutlineSettings:
    enabled: bool = opt(True)
    width: float = opt(3.0, cli="--outline", metavar="PX", valid=(0.0, 64.0), gui=(0.0, 32.0),
                       unit="pixels", switch="outline.enabled",
                       help="outline thickness in pixels at the silhouette (0 turns it off)")
    color: Color4 = opt((0.0, 0.0, 0.0, 1.0), cli="--outline-color", parse=parse_color,
                        metavar="COLOR", check=colour_problem, valid=UNIT_RANGE,
                        help="outline colour")
    # How the outline is drawn is the scene's: one method for the whole mesh.
    method: OutlineMethod = opt("silhouette", cli="--outline-method", roles=LOOK,
                                gui_choices=("backface", "silhouette", "hull", "screen"),
                                help="silhouette: edges between front- and back-facing triangles; "
                                     "backface: the back faces' thick wireframe (the article's "
                                     "trick); hull: an inverted, enlarged copy of the mesh; "
                                     "screen: a post pass over the depth, normal and material "
                                     "buffers (its cost does not grow with the triangles)")
    hull_units: HullUnits = opt("screen", cli="--hull-units", roles=LOOK, applies=HULL_ONLY,
                                help="inverted hull width in screen pixels or world units")
    hull_world_width: float = opt(0.01, cli="--hull-world-width", metavar="UNITS", roles=LOOK,
                                  valid=(0.0, 10.0), gui=(0.0, 0.1), applies=HULL_WORLD_ONLY,
                                  help="inverted hull width in unit-sphere units")
    width_mode: OutlineWidthMode = opt("pixels", cli="--outline-width-mode",
                                       help="pixels: --outline pixels wide, drawn by the "
                                            "outline method; screen or world: MToon's "
                                            "outline, an inverted hull --outline-width-factor "
                                            "of the picture's height or metres of the model")
    width_factor: float = opt(0.0, cli="--outline-width-factor", metavar="K",
                              valid=(0.0, 10.0), gui=(0.0, 0.05),
                              help="MToon's outlineWidthFactor: a fraction of the picture's "
                                   "height (screen) or metres of the model (world)")
    lighting_mix: float = opt(0.0, cli="--outline-lighting-mix", metavar="0..1",
                              valid=(0.0, 1.0),
                              help="0: the outline colour as it is; 1: times the surface's lit "
                                   "colour (MToon's outlineLightingMixFactor)")
    taper: float = opt(0.0, cli="--outline-taper", metavar="PX", valid=(0.0, 4096.0),
                       gui=(0.0, 200.0), unit="pixels", applies=STROKES_ONLY,
                       help="narrow the silhouette's open strokes to nothing over PX pixels at "
                            "both ends (0: off)")
    width_by: str = opt("constant", cli="--outline-width-by", metavar="CURVE",
                        check=width_curve_problem, applies=STROKES_ONLY,
                        help="the silhouette's width along it: constant, "
                             "distance:NEAR_PX,FAR_PX[,NEAR,FAR] (camera distance; NEAR and FAR "
                             "default to the mesh's nearest and farthest points), "
                             "vertex-color:R|G|B|A or texture:FILE (the width times its value)")
    color_from_base: float | None = opt(
        None, cli="--outline-color-from-base", metavar="FACTOR", valid=UNIT_RANGE,
        start=_FROM_BASE_START,
        check=lambda v, b: None if v is None else range_problem(v, b[0], b[1], ""),
        help="colour the outline with the material's base colour times FACTOR (0..1; "
             "none: the outline colour)")
    #: The screen method's thresholds: an edge where the view depth jumps by more than this
    #: share of itself, or the normal turns by more than the angle, or the material changes.
    screen_depth: float = opt(0.02, cli="--screen-depth-threshold", metavar="SHARE", roles=LOOK,
                              valid=(0.0, 10.0), gui=(0.001, 0.2), applies=SCREEN_ONLY,
                              help="screen outline: an edge where the depth jumps by more than "
                                   "this share of the nearer depth")
    screen_normal: float = opt(50.0, cli="--screen-normal-threshold", metavar="DEG", roles=LOOK,
                               valid=(0.0, 180.0), unit="degrees", applies=SCREEN_ONLY,
                               help="screen outline: an edge where the normal turns by more "
                                    "than this angle (180: none)")
    screen_materials: bool = opt(True, cli="--screen-material-edges", roles=LOOK,
                                 applies=SCREEN_ONLY,
                                 help="screen outline: an edge where the material changes")


@section("view options", SCENE)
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
    #: longer, moving frames draw a coarser copy (app/viewport/motion.py).
    moving_frame_ms: float = opt(50.0, unit="ms", valid=(5.0, 1000.0), gui=(10.0, 200.0))
    #: The window only, where anti-aliasing is on: the exports' (``msaa``), 2 samples, the
    #: FXAA pass, or "analytic" (the outline's and lines' coverage from their own quads and
    #: one-pixel band edges, no MSAA: core/render/edge_aa.py), the default; what each costs
    #: and draws on llvmpipe is in docs/benchmarks.md. Exports and screenshots keep ``msaa``.
    window_aa: WindowAntialias = opt("analytic")


@section("camera", STORED)
@dataclass
class CameraSettings(ChangeCounted):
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


@section("export", STORED)
@dataclass
class ExportSettings:
    size: tuple[int, int] = opt((800, 600), cli="--size", parse=parse_size, metavar="WxH",
                                check=size_problem, valid=(1, MAX_IMAGE_SIDE),
                                help="image size")
    folder: str = opt("~/Pictures/celviewer", check=text_problem)  # outside any checkout
    svg_fills: bool = opt(False, cli="--svg-fills",
                          help="an .svg output also holds the shading bands as flat-colour "
                               "regions under the strokes")
    include_gui: bool = opt(False)
    passes: list[str] = opt(factory=list, cli="--passes", parse=parse_passes, metavar="PASS,...",
                            check=passes_problem, help="render passes for compositing, one "
                            "file each, named by {pass} in -o: " + ", ".join(RENDER_PASSES))
    fps: float = opt(24.0, cli="--fps", metavar="N", valid=(1.0, 120.0), gui=(1.0, 60.0),
                     unit="frames per second",
                     help="frame rate of a --turntable animation or video")
    time: float = opt(0.0, cli="--time", metavar="SECONDS", valid=(0.0, 1e6),
                      gui=(0.0, 60.0), unit="seconds",
                      help="the moment a still shows of what moves with time (MToon's UV "
                           "animation); a turntable advances it frame by frame")


#: Line types beside the silhouette (core/render/lines.py), in the order ``--lines`` names them.
LINE_TYPES = ("crease", "boundary", "material", "intersection")


def _line_color(kind: str) -> dict[str, Any]:
    """The declaration of a line type's colour."""
    return dict(cli=f"--{kind}-line-color", parse=parse_color, metavar="COLOR",
                valid=UNIT_RANGE, check=when_set(colour_problem), follows="outline.color",
                help=f"colour of {kind} lines (default: outline's)")


def _line_taper(kind: str) -> dict[str, Any]:
    return dict(cli=f"--{kind}-line-taper", metavar="PX", valid=(0.0, 4096.0), gui=(0.0, 200.0),
                unit="pixels", follows="outline.taper",
                check=when_set(lambda v, b: range_problem(v, b[0], b[1], "pixels")),
                help=f"taper of {kind} strokes' ends (default: outline's)")


def _line_width_by(kind: str) -> dict[str, Any]:
    return dict(cli=f"--{kind}-line-width-by", metavar="CURVE", check=width_curve_problem,
                follows="outline.width_by", help=f"width curve of {kind} lines (default: "
                "outline's)")


def _line_color_from_base(kind: str) -> dict[str, Any]:
    return dict(cli=f"--{kind}-line-color-from-base", metavar="FACTOR", valid=UNIT_RANGE,
                start=_FROM_BASE_START,
                check=when_set(lambda v, b: range_problem(v, b[0], b[1], "")),
                follows="outline.color_from_base",
                help=f"colour {kind} lines with the material's base colour times FACTOR "
                     "(default: outline's; a colour of their own wins)")


def _line_width(kind: str) -> dict[str, Any]:
    """The declaration of a line type's width."""
    return dict(cli=f"--{kind}-line-width", metavar="PX", valid=(0.0, 64.0), gui=(0.0, 32.0),
                unit="pixels", follows="outline.width",
                check=when_set(lambda v, b: range_problem(v, b[0], b[1], "pixels")),
                help=f"width of {kind} lines (default: outline's)")


@section("lines", MATERIAL_LOOK)
@dataclass
class LinesSettings:
    """Each line type's switch (boundary: on, as always), colour, width, taper, width curve
    and colour from the base colour (None: the outline's), in ``LINE_TYPES`` order."""

    crease: bool = opt(False)
    crease_color: Color4 | None = opt(None, **_line_color("crease"))
    crease_width: float | None = opt(None, **_line_width("crease"))
    crease_taper: float | None = opt(None, **_line_taper("crease"))
    crease_width_by: str | None = opt(None, **_line_width_by("crease"))
    crease_color_from_base: float | None = opt(None, **_line_color_from_base("crease"))
    boundary: bool = opt(True)
    boundary_color: Color4 | None = opt(None, **_line_color("boundary"))
    boundary_width: float | None = opt(None, **_line_width("boundary"))
    boundary_taper: float | None = opt(None, **_line_taper("boundary"))
    boundary_width_by: str | None = opt(None, **_line_width_by("boundary"))
    boundary_color_from_base: float | None = opt(None, **_line_color_from_base("boundary"))
    material: bool = opt(False)
    material_color: Color4 | None = opt(None, **_line_color("material"))
    material_width: float | None = opt(None, **_line_width("material"))
    material_taper: float | None = opt(None, **_line_taper("material"))
    material_width_by: str | None = opt(None, **_line_width_by("material"))
    material_color_from_base: float | None = opt(None, **_line_color_from_base("material"))
    intersection: bool = opt(False)
    intersection_color: Color4 | None = opt(None, **_line_color("intersection"))
    intersection_width: float | None = opt(None, **_line_width("intersection"))
    intersection_taper: float | None = opt(None, **_line_taper("intersection"))
    intersection_width_by: str | None = opt(None, **_line_width_by("intersection"))
    intersection_color_from_base: float | None = opt(None, **_line_color_from_base("intersection"))
    crease_angle: float = opt(60.0, cli="--crease-line-angle", metavar="DEG", unit="degrees",
                              valid=(0.0, 180.0),
                              help="crease lines where faces meet at more than this angle")
    # 180 by default: a silhouette's edges zigzag over a mesh's triangles, so any smaller
    # angle breaks it into short strokes that each taper (Line Art's angle splitting is off
    # by default too); the scene's, as strokes run across materials' borders
    split_angle: float = opt(180.0, cli="--stroke-split-angle", metavar="DEG", roles=LOOK,
                             unit="degrees", valid=(0.0, 180.0),
                             help="tapered strokes end where they turn by more than this angle "
                                  "(180: only at their ends and where three lines meet)")
    # one reference for the whole picture: the scene's
    reference_height: float = opt(0.0, cli="--outline-reference-height", metavar="H",
                                  gui=(0.0, 4320.0), valid=(0.0, float(MAX_IMAGE_SIDE)),
                                  unit="pixels", roles=LOOK, help="line widths are pixels at an "
                                  "image H pixels tall, scaled to its height (0: exact)")


# The smoothed normals are the mesh's, shared by every material.
@section("normal smoothing", LOOK)
@dataclass
class SmoothingSettings:
    normals: int = opt(0, cli="--normal-smoothing", metavar="N", valid=(0, 200), gui=(0, 50),
                       help="smooth shading normals N times (0: off)")


@section("shadows", LOOK)
@dataclass
class ShadowSettings:
    """Cast shadows: each casting light's shading value times its shadow term before the
    lights combine (three-vrm's ``shading *= shadow``). Off by default: the article has none."""

    enabled: bool = opt(False, cli="--shadows",
                        help="lights cast shadows (shadow maps): a point in a light's shadow "
                             "gets nothing from it, so it falls into the ramp's darkest band")
    softness: float = opt(0.0, cli="--shadow-softness", metavar="PX", valid=(0.0, 64.0),
                          gui=(0.0, 16.0), unit="pixels",
                          help="soften shadow edges over about PX pixels, in the ramp's "
                               "bands (0: hard, as toon shadows are)")
    # how far surfaces are moved toward the light before the test: the mesh's, not the look's
    bias: float = opt(1.0, cli="--shadow-bias", metavar="TEXELS", valid=(0.0, 16.0),
                      gui=(0.0, 6.0), unit="shadow-map texels", roles=SCENE,
                      help="move each point this many shadow-map texels off its surface, "
                           "along its normal and toward the light (more: no acne on curved "
                           "surfaces; too much: light leaks under objects)")
    map_size: int = opt(2048, cli="--shadow-map-size", metavar="N", choices=SHADOW_MAP_SIZES,
                        choices_text=", ".join(str(n) for n in SHADOW_MAP_SIZES[:-1])
                        + f" or {SHADOW_MAP_SIZES[-1]}", roles=SCENE,
                        help="shadow map side in texels (a cube light's faces: half of it)")
    # VRM 0.x MToon's _ReceiveShadowRate: 0 ignores cast shadows, 1 takes them whole
    receive: float = opt(1.0, cli="--shadow-receive", metavar="0..1", valid=(0.0, 1.0),
                         roles=MATERIAL_LOOK,
                         help="how much of a cast shadow a surface takes (VRM 0.x MToon's "
                              "_ReceiveShadowRate; per material with --material)")


@section("highlight", MATERIAL_LOOK)
@dataclass
class HighlightSettings:
    size: float = opt(0.0, cli="--highlight", metavar="SIZE", valid=(0.0, 1.0), gui=(0.0, 0.2),
                      help="specular band where N.H >= 1 - SIZE (0 turns it off)")
    color: Color4 = opt((1.0,) * 4, cli="--highlight-color", parse=parse_color, metavar="COLOR",
                        check=colour_problem, valid=UNIT_RANGE, help="colour of the highlight band")
    softness: float = opt(0.0, cli="--highlight-softness", metavar="PX", valid=(0.0, 64.0),
                          unit="pixels", help="soften the highlight's edge over PX pixels")


@section("rim", MATERIAL_LOOK)
@dataclass
class RimSettings:
    width: float = opt(0.0, cli="--rim", metavar="WIDTH", valid=(0.0, 1.0), gui=(0.0, 0.6),
                       help="rim band where N.V < WIDTH (0 turns it off)")
    color: Color4 = opt((1.0,) * 4, cli="--rim-color", parse=parse_color, metavar="COLOR",
                        check=colour_problem, valid=UNIT_RANGE, help="colour of the rim band")
    softness: float = opt(0.0, cli="--rim-softness", metavar="PX", valid=(0.0, 64.0),
                          unit="pixels", help="soften the rim's inner edge over PX pixels")
    light_mix: float = opt(0.0, cli="--rim-light-mix", metavar="0..1", valid=(0.0, 1.0),
                           help="0: the rim shows all round; 1: only where a light reaches "
                                "(fresnel rim: times the light reaching the surface)")
    style: RimStyle = opt("band", cli="--rim-style",
                          help="band: a band where N.V < --rim, laid over the colour; "
                               "fresnel: MToon's parametric rim, rim colour x "
                               "(1 - N.V + lift) ^ power, added to the colour")
    fresnel_power: float = opt(5.0, cli="--rim-fresnel-power", metavar="P", valid=(0.0, 100.0),
                               gui=(0.0, 20.0),
                               help="fresnel rim: how fast it fades from the silhouette")
    lift: float = opt(0.0, cli="--rim-lift", metavar="L", valid=(-1.0, 1.0),
                      help="fresnel rim: lifts it toward the middle of the surface")
    matcap: str | None = opt(None, cli="--matcap", metavar="FILE", file=True, check=text_problem,
                             help="matcap image added by the view-space normal (none: the "
                                  "file's own, if any)")
    matcap_color: Color4 = opt((1.0, 1.0, 1.0, 1.0), cli="--matcap-color", parse=parse_color,
                               metavar="COLOR", check=colour_problem, valid=UNIT_RANGE,
                               help="colour the matcap is multiplied by")


@section("UV animation", MATERIAL_LOOK)
@dataclass
class UvAnimationSettings:
    """MToon's UV animation, driven by time (``export.time`` for a still): the textures'
    coordinates scroll and turn about (0.5, 0.5), each speed times the file's mask texture."""

    scroll_x: float = opt(0.0, cli="--uv-scroll-x", metavar="PER_S", valid=(-100.0, 100.0),
                          gui=(-2.0, 2.0), help="UV scroll along u, in texture widths a second")
    scroll_y: float = opt(0.0, cli="--uv-scroll-y", metavar="PER_S", valid=(-100.0, 100.0),
                          gui=(-2.0, 2.0), help="UV scroll along v, in texture heights a second")
    rotation: float = opt(0.0, cli="--uv-rotation", metavar="RAD_S", valid=(-100.0, 100.0),
                          gui=(-6.3, 6.3), help="UV rotation about the texture's centre, in "
                                                "radians a second")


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
    uv_animation: UvAnimationSettings = field(default_factory=UvAnimationSettings)
    shadows: ShadowSettings = field(default_factory=ShadowSettings)
    view: ViewSettings = field(default_factory=ViewSettings)
    camera: CameraSettings = field(default_factory=CameraSettings)
    export: ExportSettings = field(default_factory=ExportSettings)
    #: Each material's look by the name its file gives; travels whole with the look.
    materials: dict[str, MaterialLook] = field(
        default_factory=dict, metadata={"section": Section("material looks", frozenset(LOOK))})

    def copy(self) -> Settings:
        # a deep copy is what a round trip through plain data gives, without leaving the tree
        return copy.deepcopy(self)
