"""Why the target configuration costs what it costs, and what the proposed fixes would buy.

The renderer is not edited by the benchmark. Instead this module rebuilds the
target frame (cel per-pixel + one light + the article's back-face outline) from
shader text, in pieces and in the proposed cheaper form, and times each piece
against the plain draw in the same interleaved rounds:

* ``lean fill``: the cel program cut down to per-pixel lighting without
  vertex colours or texture: it fetches 2 attributes and interpolates 6
  floats instead of 5 attributes and 13 floats; the fragment shader is the
  shipped one's cel path (same light loop, same ramp lookup).
  llvmpipe runs vertex shading and primitive setup on one thread (the "draw"
  module) while it rasterises on all of them, so at a million triangles the
  vertex stage decides the frame.
* ``specialised fill``: what compiling one program per light set would give:
  the light count is a compile-time constant (the loop unrolls, the
  directional/positional test disappears), a set of directional lights needs
  no position varying at all, and the ramp is a uniform array instead of a
  ``texelFetch``. At small meshes, where the fragment shader decides the
  frame, the generic 64-light loop is the largest single cost.
* ``backface GS, no output``: the article's outline geometry shader returning
  at once: what invoking it on every triangle costs.
* ``backface via adjacency``: the back-face outline drawn only by the back
  faces that have a front-facing (or missing) neighbour: the only ones whose
  wireframe the depth test can leave visible beside the fill, so the picture
  is the article's (the golden images pass), but it emits a few thousand
  quads instead of three per back face (about 2 million on a 1.3M-triangle
  sphere).
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from celviewer.bench.baseline import VERTEX as PLAIN_VERTEX
from celviewer.bench.baseline import PlainDraw
from celviewer.bench.timing import Rounds
from celviewer.core.camera import camera_matrices, gl_bytes
from celviewer.core.lights import pack_lights
from celviewer.core.mesh import RenderMesh
from celviewer.core.offscreen import OffscreenTarget
from celviewer.core.renderer import (
    OUTLINE_DEPTH_BIAS,
    Renderer,
    expand_includes,
    park_framebuffer,
    shader_source,
)
from celviewer.settings import MAX_LIGHTS, Settings

LEAN_VERTEX = """
#version 330 core
uniform mat4 u_view_projection;
in vec3 in_position;
in vec3 in_normal;
out vec3 v_position;
out vec3 v_normal;
void main() {
    v_position = in_position;
    v_normal = in_normal;
    gl_Position = u_view_projection * vec4(in_position, 1.0);
}
"""

LEAN_FRAGMENT = """
#version 330 core
#include "lighting.glsl"
uniform vec4 u_base_color;
uniform sampler2D u_ramp;
uniform int u_ramp_size;
in vec3 v_position;
in vec3 v_normal;
out vec4 f_color;
void main() {
    vec3 normal = normalize(gl_FrontFacing ? v_normal : -v_normal);
    float shade = combined_shade(v_position, normal);
    vec3 tone = texelFetch(u_ramp, ivec2(ramp_index(shade, u_ramp_size), 0), 0).rgb;
    f_color = vec4(u_base_color.rgb * tone, 1.0);
}
"""

#: One directional light, known when the program is compiled; the ramp as a uniform array.
SPECIALISED_VERTEX = PLAIN_VERTEX

SPECIALISED_FRAGMENT = """
#version 330 core
#define DIRECTIONAL_LIGHTS 1
uniform vec4 u_light_vector[DIRECTIONAL_LIGHTS];
uniform vec3 u_ramp_colors[256];
uniform int u_ramp_size;
uniform vec4 u_base_color;
in vec3 v_normal;
out vec4 f_color;
void main() {
    vec3 normal = normalize(gl_FrontFacing ? v_normal : -v_normal);
    float shade = 0.0;
    for (int i = 0; i < DIRECTIONAL_LIGHTS; ++i) {
        shade = max(shade, dot(normal, u_light_vector[i].xyz));
    }
    shade = clamp(shade, 0.0, 1.0);
    int index = clamp(int(floor(shade * float(u_ramp_size))), 0, u_ramp_size - 1);
    f_color = vec4(u_base_color.rgb * u_ramp_colors[index], 1.0);
}
"""

#: The proposed ``outline_backface.geom`` (adjacency in; only back faces beside a front one).
BACKFACE_ADJACENCY_GEOMETRY = """
#version 330 core

