"""The outline pass (2.4): the article's black edge, drawn after every material's fill.

Three methods (``outline.method``): "hull" draws the back faces of a pushed-out copy of the
mesh; "silhouette" and "backface" send triangles with adjacency through a geometry shader
that expands each outline edge into a screen-space quad (glLineWidth above 1 fails in
forward-compatible contexts). Only the candidate faces found on the CPU
(core/shading/outline.py) go to the shader, so no index buffer of every face's adjacency is
kept on the GPU (240 MB at 10M triangles).

Widths follow ``lines.reference_height`` as the line types' do (core/render/lines.py), and
the silhouette leaves open edges to the boundary line when that has a style of its own.
Each material draws its outline in its own look (on or off, width, colour); where the
materials' outlines differ, or one masks holes, each material's faces get a draw of their
own, else the whole mesh is one draw.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from celviewer.core.render.camera import gl_bytes
from celviewer.core.render.chunked import ChunkedVertexArray, chunked_vertex_array
from celviewer.core.render.edge_aa import coverage_passes
from celviewer.core.render.fill_pass import own_color
from celviewer.core.render.frame import Frame
from celviewer.core.render.lines import (
    depth_per_pixel,
    frame_bases,
    silhouette_draws_boundary,
    width_scale,
)
from celviewer.core.render.material_looks import draws_strokes, line_color, outline_drawn
from celviewer.core.render.materials import (
    MaterialPass,
    MaterialResources,
    apply_sampler,
    material_uniforms,
)
from celviewer.core.render.mesh_gpu import MeshGpu
from celviewer.core.render.programs import Programs
from celviewer.core.render.uniforms import UniformValue, set_uniforms
from celviewer.core.shading.outline import OutlineMethod as CandidateMethod
from celviewer.core.shading.outline import all_in_front, faces_near_the_eye, outline_candidates
from celviewer.options import Color4, Settings

#: Depth pull of the outline toward the camera, in NDC units.
OUTLINE_DEPTH_BIAS = 2e-5
#: With the analytic anti-aliasing, the pixels a silhouette edge crosses are pulled toward
#: the camera by the depth a surface at 45 degrees to the screen gains over this many pixels
#: (``outline_edge.glsl``'s ``u_straddle_pull``). Half a pixel keeps Flight Helmet's recessed
#: nameplate outline as whole as MSAA's; a whole pixel drew lines through near surfaces, and
#: the exports' default (analytic) was then farther from a 16-sample picture than MSAA 4.
STRADDLE_PIXELS = 0.5
_ORIGIN = np.zeros(3)


@dataclass(frozen=True)
class OutlineLook:
    """One material's outline: colour, width (unscaled pixels), and whether the silhouette
    draws its open edges too (boundary lines in the outline's own style)."""

    color: tuple[float, ...]
    width: float
    open_edges: bool

    @classmethod
    def of(cls, look: Settings, base: Color4 | None = None) -> OutlineLook | None:
        """None where the look draws no outline; its colour may come from the material's
        ``base`` colour (``outline.color_from_base``)."""
        if not outline_drawn(look):
            return None
        return cls(line_color(look, "outline", base), float(look.outline.width),
                   silhouette_draws_boundary(look))


@dataclass(frozen=True)
class OutlineRun:
    """A range of faces drawn with one outline look; ``masked``: a MASK material's pass
    with a texture, whose lines stop at its holes."""

    first: int
    count: int
    look: OutlineLook
    masked: MaterialPass | None = None


def mtoon_outlined(look: Settings) -> bool:
    """Whether a look draws MToon's outline (a width in screen or world terms) rather than
    one by the scene's outline method."""
    return outline_drawn(look) and look.outline.width_mode != "pixels" and \
        float(look.outline.width_factor) > 0.0


def outline_runs(frame: Frame) -> list[OutlineRun] | None:
    """Each drawing material's faces and outline look, or None when one draw of the whole
    mesh does: every material's outline alike and no material masks holes. Materials that
    draw MToon's outline draw none here (``MToonOutline``)."""
    looks = [None if mtoon_outlined(draw.look) else OutlineLook.of(draw.look, base)
             for draw, base in zip(frame.looks, frame_bases(frame), strict=True)]
    masked = [draw.part if draw.part.alpha_texture and draw.part.material.alpha_mode == "MASK"
              else None for draw in frame.looks]
    if looks[0] is not None and len(set(looks)) == 1 and not any(masked):
        return None
    return [OutlineRun(draw.part.first, draw.part.count, look, mask)
            for draw, look, mask in zip(frame.looks, looks, masked, strict=True)
            if look is not None]


def outline_faces(ctx: moderngl.Context, mesh: MeshGpu, method: CandidateMethod,
                  view_projection: np.ndarray) -> int:
    """Upload the adjacency rows of the faces that can draw ``method``'s outline from this
    view (core/shading/outline.py) into ``mesh`` and return how many."""
    key = (method, view_projection.tobytes())
    if key == mesh.outline_key:
        return mesh.outline_count
    source = mesh.mesh
    near = None
    if not all_in_front(source.positions, view_projection, _ORIGIN, mesh.radius):
        near = faces_near_the_eye(source.positions, source.faces, view_projection)
    mesh.outline_faces = outline_candidates(source.face_planes, source.neighbours,
                                            view_projection, method, near)
    rows = source.adjacency.take(mesh.outline_faces, axis=0)
    data = np.ascontiguousarray(rows, dtype="u4").tobytes()
    index = mesh.outline_index
    if index is None or index.size < len(data):
        size = max(len(data), 2 * (index.size if index is not None else 0), 4096)
        mesh.release_outline_index()
        index = mesh.outline_index = ctx.buffer(reserve=size, dynamic=True)
    if data:
        index.write(data)
    mesh.outline_count = len(rows)
    mesh.outline_key = key
    return len(rows)


def masked_vao(ctx: moderngl.Context, program: moderngl.Program, mesh: MeshGpu, kind: str,
               part: MaterialPass) -> moderngl.VertexArray | ChunkedVertexArray:
    """The vertex array a masked outline program draws (``kind``: "hull", or "candidates"
    for the outline's candidate faces), with the material's texture and uniforms bound.
    Kept with the mesh's outline vertex arrays, so they are freed and rebuilt with them."""
    key = f"masked {kind}"
    vao = mesh.outline_vaos.get(key)
    if vao is None:
        names = ["in_position", "in_smooth_normal", "in_uv"] if kind == "hull" else \
            ["in_position", "in_uv"]
        content = [(mesh.attributes[n][0], mesh.attributes[n][1], n) for n in names
                   if n in program]
        if kind == "hull":
            vao = chunked_vertex_array(ctx, program, content, mesh.faces)
        else:
            vao = ctx.vertex_array(program, content, index_buffer=mesh.outline_index,
                                   index_element_size=4)
        mesh.outline_vaos[key] = vao
    set_uniforms(program, {**material_uniforms(part.material), "u_texture": 0})
    assert part.texture is not None
    apply_sampler(part.texture, part.material)
    part.texture.use(0)
    return vao


class OutlinePass:
    name = "outline"
    reads: tuple[str, ...] = ("mesh", "looks", "camera", "scene.depth")
    writes: tuple[str, ...] = ("scene.color",)

    def __init__(self, ctx: moderngl.Context, programs: Programs,
                 materials: MaterialResources) -> None:
        self.ctx = ctx
        self.programs = programs
        #: The white stand-in texture, for an untextured material's lit colour.
        self.fill_materials = materials

    def run(self, frame: Frame) -> None:
        mesh = frame.mesh
        if mesh is None or not frame.looks:
            return
        mtoon = any(mtoon_outlined(draw.look) for draw in frame.looks)
        if frame.settings.outline.method == "screen" or \
                any(draws_strokes(draw.look, "outline") for draw in frame.looks):
            # the screen-space edge pass (screen_edges.py) or, tapered or with a width curve,
            # the stroke pass (strokes.py) draws the outline; MToon's hulls are still drawn here
            if mtoon:
                self.ctx.enable(moderngl.DEPTH_TEST)
                self._mtoon(frame, mesh)
                self.ctx.disable(moderngl.DEPTH_TEST)
            return
        runs = outline_runs(frame)
        if runs == [] and not mtoon:
            return
        common = OutlineLook.of(frame.looks[0].look, frame_bases(frame)[0]) \
            if runs is None else None
        ctx, outline = self.ctx, frame.settings.outline
        view_projection = frame.camera.view_projection
        scale = width_scale(frame.settings, frame.height)
        shared: dict[str, UniformValue] = {"u_view_projection": gl_bytes(view_projection),
                  "u_viewport": (float(frame.width), float(frame.height)),
                  "u_depth_bias": OUTLINE_DEPTH_BIAS, "u_fill_edge": True,
                  "u_straddle_pull": STRADDLE_PIXELS * depth_per_pixel(
                      frame.settings, view_projection, frame.height) if frame.analytic else 0.0,
                  "u_screen_units": outline.hull_units == "screen",
                  "u_world_width": float(outline.hull_world_width)}

        def styled(look: OutlineLook) -> dict[str, UniformValue]:
            return {"u_outline_color": look.color, "u_width": look.width * scale,
                    "u_skip_open_edges": not look.open_edges}

        def draw(vao: moderngl.VertexArray | ChunkedVertexArray, per_face: int,
                 faces: np.ndarray | None = None, total: int | None = None, kind: str = "",
                 aa_pass: int = 0) -> None:
            mode = moderngl.TRIANGLES if per_face == 3 else moderngl.TRIANGLES_ADJACENCY
            program = self.programs.outline[outline.method]
            if runs is None:
                assert common is not None
                set_uniforms(program, {**shared, **styled(common), "u_aa_pass": aa_pass})
                vao.render(mode, vertices=-1 if total is None else per_face * total)
                return
            for run in runs:
                first, count = run.first, run.count
                if faces is not None:  # a range of the candidate faces
                    low, high = np.searchsorted(faces, (first, first + count))
                    first, count = int(low), int(high - low)
                if not count:
                    continue
                used, used_vao = program, vao
                if run.masked is not None:  # a MASK material: lines stop at its holes
                    used = self.programs.masked_outline(outline.method)
                    used_vao = masked_vao(ctx, used, mesh, kind or outline.method, run.masked)
                set_uniforms(used, {**shared, **styled(run.look), "u_aa_pass": aa_pass})
                used_vao.render(mode, vertices=per_face * count, first=per_face * first)

        ctx.enable(moderngl.DEPTH_TEST)
        if mtoon:
            self._mtoon(frame, mesh)
        if runs == []:
            ctx.disable(moderngl.DEPTH_TEST)
            return
        if outline.method == "hull":
            ctx.enable(moderngl.CULL_FACE)
            ctx.cull_face = "front"
            ctx.depth_func = "<"
            draw(mesh.vao_hull, 3)
            ctx.cull_face = "back"
            ctx.disable(moderngl.CULL_FACE | moderngl.DEPTH_TEST)
            return
        # The quads are built in screen space with either winding: never cull them.
        ctx.disable(moderngl.CULL_FACE)
        ctx.depth_func = "<="
        target = frame.target("scene")
        target.depth_mask = False
        method = outline.method
        assert method != "screen"
        count = outline_faces(ctx, mesh, method, view_projection)
        vao = None
        if count:
            vao = mesh.outline_vaos.get(outline.method)
            if vao is None:
                position = mesh.attributes["in_position"][0]
                vao = ctx.vertex_array(self.programs.outline[outline.method],
                                       [(position, "3f", "in_position")],
                                       index_buffer=mesh.outline_index, index_element_size=4)
                mesh.outline_vaos[outline.method] = vao
        for aa_pass in coverage_passes(ctx, target, frame.analytic and count != 0):
            if vao is not None:
                draw(vao, 6, mesh.outline_faces, count, kind="candidates", aa_pass=aa_pass)
        target.depth_mask = True
        ctx.depth_func = "<"
        ctx.disable(moderngl.DEPTH_TEST)

    def _mtoon(self, frame: Frame, mesh: MeshGpu) -> None:
        """MToon's outlines: each such material's faces as an inverted hull (front faces
        culled, whatever the material's sidedness, as the specification says), pushed out by
        its width factor and width texture, in its colour mixed with its lit colour."""
        ctx = self.ctx
        camera = frame.camera
        model_scale = float(mesh.mesh.source.scale)
        ctx.enable(moderngl.CULL_FACE)
        ctx.cull_face = "front"
        ctx.depth_func = "<"
        for draw in frame.looks:
            look, part = draw.look, draw.part
            if not mtoon_outlined(look) or not part.count:
                continue
            outline = look.outline
            width_map = part.maps.get("outline_width")
            mix = float(outline.lighting_mix)
            texture = part.texture if look.shading.mode == "textured" else None
            program = self.programs.mtoon_outline(width_map is not None, mix > 0.0,
                                                  texture is not None)
            color = own_color(look, frame.settings) or part.material.color
            set_uniforms(program, {
                "u_view_projection": gl_bytes(camera.view_projection),
                "u_outline_color": tuple(outline.color), "u_world_factor":
                outline.width_mode == "world", "u_width_factor": float(outline.width_factor),
                "u_model_scale": model_scale,
                "u_projection_y": float(camera.projection[1, 1]),
                "u_lighting_mix": mix, "u_surface_color": tuple(color),
                "u_outline_width_map": 2, "u_surface_texture": 3})
            if width_map is not None:
                apply_sampler(width_map, part.material)
                width_map.use(2)
            if mix > 0.0:
                surface = texture or self.fill_materials.white()
                if texture is not None:
                    apply_sampler(texture, part.material)
                surface.use(3)
            vao = mesh.outline_vaos.get(f"mtoon {id(program)}")
            if vao is None:
                names = [name for name in ("in_position", "in_smooth_normal", "in_uv")
                         if name in program and name in mesh.attributes]
                content = [(mesh.attributes[n][0], mesh.attributes[n][1], n) for n in names]
                vao = chunked_vertex_array(ctx, program, content, mesh.faces)
                mesh.outline_vaos[f"mtoon {id(program)}"] = vao
            vao.render(moderngl.TRIANGLES, vertices=3 * part.count, first=3 * part.first)
        ctx.cull_face = "back"
        ctx.disable(moderngl.CULL_FACE)
