"""The line pass: crease, boundary, material and intersection lines beside the silhouette.

Each kind's edges come from ``core/geometry/lines.py`` (found once per mesh on the CPU) and
are drawn as ``GL_LINES_ADJACENCY`` through ``shaders/lines.geom``, which decides facing in
screen space and expands every edge into a quad of exact pixel width, as the silhouette's
shader does (glLineWidth above 1 fails in forward-compatible contexts). The quads are depth
tested against the fill with a small pull toward the camera, so hidden edges stay hidden.

Widths follow the image when ``lines.reference_height`` is set: every width (the outline's
too) is in pixels at an image that many pixels tall, times ``height / reference_height``.

Per material: each line type's switch, width, colour and crease angle come from the look of
the material beside the edge. An edge between two materials is drawn as the one whose look
differs from the scene's says (the first face's where both do), so turning a line type on
for one material draws its borders, and turning it off (or "casts no lines") keeps them
clean; where neither differs, the scene decides.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np

from celviewer.core.geometry.lines import line_edges, line_faces, ready_edges
from celviewer.core.meshdata import RenderMesh
from celviewer.core.render.camera import gl_bytes, orbit_direction
from celviewer.core.render.edge_aa import coverage_passes
from celviewer.core.render.frame import Frame
from celviewer.core.render.glsl import compile_program, shader_source, with_defines
from celviewer.core.render.material_looks import (
    base_color,
    line_color,
    outline_drawn,
    stroke_pass_draws,
)
from celviewer.core.render.shader_constants import line_kind
from celviewer.core.render.uniforms import UniformValue, set_uniforms
from celviewer.options import LINE_TYPES, Color4, Settings

#: Shader files of the line program.
LINE_SHADERS = ("outline.vert", "lines.geom", "outline.frag")
#: Least depth pull of interior lines toward the camera, in NDC units.
LINE_DEPTH_BIAS = 4e-4
#: Boundaries sit outside their face, as the silhouette's quads do, and take its bias.
BOUNDARY_DEPTH_BIAS = 2e-5
#: How steep (tan of the angle to the screen) a surface beside each kind of line may rise
#: toward the camera within the line's half width and still not cover it: half of a centred
#: quad lies over a face that may slope toward the camera (a concave crease, and always both
#: sides of an intersection, which lies in the valley between two surfaces).
SLOPES = {"crease": 1.0, "material": 0.5, "intersection": 2.0}


def depth_per_pixel(settings: Settings, view_projection: np.ndarray, height: int) -> float:
    """NDC depth gained by moving one pixel's width toward the camera, at the orbit target:
    the depth a surface at 45 degrees to the screen changes by per pixel across it."""
    camera = settings.camera
    target = np.asarray(camera.target, dtype=float)
    toward = orbit_direction(camera.azimuth, camera.elevation)
    up = np.cross(toward, np.cross(np.array([0.0, 1.0, 0.0]), toward))
    up = up / max(np.linalg.norm(up), 1e-12)
    step = 1e-3 * max(camera.distance, 1e-3)

    def ndc(point: np.ndarray) -> np.ndarray:
        clip = view_projection @ np.append(point, 1.0)
        normalised: np.ndarray = clip[:3] / clip[3]
        return normalised

    centre = ndc(target)
    pixels = abs(ndc(target + up * step)[1] - centre[1]) * height / 2.0
    depth = abs(centre[2] - ndc(target + toward * step)[2])
    return float(depth / pixels) if pixels > 0 else 0.0


def width_scale(settings: Settings, height: int) -> float:
    """What every line width is multiplied by for an image ``height`` pixels tall."""
    reference = float(settings.lines.reference_height)
    return height / reference if reference > 0 else 1.0


@dataclass(frozen=True)
class LineStyle:
    colour: Color4
    width: float


def line_style(settings: Settings, kind: str, base: Color4 | None = None) -> LineStyle:
    """The colour and width (unscaled) of line ``kind``: its own, or the outline's; the
    colour from the material's ``base`` colour where a factor asks for it."""
    width = getattr(settings.lines, f"{kind}_width")
    return LineStyle(line_color(settings, kind, base),
                     float(settings.outline.width if width is None else width))


def frame_bases(frame: Frame) -> list[Color4]:
    """Each material's base colour, which lines may take their colour from."""
    mesh = frame.mesh
    colours = mesh is not None and mesh.mesh.colors is not None
    return [base_color(draw.look, frame.settings, draw.part.material, colours)
            for draw in frame.looks]


def silhouette_draws_boundary(settings: Settings) -> bool:
    """Whether the silhouette shader draws the open edges itself, as it always has: when
    boundary lines are on in the outline's own style. Otherwise it leaves them out and the
    boundary line (if on) draws them in its style."""
    outline = settings.outline
    if not settings.lines.boundary:
        return False
    style = line_style(settings, "boundary")
    return (outline_drawn(settings) and style.width == float(outline.width)
            and style.colour == tuple(outline.color))


