"""The outline pass: the article's black edge, drawn after every material's fill.

Three methods (``outline.method``): "hull" draws the back faces of a pushed-out copy of the
mesh; "silhouette" and "backface" send triangles with adjacency through a geometry shader
that expands each outline edge into a screen-space quad (glLineWidth above 1 fails in
forward-compatible contexts). Only the candidate faces found on the CPU
(core/shading/outline.py) go to the shader, so no index buffer of every face's adjacency is
kept on the GPU (240 MB at 10M triangles).

Widths follow ``lines.reference_height`` as the line types' do (core/render/lines.py), and
the silhouette leaves open edges to the boundary line when that has a style of its own.
Materials that change the outline, or mask holes, get a draw of their own faces
(core/render/materials.py).
"""

from __future__ import annotations

from typing import Any

import moderngl
import numpy as np

from celviewer.core.render.camera import gl_bytes
from celviewer.core.render.chunked import ChunkedVertexArray
from celviewer.core.render.edge_aa import coverage_passes
from celviewer.core.render.gl import uniform
from celviewer.core.render.lines import silhouette_draws_boundary, width_scale
from celviewer.core.render.materials import (
    MaterialResources,
    masked_vao,
    outline_runs,
    plain,
)
from celviewer.core.shading.outline import OutlineMethod as CandidateMethod
from celviewer.core.shading.outline import all_in_front, faces_near_the_eye, outline_candidates
from celviewer.options import Settings

#: Depth pull of the outline toward the camera, in NDC units.
OUTLINE_DEPTH_BIAS = 2e-5
_ORIGIN = np.zeros(3)


def set_uniform(program: moderngl.Program, name: str, value: object) -> None:
    """Set a uniform if the driver kept it (unused uniforms are optimised away)."""
    if name in program:
        uniform(program, name).value = value


def outline_faces(ctx: moderngl.Context, buffers: Any, method: CandidateMethod,
                  view_projection: np.ndarray) -> int:
    """Upload the adjacency rows of the faces that can draw ``method``'s outline from this
    view (core/shading/outline.py) into ``buffers`` (the renderer's mesh buffers) and return
    how many."""
    key = (method, view_projection.tobytes())
    if key == buffers.outline_key:
        count: int = buffers.outline_count
        return count
    mesh = buffers.mesh
    near = None
    if not all_in_front(mesh.positions, view_projection, _ORIGIN, buffers.radius):
        near = faces_near_the_eye(mesh.positions, mesh.faces, view_projection)
    buffers.outline_faces = outline_candidates(mesh.face_planes, mesh.neighbours,
                                               view_projection, method, near)
    rows = mesh.adjacency.take(buffers.outline_faces, axis=0)
    data = np.ascontiguousarray(rows, dtype="u4").tobytes()
    index = buffers.outline_index
    if index is None or index.size < len(data):
        size = max(len(data), 2 * (index.size if index is not None else 0), 4096)
        buffers.release_outline_index()
        index = buffers.outline_index = ctx.buffer(reserve=size, dynamic=True)
    if data:
        index.write(data)
    buffers.outline_count = len(rows)
    buffers.outline_key = key
    return len(rows)


def draw_outline(ctx: moderngl.Context, target: moderngl.Framebuffer, buffers: Any,
                 programs: dict[str, moderngl.Program], material_gl: MaterialResources,
                 settings: Settings, view_projection: np.ndarray, width: int,
                 height: int, antialias: bool = False) -> None:
    """Draw the outline of ``buffers``' mesh over its fill, with ``programs[method]``;
    ``antialias``: the quads' coverage computed per pixel (core/render/edge_aa.py)."""
    outline = settings.outline
    scale = width_scale(settings, height)

    def prepare(program: moderngl.Program, aa_pass: int = 0) -> moderngl.Program:
        uniform(program, "u_view_projection").write(gl_bytes(view_projection))
        set_uniform(program, "u_outline_color", tuple(outline.color))
        set_uniform(program, "u_viewport", (float(width), float(height)))
        set_uniform(program, "u_width", float(outline.width) * scale)
        set_uniform(program, "u_skip_open_edges", not silhouette_draws_boundary(settings))
        set_uniform(program, "u_depth_bias", OUTLINE_DEPTH_BIAS)
        set_uniform(program, "u_screen_units", outline.hull_units == "screen")
        set_uniform(program, "u_world_width", float(outline.hull_world_width))
        set_uniform(program, "u_aa_pass", aa_pass)
        return program

    program = prepare(programs[outline.method])
    # one draw for the whole mesh, or one per material where materials differ
    runs = None if plain(buffers.passes, settings) else outline_runs(buffers.passes, settings)

    def draw(vao: moderngl.VertexArray, per_face: int, faces: np.ndarray | None = None,
             total: int | None = None, kind: str = "", aa_pass: int = 0) -> None:
        mode = moderngl.TRIANGLES if per_face == 3 else moderngl.TRIANGLES_ADJACENCY
        if runs is None:
            vao.render(mode, vertices=-1 if total is None else per_face * total)
            return
        for first, count, color, line_width, masked in runs:
            if faces is not None:  # a range of the candidate faces
                first, last = np.searchsorted(faces, (first, first + count))
                first, count = int(first), int(last - first)
            if not count:
                continue
            used = program
            used_vao: moderngl.VertexArray | ChunkedVertexArray = vao
            if masked is not None:  # a MASK material: lines stop at its holes
                used = prepare(material_gl.masked_program(outline.method), aa_pass)
                used_vao = masked_vao(ctx, used, buffers, kind or outline.method, masked)
            set_uniform(used, "u_outline_color", color)
            set_uniform(used, "u_width", line_width * scale)
            used_vao.render(mode, vertices=per_face * count, first=per_face * first)

    if outline.method == "hull":
        ctx.enable(moderngl.CULL_FACE)
        ctx.cull_face = "front"
        ctx.depth_func = "<"
        draw(buffers.vao_hull, 3)
        ctx.cull_face = "back"
        return
    # The quads are built in screen space with either winding: never cull them.
    ctx.disable(moderngl.CULL_FACE)
    ctx.depth_func = "<="
    target.depth_mask = False
    count = outline_faces(ctx, buffers, outline.method, view_projection)
    vao = None
    if count:
        vao = buffers.outline_vaos.get(outline.method)
        if vao is None:
            position = buffers.attributes["in_position"][0]
            vao = ctx.vertex_array(program, [(position, "3f", "in_position")],
                                   index_buffer=buffers.outline_index, index_element_size=4)
            buffers.outline_vaos[outline.method] = vao
    for aa_pass in coverage_passes(ctx, target, antialias and count != 0):
        program = prepare(programs[outline.method], aa_pass)
        if vao is not None:
            draw(vao, 6, buffers.outline_faces, count, kind="candidates", aa_pass=aa_pass)
    target.depth_mask = True
