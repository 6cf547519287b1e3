"""The line pass: crease, boundary, material and intersection lines beside the silhouette.

Each kind's edges come from ``core/geometry/lines.py`` (found once per mesh on the CPU) and
are drawn as ``GL_LINES_ADJACENCY`` through ``shaders/lines.geom``, which decides facing in
screen space and expands every edge into a quad of exact pixel width, as the silhouette's
shader does (glLineWidth above 1 fails in forward-compatible contexts). The quads are depth
tested against the fill with a small pull toward the camera, so hidden edges stay hidden.

Widths follow the image when ``lines.reference_height`` is set: every width (the outline's
too) is in pixels at an image that many pixels tall, times ``height / reference_height``.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from celviewer.core.geometry.lines import line_edges, line_faces, ready_edges
from celviewer.core.meshdata import RenderMesh
from celviewer.core.render.camera import gl_bytes, orbit_direction
from celviewer.core.render.edge_aa import coverage_passes
from celviewer.core.render.gl import uniform
from celviewer.core.render.glsl import compile_program, shader_source, with_defines
from celviewer.options import LINE_TYPES, Color4, Settings

#: Shader files of the line program.
LINE_SHADERS = ("outline.vert", "lines.geom", "outline.frag")
#: The geometry shader's ``u_kind`` of each line type.
KIND_CODES = {"crease": 0, "material": 1, "boundary": 2, "intersection": 3}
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


def line_style(settings: Settings, kind: str) -> LineStyle:
    """The colour and width (unscaled) of line ``kind``: its own, or the outline's."""
    lines, outline = settings.lines, settings.outline
    colour = getattr(lines, f"{kind}_color")
    width = getattr(lines, f"{kind}_width")
    return LineStyle(tuple(outline.color if colour is None else colour),  # type: ignore[arg-type]
                     float(outline.width if width is None else width))


def enabled_kinds(settings: Settings) -> list[str]:
    return [kind for kind in LINE_TYPES if getattr(settings.lines, kind)]


def silhouette_draws_boundary(settings: Settings) -> bool:
    """Whether the silhouette shader draws the open edges itself, as it always has: when
    boundary lines are on in the outline's own style. Otherwise it leaves them out and the
    boundary line (if on) draws them in its style."""
    outline = settings.outline
    if not settings.lines.boundary:
        return False
    style = line_style(settings, "boundary")
    return (outline.enabled and outline.width > 0 and style.width == float(outline.width)
            and style.colour == tuple(outline.color))


def silent_materials(mesh: RenderMesh, settings: Settings) -> frozenset[str]:
    """The names of the mesh's materials whose override turns "casts lines" off."""
    names = {o.name for o in settings.materials if not o.casts_lines}
    if not names:
        return frozenset()
    return frozenset(material.name for material, _, _ in mesh.source.spans()
                     if material.name in names)


def silent_faces(mesh: RenderMesh, names: frozenset[str]) -> np.ndarray:
    """(F,) bool: the faces of materials ``names``."""
    silent = np.zeros(len(mesh.faces), dtype=bool)
    for material, first, count in mesh.source.spans():
        if material.name in names:
            silent[first:first + count] = True
    return silent


def _boundary_is_outline(settings: Settings) -> bool:
    """Open edges in the outline's own style belong to the outline: off with it, as before
    line types existed."""
    lines, outline = settings.lines, settings.outline
    following = lines.boundary_color is None and lines.boundary_width is None
    return following and not (outline.enabled and outline.width > 0)