def _boundary_is_outline(settings: Settings) -> bool:
    """Open edges in the outline's own style belong to the outline: off with it, as before
    line types existed."""
    lines = settings.lines
    following = lines.boundary_color is None and lines.boundary_width is None
    return following and not outline_drawn(settings)


@dataclass(frozen=True)
class LineLook:
    """How one material draws one line type: colour, width (unscaled pixels) and, for
    creases, the angle."""

    colour: Color4
    width: float
    angle: float | None = None

    @classmethod
    def of(cls, look: Settings, kind: str, base: Color4 | None = None) -> LineLook | None:
        """None where ``look`` draws no lines of ``kind``: off, 0 wide, or open edges that the
        outline draws (or, in its style, leaves out with it)."""
        if not getattr(look.lines, kind):
            return None
        if kind == "boundary" and (_boundary_is_outline(look) or silhouette_draws_boundary(look)):
            return None
        style = line_style(look, kind, base)
        if style.width <= 0:
            return None
        return cls(style.colour, style.width,
                   float(look.lines.crease_angle) if kind == "crease" else None)


def _labels(looks: list[LineLook | None]) -> tuple[int, ...]:
    """Each look's index of the first look equal to it (-1: draws none): which looks draw
    alike, and so how the edges split, whatever their colours and widths."""
    return tuple(-1 if look is None else looks.index(look) for look in looks)