// The article's outline (2.4.2): the wireframe of the back-facing triangles,
// depth-tested against the filled mesh, so only edges where a back face meets
// a front face (silhouettes and folds) survive.
//
// Only the back faces beside such an edge draw (from triangle adjacency): a back
// face whose three neighbours face away too lies behind the fill, apart from a
// sliver within the line width of the silhouette that its neighbours' quads
// cover already. Emitting three quads for every back face made the outline cost
// five to ten plain draws at a million triangles on llvmpipe.

#include "outline_edge.glsl"

layout(triangles_adjacency) in;
layout(triangle_strip, max_vertices = 12) out;

// Edge a-b of a back face can show beside the fill when the neighbour across it
// (vertex n) faces the camera, or when there is none (stored as the own opposite vertex).
bool visible_edge(vec2 a, vec2 n, vec2 b, vec4 clip_n, vec4 clip_own_opposite) {
    if (clip_n == clip_own_opposite) {
        return true;
    }
    return clip_n.w <= 0.0 || signed_area(a, n, b) > 0.0;
}

void main() {
    vec4 c0 = gl_in[0].gl_Position;
    vec4 n01 = gl_in[1].gl_Position;
    vec4 c1 = gl_in[2].gl_Position;
    vec4 n12 = gl_in[3].gl_Position;
    vec4 c2 = gl_in[4].gl_Position;
    vec4 n20 = gl_in[5].gl_Position;
    if (behind_camera(c0, c1, c2)) {
        return;
    }
    vec2 s0 = to_screen(c0);
    vec2 s1 = to_screen(c1);
    vec2 s2 = to_screen(c2);
    if (signed_area(s0, s1, s2) > 0.0) {
        return;
    }
    // A back face beside the silhouette draws its whole wireframe, as the article's does;
    // the other back faces (all neighbours back-facing) draw nothing.
    bool e01 = visible_edge(s0, to_screen(n01), s1, n01, c2);
    bool e12 = visible_edge(s1, to_screen(n12), s2, n12, c0);
    bool e20 = visible_edge(s2, to_screen(n20), s0, n20, c1);
    if (!(e01 || e12 || e20)) {
        return;
    }
    emit_edge(c0, c1, s2);
    emit_edge(c1, c2, s0);
    emit_edge(c2, c0, s1);
}
"""


class ProposedFrame:
    """The target frame built the proposed way (or with the current outline, for parts).

    ``fill``: "lean", "specialised" or None. ``outline``: "adjacency" (proposed), "current"
    (the shipped back-face program), "empty" (the shipped one returning at once) or None.
    """

    def __init__(self, ctx: moderngl.Context, mesh: RenderMesh, renderer: Renderer) -> None:
        self.ctx = ctx
        self.renderer = renderer  # for its ramp texture and shipped outline programs
        self.fill = ctx.program(vertex_shader=LEAN_VERTEX,
                                fragment_shader=expand_includes(LEAN_FRAGMENT))
        self.special = ctx.program(vertex_shader=SPECIALISED_VERTEX,
                                   fragment_shader=SPECIALISED_FRAGMENT)
        outline_vertex = shader_source("outline.vert")
        outline_fragment = shader_source("outline.frag")
        empty = shader_source("outline_backface.geom").replace(
            "if (behind_camera(c0, c1, c2)) {", "if (true) {", 1)
        self.outlines = {
            "adjacency": ctx.program(vertex_shader=outline_vertex,
                                     geometry_shader=expand_includes(BACKFACE_ADJACENCY_GEOMETRY),
                                     fragment_shader=outline_fragment),
            "empty": ctx.program(vertex_shader=outline_vertex, geometry_shader=empty,
                                 fragment_shader=outline_fragment),
            "current": renderer.programs["backface"],
        }
        position = ctx.buffer(np.ascontiguousarray(mesh.positions, dtype="f4"))
        normal = ctx.buffer(np.ascontiguousarray(mesh.normals, dtype="f4"))
        faces = ctx.buffer(np.ascontiguousarray(mesh.faces, dtype="u4"))
        adjacency = ctx.buffer(np.ascontiguousarray(mesh.adjacency, dtype="u4"))
        self._buffers = [position, normal, faces, adjacency]
        self.vao_fill = ctx.vertex_array(self.fill, [(position, "3f", "in_position"),
                                                     (normal, "3f", "in_normal")],
                                         index_buffer=faces, index_element_size=4)
        self.vao_special = ctx.vertex_array(self.special, [(position, "3f", "in_position"),
                                                           (normal, "3f", "in_normal")],
                                            index_buffer=faces, index_element_size=4)
        self.vao_outline = {
            name: ctx.vertex_array(program, [(position, "3f", "in_position")],
                                   index_buffer=adjacency if name == "adjacency" else faces,
                                   index_element_size=4)
            for name, program in self.outlines.items()}
        self._msaa: moderngl.Framebuffer | None = None
        self._attachments: list[moderngl.Renderbuffer] = []

    def _target(self, size: tuple[int, int], samples: int,
                target: moderngl.Framebuffer) -> moderngl.Framebuffer:
        if not samples:
            return target
        if self._msaa is None or self._msaa.size != size:
            self._release_msaa()
            color = self.ctx.renderbuffer(size, 4, samples=samples)
            depth = self.ctx.depth_renderbuffer(size, samples=samples)
            self._attachments = [color, depth]
            self._msaa = self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        return self._msaa

    def _release_msaa(self) -> None:
        if self._msaa is None:
            return
        park_framebuffer(self.ctx)
        self._msaa.release()
        for attachment in self._attachments:
            attachment.release()
        self._msaa = None

    def render(self, target: moderngl.Framebuffer, settings: Settings, size: tuple[int, int],
               fill: str | None, outline: str | None) -> None:
        ctx = self.ctx
        samples = min(int(settings.view.msaa), int(ctx.max_samples))
        samples = samples if samples >= 2 else 0
        draw = self._target(size, samples, target)
        draw.use()
        draw.viewport = (0, 0, *size)
        draw.clear(*settings.view.background, depth=1.0)
        view_projection = gl_bytes(camera_matrices(settings.camera, size[0] / size[1])
                                   .view_projection)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.CULL_FACE)
        ctx.depth_func = "<"
        if fill == "lean":
            self._draw_fill(settings, view_projection)
        elif fill == "specialised":
            self._draw_specialised(settings, view_projection)
        if outline is not None:
            program = self.outlines[outline]
            program["u_view_projection"].write(view_projection)
            for name, value in (("u_outline_color", tuple(settings.outline.color)),
                                ("u_viewport", (float(size[0]), float(size[1]))),
                                ("u_width", float(settings.outline.width)),
                                ("u_depth_bias", OUTLINE_DEPTH_BIAS)):
                if name in program:
                    program[name].value = value
            ctx.depth_func = "<="
            draw.depth_mask = False
            mode = moderngl.TRIANGLES_ADJACENCY if outline == "adjacency" else moderngl.TRIANGLES
            self.vao_outline[outline].render(mode)
            draw.depth_mask = True
        ctx.depth_func = "<"
        ctx.disable(moderngl.DEPTH_TEST)
        if samples:
            ctx.copy_framebuffer(target, draw)
            target.use()

    def _draw_fill(self, settings: Settings, view_projection: bytes) -> None:
        program = self.fill
        packed = pack_lights(settings.lights)
        vectors = np.zeros((MAX_LIGHTS, 4), dtype="f4")
        params = np.zeros((MAX_LIGHTS, 4), dtype="f4")
        vectors[: packed.count] = packed.vectors
        params[: packed.count] = packed.params
        program["u_light_vector"].write(vectors.tobytes())
        program["u_light_params"].write(params.tobytes())
        program["u_light_count"].value = packed.count
        if "u_combine_sum" in program:
            program["u_combine_sum"].value = settings.shading.combine == "sum"
        program["u_view_projection"].write(view_projection)
        program["u_base_color"].value = tuple(settings.shading.base_color)
        self.renderer.set_ramp_texels(np.asarray(settings.ramp.texels, dtype="f4"))
        ramp = self.renderer._ramp_texture
        assert ramp is not None
        program["u_ramp_size"].value = int(ramp.width)
        program["u_ramp"].value = 0
        ramp.use(0)
        self.vao_fill.render(moderngl.TRIANGLES)

    def _draw_specialised(self, settings: Settings, view_projection: bytes) -> None:
        program = self.special
        packed = pack_lights(settings.lights[:1])
        program["u_light_vector"].write(np.ascontiguousarray(packed.vectors[:1]).tobytes())
        program["u_view_projection"].write(view_projection)
        program["u_base_color"].value = tuple(settings.shading.base_color)
        texels = np.zeros((256, 3), dtype="f4")
        ramp = np.asarray(settings.ramp.texels, dtype="f4").reshape(-1, 3)
        texels[: len(ramp)] = ramp
        program["u_ramp_colors"].write(texels.tobytes())
        program["u_ramp_size"].value = len(ramp)
        self.vao_special.render(moderngl.TRIANGLES)

    def release(self) -> None:
        self._release_msaa()
        for vao in (self.vao_fill, self.vao_special, *self.vao_outline.values()):
            vao.release()
        for buffer in self._buffers:
            buffer.release()
        self.fill.release()
        self.special.release()
        for name in ("adjacency", "empty"):
            self.outlines[name].release()


@dataclass
class ProbeResult:
    """Median seconds per piece, the plain draw's, and image differences."""

    size: tuple[int, int]
    msaa: int
    seconds: dict[str, float]
    baseline: float
    frames: int
    #: share of pixels that differ between the shipped and the proposed target frame
    differing_pixels: float