class LinePass:
    """The line program and each mesh's uploaded edges; owned by the renderer."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        vertex, geometry, fragment = LINE_SHADERS
        # EDGE_QUADS: the quads carry what the analytic anti-aliasing needs (edge_aa.py)
        self.program = compile_program(ctx, "lines", {
            name: (file, with_defines(shader_source(file), ["#define EDGE_QUADS"]))
            for name, file in (("vertex_shader", vertex), ("geometry_shader", geometry),
                               ("fragment_shader", fragment))})
        #: (kind, crease angle, silent materials) -> (buffer, vertex array, primitive count)
        #: for ``_mesh``.
        self._uploaded: dict[tuple[str, float | None, frozenset[str]],
                             tuple[moderngl.Buffer | None, moderngl.VertexArray | None, int]] = {}
        self._mesh: RenderMesh | None = None

    def forget_mesh(self) -> None:
        """Free the edges of the mesh drawn so far (the renderer got a new one)."""
        for buffer, vao, _ in self._uploaded.values():
            if vao is not None:
                vao.release()
            if buffer is not None:
                buffer.release()
        self._uploaded.clear()
        self._mesh = None

    def release(self) -> None:
        self.forget_mesh()
        self.program.release()

    def _edges(self, mesh: RenderMesh, kind: str, angle: float,
               silent: frozenset[str] = frozenset()) -> tuple[moderngl.VertexArray | None, int]:
        """The uploaded edges of ``kind``, without those beside a face of a ``silent``
        material."""
        if mesh is not self._mesh:
            self.forget_mesh()
            self._mesh = mesh
        key = (kind, angle if kind == "crease" else None, silent)
        found = self._uploaded.get(key)
        if found is None:
            # one crease angle and one set of silent materials at a time on the GPU
            for stale in [k for k in self._uploaded if k[0] == kind]:
                buffer, vao, _ = self._uploaded.pop(stale)
                if vao is not None:
                    vao.release()
                if buffer is not None:
                    buffer.release()
            # the others are a few vectorised passes; intersections may take seconds and
            # are found off the drawing thread (core/geometry/lines.py: prepare)
            edges = ready_edges(mesh, kind, angle) if kind == "intersection" else \
                line_edges(mesh, kind, angle)
            if edges is None:
                return None, 0
            faces = line_faces(mesh, kind, angle) if silent else None
            if faces is not None:
                beside = silent_faces(mesh, silent).take(faces).any(axis=1)
                edges = edges.compress(~beside, axis=0)
            if len(edges):
                buffer = self.ctx.buffer(np.ascontiguousarray(edges, dtype="f4").tobytes())
                vao = self.ctx.vertex_array(self.program, [(buffer, "3f", "in_position")])
                found = (buffer, vao, len(edges))
            else:
                found = (None, None, 0)
            self._uploaded[key] = found
        return found[1], found[2]

    def draw(self, target: moderngl.Framebuffer, mesh: RenderMesh, settings: Settings,
             view_projection: np.ndarray, width: int, height: int,
             antialias: bool = False) -> None:
        """Draw every enabled line type over the filled mesh (depth test on, depth writes
        off, so line types never hide one another); ``antialias``: their coverage computed
        per pixel (edge_aa.py)."""
        kinds = enabled_kinds(settings)
        if not kinds:
            return
        # Open edges in the outline's style are the outline's: the silhouette shader draws
        # them, and the hull and back-face methods leave them out, as they always have.
        if "boundary" in kinds and (_boundary_is_outline(settings)
                                    or silhouette_draws_boundary(settings)):
            kinds.remove("boundary")
        scale = width_scale(settings, height)
        ctx, program = self.ctx, self.program
        uniform(program, "u_view_projection").write(gl_bytes(view_projection))
        uniform(program, "u_viewport").value = (float(width), float(height))
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.CULL_FACE)
        ctx.depth_func = "<="
        target.depth_mask = False
        angle = float(settings.lines.crease_angle)
        per_pixel = depth_per_pixel(settings, view_projection, height)
        silent = silent_materials(mesh, settings)
        for kind in kinds:
            style = line_style(settings, kind)
            if style.width <= 0:
                continue
            # a material that casts no lines draws none beside its faces, as its outline
            vao, count = self._edges(mesh, kind, angle, silent)
            if vao is None:
                continue
            uniform(program, "u_kind").value = KIND_CODES[kind]
            uniform(program, "u_outline_color").value = style.colour
            uniform(program, "u_width").value = style.width * scale
            pull = BOUNDARY_DEPTH_BIAS if kind == "boundary" else max(
                LINE_DEPTH_BIAS, SLOPES[kind] * 0.5 * style.width * scale * per_pixel)
            uniform(program, "u_depth_bias").value = pull
            for aa_pass in coverage_passes(ctx, target, antialias):
                uniform(program, "u_aa_pass").value = aa_pass
                vao.render(moderngl.LINES_ADJACENCY, vertices=4 * count)
        target.depth_mask = True