def edge_looks(faces: np.ndarray, face_look: np.ndarray, looks: Sequence[Any],
               angle: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Which edges (found at crease ``angle``) draw, and the index in ``looks`` of the look
    each draws with. ``looks[0]`` is the scene's, ``face_look`` the index of each face's
    material's look, ``faces`` the two faces of each edge: an edge takes its first face's
    look, unless only the second face's look differs from the scene's."""
    differs = np.array([look != looks[0] for look in looks])
    first, second = face_look.take(faces[:, 0]), face_look.take(faces[:, 1])
    chosen = np.where(differs.take(first) | ~differs.take(second), first, second)
    keep = np.array([look is not None and look.angle == angle for look in looks],
                    dtype=bool).take(chosen)
    return keep, chosen


def drawn_edges(edges: np.ndarray, faces: np.ndarray, face_look: np.ndarray,
                looks: list[LineLook | None], angle: float | None) -> tuple[np.ndarray,
                                                                      np.ndarray]:
    """The edges of ``edge_looks`` that draw, and the index in ``looks`` of each's look."""
    keep, chosen = edge_looks(faces, face_look, looks, angle)
    return edges.compress(keep, axis=0), chosen.compress(keep)


def face_looks(frame: Frame) -> np.ndarray:
    """(F,) each face's index in ``[scene, *frame.looks]``: its material's look."""
    assert frame.mesh is not None
    face_look = np.zeros(len(frame.mesh.mesh.faces), dtype=np.intp)
    for index, draw in enumerate(frame.looks):
        face_look[draw.part.first:draw.part.first + draw.part.count] = index + 1
    return face_look


@dataclass
class _Upload:
    buffer: moderngl.Buffer | None
    vao: moderngl.VertexArray | None
    #: (look label, first edge, edges) of each run of the buffer.
    runs: list[tuple[int, int, int]]

    def release(self) -> None:
        if self.vao is not None:
            self.vao.release()
        if self.buffer is not None:
            self.buffer.release()


class LinePass:
    """The line program and each mesh's uploaded edges; owned by the renderer."""

    name = "lines"
    reads: tuple[str, ...] = ("mesh", "looks", "camera", "scene.depth")
    writes: tuple[str, ...] = ("scene.color",)

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        vertex, geometry, fragment = LINE_SHADERS
        # EDGE_QUADS: the quads carry what the analytic anti-aliasing needs (edge_aa.py)
        self.program = compile_program(ctx, "lines", {
            name: (file, with_defines(shader_source(file), ["#define EDGE_QUADS"]))
            for name, file in (("vertex_shader", vertex), ("geometry_shader", geometry),
                               ("fragment_shader", fragment))})
        #: (kind, how the materials' looks split the edges) -> the edges uploaded for ``_mesh``.
        self._uploaded: dict[tuple[object, ...], _Upload] = {}
        self._mesh: RenderMesh | None = None

    def forget_mesh(self) -> None:
        """Free the edges of the mesh drawn so far (the renderer got a new one)."""
        for upload in self._uploaded.values():
            upload.release()
        self._uploaded.clear()
        self._mesh = None

    def release(self) -> None:
        self.forget_mesh()
        self.program.release()

    def _upload(self, mesh: RenderMesh, key: tuple[object, ...], edges: np.ndarray,
                runs: list[tuple[int, int, int]]) -> _Upload:
        # one crease angle and one split by materials per kind at a time on the GPU
        for stale in [k for k in self._uploaded if k[0] == key[0]]:
            self._uploaded.pop(stale).release()
        upload = _Upload(None, None, [])
        if len(edges):
            buffer = self.ctx.buffer(np.ascontiguousarray(edges, dtype="f4").tobytes())
            vao = self.ctx.vertex_array(self.program, [(buffer, "3f", "in_position")])
            upload = _Upload(buffer, vao, runs)
        self._uploaded[key] = upload
        return upload

    def _edges(self, mesh: RenderMesh, kind: str, angle: float | None) -> np.ndarray | None:
        # the others are a few vectorised passes; intersections may take seconds and are
        # found off the drawing thread (core/geometry/lines.py: prepare)
        angle = 0.0 if angle is None else angle
        return ready_edges(mesh, kind, angle) if kind == "intersection" else \
            line_edges(mesh, kind, angle)

    def _runs(self, frame: Frame, kind: str, looks: list[LineLook | None],
              scene: LineLook | None) -> _Upload | None:
        """The edges of ``kind`` uploaded in runs by the look that draws them (None: not
        found yet)."""
        mesh = frame.mesh.mesh if frame.mesh is not None else None
        assert mesh is not None
        if mesh is not self._mesh:
            self.forget_mesh()
            self._mesh = mesh
        every = [scene, *looks]
        labels = _labels(every)
        angles = tuple(sorted({look.angle for look in looks if look is not None},
                              key=lambda angle: angle or 0.0))
        alike = len(set(looks)) == 1
        key = (kind, angles, labels if not alike else None)
        found = self._uploaded.get(key)
        if found is not None:
            return found
        if alike:  # every material draws these lines alike: one run of every edge
            edges = self._edges(mesh, kind, angles[0])
            if edges is None:
                return None
            return self._upload(mesh, key, edges, [(1, 0, len(edges))])  # looks[0]
        face_look = face_looks(frame)
        parts = []
        for angle in angles:
            edges = self._edges(mesh, kind, angle)
            faces = line_faces(mesh, kind, 0.0 if angle is None else angle)
            if edges is None or faces is None:
                return None
            parts.append(drawn_edges(edges, faces, face_look, every, angle))
        edges = np.concatenate([part[0] for part in parts])
        label = np.asarray(labels).take(np.concatenate([part[1] for part in parts]))
        order = np.argsort(label, kind="stable")
        edges, label = edges.take(order, axis=0), label.take(order)
        starts = np.flatnonzero(np.diff(label, prepend=-1))
        ends = np.append(starts[1:], len(label))[:len(starts)]
        runs = [(int(label[s]), int(s), int(e - s)) for s, e in zip(starts, ends, strict=True)]
        return self._upload(mesh, key, edges, runs)

    def run(self, frame: Frame) -> None:
        """Draw every line type the materials' looks turn on, over the filled mesh (depth test
        on, depth writes off, so line types never hide one another); ``frame.analytic``:
        their coverage computed per pixel (edge_aa.py)."""
        if frame.mesh is None or not frame.looks:
            return
        ctx, program, settings = self.ctx, self.program, frame.settings
        view_projection = frame.camera.view_projection
        scale = width_scale(settings, frame.height)
        per_pixel: float | None = None
        target = frame.target("scene")
        started = False
        bases = frame_bases(frame)
        for kind in LINE_TYPES:
            if stroke_pass_draws(frame.looks, kind):
                continue  # tapered or with a width curve: the stroke pass draws them
            looks = [LineLook.of(draw.look, kind, base)
                     for draw, base in zip(frame.looks, bases, strict=True)]
            if not any(looks):
                continue
            scene = LineLook.of(settings, kind, settings.shading.base_color)
            upload = self._runs(frame, kind, looks, scene)
            if upload is None or upload.vao is None:
                continue
            if not started:
                set_uniforms(program, {"u_view_projection": gl_bytes(view_projection),
                                       "u_viewport": (float(frame.width), float(frame.height))})
                ctx.enable(moderngl.DEPTH_TEST)
                ctx.disable(moderngl.CULL_FACE)
                ctx.depth_func = "<="
                target.depth_mask = False
                per_pixel = depth_per_pixel(settings, view_projection, frame.height)
                started = True
            every = [scene, *looks]
            for label, first, count in upload.runs:
                look = every[label]
                assert look is not None and per_pixel is not None
                pull = BOUNDARY_DEPTH_BIAS if kind == "boundary" else max(
                    LINE_DEPTH_BIAS, SLOPES[kind] * 0.5 * look.width * scale * per_pixel)
                values: dict[str, UniformValue] = {
                    "u_kind": int(line_kind(kind)), "u_outline_color": look.colour,
                    "u_width": look.width * scale, "u_depth_bias": pull,
                    "u_fill_edge": kind == "boundary"}
                for aa_pass in coverage_passes(ctx, target, frame.analytic):
                    set_uniforms(program, {**values, "u_aa_pass": int(aa_pass)})
                    upload.vao.render(moderngl.LINES_ADJACENCY, vertices=4 * count,
                                      first=4 * first)
        if started:
            target.depth_mask = True
            ctx.depth_func = "<"
            ctx.disable(moderngl.DEPTH_TEST)
