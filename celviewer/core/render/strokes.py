"""The stroke pass: lines with tapered ends and width curves.

A line type (or the silhouette outline) whose look has a taper (``--outline-taper``,
``--crease-line-taper``...) or a width curve (``--outline-width-by``...) is drawn here instead
of by the line pass (or the outline pass): its edges from this view are found and chained
into strokes on the CPU (``core/geometry/strokes.py``), each point's width is its curve's
times its taper (0 at a stroke's ends, 1 once ``taper`` pixels in), and every edge becomes a
quad whose width runs from one end's to the other's (``shaders/strokes.geom``). Widths and
tapers are pixels at the reference height, scaled as every line's (``lines.width_scale``).

:func:`frame_strokes` is also what the SVG writer draws from (``export/svg.py``): the same
edges, chains and widths.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import moderngl
import numpy as np

from celviewer.core.errors import CelviewerError
from celviewer.core.geometry.alpha_cut import cut_at_holes
from celviewer.core.geometry.lines import line_edges, line_faces, ready_edges
from celviewer.core.geometry.strokes import (
    Chains,
    EdgeSet,
    chain,
    clip_points,
    facing,
    silhouette_edges,
    taper_factors,
    taper_pieces,
    to_screen,
    visible_edges,
)
from celviewer.core.geometry.width_curves import curve_widths, distance_range
from celviewer.core.render.camera import gl_bytes
from celviewer.core.render.edge_aa import coverage_passes
from celviewer.core.render.frame import Frame
from celviewer.core.render.glsl import compile_program, shader_source, with_defines
from celviewer.core.render.lines import (
    BOUNDARY_DEPTH_BIAS,
    LINE_DEPTH_BIAS,
    SLOPES,
    LineLook,
    depth_per_pixel,
    edge_looks,
    face_looks,
    frame_bases,
    silhouette_draws_boundary,
    width_scale,
)
from celviewer.core.render.material_looks import (
    line_color,
    line_setting,
    outline_drawn,
    stroke_pass_draws,
)
from celviewer.core.render.uniforms import UniformValue, set_uniforms
from celviewer.core.shading.outline import outline_candidates
from celviewer.options import LINE_TYPES, Color4, Settings, WidthCurve, parse_width_curve

#: What draws strokes: the silhouette outline, then the line types.
STROKE_KINDS = ("outline", *LINE_TYPES)
#: Shader files of the stroke program.
STROKE_SHADERS = ("strokes.vert", "strokes.geom", "outline.frag")
#: The silhouette's pull toward the camera (outline_pass.OUTLINE_DEPTH_BIAS).
_OUTLINE_BIAS = 2e-5


@dataclass(frozen=True)
class StrokeLook:
    """How one material draws one kind of line as strokes: colour, width and taper
    (unscaled pixels), width curve and, for creases, the angle."""

    colour: Color4
    width: float
    taper: float
    curve: WidthCurve
    angle: float | None = None

    @classmethod
    def of(cls, look: Settings, kind: str, base: Color4 | None) -> StrokeLook | None:
        """None where ``look`` draws no line of ``kind``."""
        if kind == "outline":
            if not outline_drawn(look):
                return None
            colour, width, angle = line_color(look, kind, base), float(look.outline.width), None
        else:
            line = LineLook.of(look, kind, base)
            if line is None:
                return None
            colour, width, angle = line.colour, line.width, line.angle
        taper = float(line_setting(look, kind, "taper"))  # type: ignore[arg-type]
        curve = parse_width_curve(str(line_setting(look, kind, "width_by")))
        return cls(colour, width, taper, curve, angle)


@dataclass
class FrameStrokes:
    """The strokes of one kind in one frame: the edges, the index of each edge's look in
    ``looks`` (0: the scene's), their chains and each point's width in pixels (scaled)."""

    kind: str
    edges: EdgeSet
    labels: np.ndarray
    looks: list[StrokeLook | None]
    chains: Chains
    screen: np.ndarray  # (S, 2, 2) pixels, origin bottom-left
    widths: np.ndarray  # (S, 2)

    @property
    def one_sided(self) -> bool:
        return self.kind in ("outline", "boundary")


class StrokeInputs:
    """What stroke widths read beyond the frame, kept between frames: textures of texture
    curves (by file name) and the mesh's distance span from the last eye."""

    def __init__(self) -> None:
        self.textures: dict[str, np.ndarray | None] = {}
        self.warnings: list[str] = []
        self._span: tuple[object, tuple[float, float]] | None = None

    def texture(self, name: str) -> np.ndarray | None:
        if name not in self.textures:
            from celviewer.core.io.textures import read_texture

            try:
                self.textures[name] = read_texture(name)[0]
            except CelviewerError as error:
                self.textures[name] = None
                self.warnings.append(f"{error} The width curve draws constant widths.")
        return self.textures[name]

    def span(self, frame: Frame) -> tuple[float, float]:
        assert frame.mesh is not None
        key = (id(frame.mesh.mesh), frame.camera.eye.tobytes())
        if self._span is None or self._span[0] != key:
            self._span = (key, distance_range(frame.mesh.mesh, frame.camera.eye))
        return self._span[1]


def _outline_edges(frame: Frame, face_look: np.ndarray,
                   looks: Sequence[StrokeLook | None]) -> tuple[EdgeSet, np.ndarray]:
    assert frame.mesh is not None
    mesh = frame.mesh.mesh
    view_projection = frame.camera.view_projection
    draws_open = np.array([False] + [silhouette_draws_boundary(draw.look)
                                     for draw in frame.looks])
    # only the faces that can draw the silhouette from here (core/shading/outline.py)
    candidates = outline_candidates(mesh.face_planes, mesh.neighbours, view_projection,
                                    "silhouette")
    edges = silhouette_edges(mesh, view_projection, frame.size,
                             open_edges=draws_open.take(face_look), faces=candidates)
    labels = face_look.take(edges.faces)
    drawn = np.array([look is not None for look in looks]).take(labels)
    return edges.take(drawn), labels.compress(drawn)


def _line_type_edges(frame: Frame, kind: str, face_look: np.ndarray,
                     looks: Sequence[StrokeLook | None]) -> tuple[EdgeSet, np.ndarray] | None:
    assert frame.mesh is not None
    mesh = frame.mesh.mesh
    angles = sorted({look.angle for look in looks if look is not None},
                    key=lambda angle: angle or 0.0)
    parts, labels = [], []
    for angle in angles:
        at = 0.0 if angle is None else angle
        primitives = ready_edges(mesh, kind, at) if kind == "intersection" else \
            line_edges(mesh, kind, at)
        faces = line_faces(mesh, kind, at)
        if primitives is None or faces is None:
            return None  # intersections still being found
        keep, chosen = edge_looks(faces, face_look, list(looks), angle)
        keep &= facing(primitives, kind, frame.camera.view_projection, frame.size)
        parts.append(visible_edges(primitives[keep], faces[keep], kind))
        labels.append(chosen.compress(keep))
    if not parts:
        return EdgeSet(np.zeros((0, 2, 3)), np.zeros(0, np.int64)), np.zeros(0, np.int64)
    inside = None if parts[0].inside is None else np.concatenate([p.inside for p in parts
                                                                   if p.inside is not None])
    return EdgeSet(np.concatenate([p.points for p in parts]),
                   np.concatenate([p.faces for p in parts]), inside), np.concatenate(labels)


def _without_holes(frame: Frame, face_look: np.ndarray, edges: EdgeSet, labels: np.ndarray,
                   screen: np.ndarray) -> tuple[EdgeSet, np.ndarray, np.ndarray]:
    """The edges cut where they cross a MASK material's holes (``core/geometry/alpha_cut.py``),
    so strokes end, and taper, at a hole's rim as every outline method's lines stop there."""
    assert frame.mesh is not None
    materials = [draw.part.material for draw in frame.looks]
    lengths = np.linalg.norm(screen[:, 1] - screen[:, 0], axis=1)
    cut = cut_at_holes(frame.mesh.mesh, edges.points, edges.faces, lengths, face_look - 1,
                       materials)
    if cut is None:
        return edges, labels, screen
    owner, fractions = cut
    ends = edges.points.take(owner, axis=0)
    # the ends kept whole bit for bit, so chaining still finds them equal to their neighbours'
    points = ends[:, :1] + (ends[:, 1:] - ends[:, :1]) * fractions[:, :, None]
    points = np.where((fractions == 0.0)[:, :, None], ends[:, :1], points)
    points = np.where((fractions == 1.0)[:, :, None], ends[:, 1:], points)
    kept = EdgeSet(points, edges.faces.take(owner),
                   None if edges.inside is None else edges.inside.take(owner, axis=0))
    return kept, labels.take(owner), to_screen(
        clip_points(points, frame.camera.view_projection), frame.size)


def frame_strokes(frame: Frame, kind: str, inputs: StrokeInputs) -> FrameStrokes | None:
    """The strokes of ``kind`` ("outline" or a line type) that ``frame`` draws, with each
    point's width (None: no material draws them, or intersections are not found yet)."""
    if frame.mesh is None or not frame.looks:
        return None
    settings = frame.settings
    bases = frame_bases(frame)
    looks = [StrokeLook.of(settings, kind, settings.shading.base_color),
             *(StrokeLook.of(draw.look, kind, base)
               for draw, base in zip(frame.looks, bases, strict=True))]
    if not any(looks[1:]):
        return None
    face_look = face_looks(frame)
    found = _outline_edges(frame, face_look, looks) if kind == "outline" else \
        _line_type_edges(frame, kind, face_look, looks)
    if found is None:
        return None
    edges, labels = found
    view_projection = frame.camera.view_projection
    screen = to_screen(clip_points(edges.points, view_projection), frame.size)
    edges, labels, screen = _without_holes(frame, face_look, edges, labels, screen)
    scale = width_scale(settings, frame.height)
    look_taper = np.array([0.0 if look is None else look.taper * scale for look in looks])
    chains = chain(edges.points, screen, labels, float(settings.lines.split_angle))
    lengths = np.linalg.norm(screen[:, 1] - screen[:, 0], axis=1)
    pieces = taper_pieces(chains, lengths, look_taper.take(labels))
    if int(pieces.max(initial=1)) > 1:
        owner, fractions, chains = chains.subdivide(lengths, pieces)
        ends = edges.points.take(owner, axis=0)
        points = ends[:, :1] + (ends[:, 1:] - ends[:, :1]) * fractions[:, :, None]
        edges = EdgeSet(points, edges.faces.take(owner),
                        None if edges.inside is None else edges.inside.take(owner, axis=0))
        labels = labels.take(owner)
        screen = to_screen(clip_points(points, view_projection), frame.size)
        lengths = lengths.take(owner) / pieces.take(owner)
    widths = np.zeros((len(edges), 2))
    for label in np.unique(labels):
        look = looks[int(label)]
        assert look is not None
        rows = np.flatnonzero(labels == label)
        texture = inputs.texture(look.curve.file) if look.curve.kind == "texture" else None
        span = inputs.span(frame) if look.curve.kind == "distance" else None
        widths[rows] = curve_widths(look.curve, np.full(len(rows), look.width), frame.mesh.mesh,
                                    edges.faces[rows], edges.points[rows], frame.camera.eye,
                                    texture, span)
    widths = widths * scale * taper_factors(chains, lengths, look_taper.take(labels))
    return FrameStrokes(kind, edges, labels, looks, chains, screen, widths)


class StrokePass:
    """Draws the kinds of line whose looks have a taper or a width curve."""

    name = "strokes"
    reads: tuple[str, ...] = ("mesh", "looks", "camera", "scene.depth")
    writes: tuple[str, ...] = ("scene.color",)

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        vertex, geometry, fragment = STROKE_SHADERS
        self.program = compile_program(ctx, "strokes", {
            name: (file, with_defines(shader_source(file), ["#define EDGE_QUADS"]))
            for name, file in (("vertex_shader", vertex), ("geometry_shader", geometry),
                               ("fragment_shader", fragment))})
        self.inputs = StrokeInputs()
        self._buffer: moderngl.Buffer | None = None
        self._vao: moderngl.VertexArray | None = None

    def release(self) -> None:
        if self._vao is not None:
            self._vao.release()
        if self._buffer is not None:
            self._buffer.release()
        self._vao = self._buffer = None
        self.program.release()

    def _upload(self, data: bytes) -> moderngl.VertexArray:
        if self._buffer is None or self._buffer.size < len(data):
            if self._vao is not None:
                self._vao.release()
            if self._buffer is not None:
                self._buffer.release()
            self._buffer = self.ctx.buffer(reserve=max(len(data), 1 << 16), dynamic=True)
            self._vao = self.ctx.vertex_array(self.program, [
                (self._buffer, "3f 1f 3f", "in_position", "in_width", "in_inside")])
        self._buffer.write(data)
        assert self._vao is not None
        return self._vao

    def run(self, frame: Frame) -> None:
        if frame.mesh is None or not frame.looks:
            return
        drawn = [found for kind in STROKE_KINDS
                 if stroke_pass_draws(frame.looks, kind)
                 for found in [frame_strokes(frame, kind, self.inputs)]
                 if found is not None and len(found.edges)]
        if not drawn:
            return
        ctx, program, target = self.ctx, self.program, frame.target("scene")
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.CULL_FACE)
        ctx.depth_func = "<="
        target.depth_mask = False
        per_pixel = depth_per_pixel(frame.settings, frame.camera.view_projection, frame.height)
        set_uniforms(program, {"u_view_projection": gl_bytes(frame.camera.view_projection),
                               "u_viewport": (float(frame.width), float(frame.height))})
        for strokes in drawn:
            order = np.argsort(strokes.labels, kind="stable")
            labels = strokes.labels.take(order)
            inside = strokes.edges.inside if strokes.edges.inside is not None else \
                strokes.edges.points[:, 0]
            data = np.concatenate([
                strokes.edges.points.take(order, axis=0),
                strokes.widths.take(order, axis=0)[:, :, None],
                np.repeat(inside.take(order, axis=0)[:, None], 2, axis=1)], axis=2)
            vao = self._upload(np.ascontiguousarray(data, dtype="f4").tobytes())
            starts = np.flatnonzero(np.r_[True, labels[1:] != labels[:-1]])
            ends = np.r_[starts[1:], len(labels)]
            for start, end in zip(starts, ends, strict=True):
                look = strokes.looks[int(labels[start])]
                assert look is not None
                widest = float(strokes.widths[order[start:end]].max(initial=0.0))
                if strokes.kind == "outline":
                    pull = _OUTLINE_BIAS
                elif strokes.kind == "boundary":
                    pull = BOUNDARY_DEPTH_BIAS
                else:
                    pull = max(LINE_DEPTH_BIAS, SLOPES[strokes.kind] * 0.5 * widest * per_pixel)
                values: dict[str, UniformValue] = {
                    "u_outline_color": look.colour, "u_depth_bias": pull,
                    "u_one_sided": strokes.one_sided}
                for aa_pass in coverage_passes(ctx, target, frame.analytic):
                    set_uniforms(program, {**values, "u_aa_pass": int(aa_pass)})
                    vao.render(moderngl.LINES, vertices=2 * int(end - start),
                               first=2 * int(start))
        target.depth_mask = True
        ctx.depth_func = "<"
        ctx.disable(moderngl.DEPTH_TEST)