#: Name -> (fill, outline) of ProposedFrame; None entries are the shipped renderer.
PIECES: dict[str, tuple[str | None, str | None] | None] = {
    "shipped: cel fill": None,
    "shipped: cel + backface": None,
    "shipped: cel + silhouette": None,
    "lean fill": ("lean", None),
    "specialised fill": ("specialised", None),
    "shipped backface GS, no output": (None, "empty"),
    "proposed: specialised fill + backface via adjacency": ("specialised", "adjacency"),
}


def explain_target(ctx: moderngl.Context, mesh: RenderMesh, size: tuple[int, int],
                   msaa: int, frames: int) -> ProbeResult:
    """Time the target frame's pieces and the proposed frame against the plain draw."""
    renderer = Renderer(ctx)
    renderer.set_mesh(mesh)
    proposed = ProposedFrame(ctx, mesh, renderer)
    plain = PlainDraw(ctx, mesh)
    target = OffscreenTarget(ctx, size)
    framebuffer = target.framebuffer
    fill_only, full, silhouette = Settings(), Settings(), Settings()
    for settings in (fill_only, full, silhouette):
        settings.view.msaa = msaa
        settings.outline.enabled = True
        settings.outline.method = "backface"  # the article's outline, whatever the default is
    fill_only.outline.enabled = False
    silhouette.outline.method = "silhouette"
    try:
        rounds = Rounds(ctx)
        rounds.add("baseline", lambda: plain.render(framebuffer, full, size), frames)
        rounds.add("shipped: cel fill", lambda: renderer.render(framebuffer, fill_only, size),
                   frames)
        rounds.add("shipped: cel + backface", lambda: renderer.render(framebuffer, full, size),
                   max(5, frames // 4))
        rounds.add("shipped: cel + silhouette",
                   lambda: renderer.render(framebuffer, silhouette, size), frames)
        for name, piece in PIECES.items():
            if piece is None:
                continue
            fill, outline = piece

            def draw(fill: str | None = fill, outline: str | None = outline) -> None:
                proposed.render(framebuffer, full, size, fill, outline)

            wanted = max(5, frames // 4) if outline == "current" else frames
            rounds.add(name, draw, wanted)
        series = rounds.run()
        renderer.render(framebuffer, full, size)
        shipped_image = target.read()
        proposed.render(framebuffer, full, size, "specialised", "adjacency")
        proposed_image = target.read()
        differing = float(np.any(shipped_image != proposed_image, axis=2).mean())
    finally:
        target.release()
        plain.release()
        proposed.release()
        renderer.release()
    seconds = {name: s.median for name, s in series.items() if name != "baseline"}
    return ProbeResult(size, msaa, seconds, series["baseline"].median, frames, differing)
