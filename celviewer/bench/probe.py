"""Where the target frame's time goes, piece by piece, and what one more change would buy.

The renderer is not edited by the benchmark. This module times, against the
plain draw in the same interleaved rounds:

* the shipped target frame (cel per-pixel + one light) without an outline, with
  the article's back-face outline and with the silhouette outline, so each
  outline's cost is the difference;
* ``backface GS, no output``: the back-face geometry shader returning at once,
  drawn alone: what invoking a geometry shader on every triangle costs before
  it emits anything (llvmpipe runs vertex and geometry shading and primitive
  setup on one thread);
* ``fill, ramp as a uniform array``: the fill with the ramp in a ``uniform
  vec3[256]`` instead of a ``texelFetch`` from a 1D texture, the one remaining
  change measured for the fill (same picture: the share of differing pixels is
  reported).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import moderngl
import numpy as np

from celviewer.bench.baseline import PlainDraw
from celviewer.bench.timing import Rounds
from celviewer.core.io import RenderMesh
from celviewer.core.render.camera import camera_matrices, gl_bytes
from celviewer.core.render.glsl import shader_source
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.programs import MeshVariant, light_uniforms, mesh_shader_sources
from celviewer.core.render.renderer import Renderer
from celviewer.core.render.targets import park_framebuffer
from celviewer.core.render.uniforms import set_uniforms
from celviewer.core.shading.lights import pack_lights
from celviewer.options import OutlineMethod, Settings

#: The shipped ramp lookup and what the uniform-array probe puts in its place.
_RAMP_TEXTURE = ("uniform sampler2D u_ramp;", "return texelFetch(u_ramp, ivec2(index, 0), 0).rgb;")
_RAMP_ARRAY = ("uniform vec3 u_ramp_colors[256];", "return u_ramp_colors[index];")


def ramp_array_sources() -> tuple[str, str]:
    """The renderer's default mesh program (cel, one directional light) with its ramp read
    from a uniform array instead of the 1D texture; nothing else differs."""
    vertex, fragment = mesh_shader_sources(MeshVariant())
    for shipped, probe in zip(_RAMP_TEXTURE, _RAMP_ARRAY, strict=True):
        if shipped not in fragment:
            raise RuntimeError(f"probe: mesh.frag no longer has {shipped!r}")
        fragment = fragment.replace(shipped, probe, 1)
    return vertex, fragment


class ProbeFrame:
    """The pieces that are not the shipped renderer, drawn on the same mesh and settings."""

    def __init__(self, ctx: moderngl.Context, mesh: RenderMesh) -> None:
        self.ctx = ctx
        vertex, fragment = ramp_array_sources()
        self.special = ctx.program(vertex_shader=vertex, fragment_shader=fragment)
        empty = shader_source("outline_backface.geom").replace(
            "if (behind_camera(c0, c1, c2)) {", "if (true) {", 1)
        self.empty = ctx.program(vertex_shader=shader_source("outline.vert"),
                                 geometry_shader=empty,
                                 fragment_shader=shader_source("outline.frag"))
        position = ctx.buffer(np.ascontiguousarray(mesh.positions, dtype="f4"))
        normal = ctx.buffer(np.ascontiguousarray(mesh.normals, dtype="f4"))
        faces = ctx.buffer(np.ascontiguousarray(mesh.faces, dtype="u4"))
        adjacency = ctx.buffer(np.ascontiguousarray(mesh.adjacency, dtype="u4"))
        self._buffers = [position, normal, faces, adjacency]
        content = [(position, "3f", "in_position"), (normal, "3f", "in_normal")]
        self.vao_special = ctx.vertex_array(self.special, content,
                                            index_buffer=faces, index_element_size=4)
        self.vao_empty = ctx.vertex_array(self.empty, [(position, "3f", "in_position")],
                                          index_buffer=adjacency, index_element_size=4)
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
               piece: str) -> None:
        """``piece``: "ramp array" (the fill) or "empty outline" (the geometry shader alone)."""
        ctx = self.ctx
        samples = min(int(settings.view.msaa or 0), int(ctx.max_samples))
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
        if piece == "ramp array":
            self._draw_ramp_array(settings, view_projection)
        else:
            set_uniforms(self.empty, {"u_view_projection": view_projection,
                                      "u_viewport": (float(size[0]), float(size[1]))})
            self.vao_empty.render(moderngl.TRIANGLES_ADJACENCY)
        ctx.disable(moderngl.DEPTH_TEST)
        if samples:
            ctx.copy_framebuffer(target, draw)
            target.use()

    def _draw_ramp_array(self, settings: Settings, view_projection: bytes) -> None:
        program = self.special
        set_uniforms(program, light_uniforms(pack_lights(settings.lights[:1]), colours=False))
        texels = np.zeros((256, 3), dtype="f4")
        ramp = np.asarray(settings.ramp.texels, dtype="f4").reshape(-1, 3)
        texels[: len(ramp)] = ramp
        set_uniforms(program, {"u_view_projection": view_projection,
                               "u_base_color": tuple(settings.shading.base_color),
                               "u_ramp_colors": texels.tobytes(), "u_ramp_size": len(ramp)})
        self.vao_special.render(moderngl.TRIANGLES)

    def release(self) -> None:
        self._release_msaa()
        for vao in (self.vao_special, self.vao_empty):
            vao.release()
        for buffer in self._buffers:
            buffer.release()
        self.special.release()
        self.empty.release()


@dataclass
class ProbeResult:
    """Median seconds per piece, the plain draw's, and image differences."""

    size: tuple[int, int]
    msaa: int
    seconds: dict[str, float]
    baseline: float
    frames: int
    #: share of pixels that differ between the shipped fill and the ramp-array fill
    differing_pixels: float


#: Piece name -> what draws it: settings for the shipped renderer, or a ProbeFrame piece.
PIECES: dict[str, str] = {
    "shipped: cel fill": "fill",
    "shipped: cel + backface": "backface",
    "shipped: cel + silhouette": "silhouette",
    "backface GS, no output (alone)": "empty outline",
    "fill, ramp as a uniform array": "ramp array",
}


def explain_target(ctx: moderngl.Context, mesh: RenderMesh, size: tuple[int, int],
                   msaa: int, frames: int) -> ProbeResult:
    """Time the target frame's pieces against the plain draw."""
    renderer = Renderer(ctx)
    renderer.set_mesh(mesh)
    probe = ProbeFrame(ctx, mesh)
    plain = PlainDraw(ctx, mesh)
    target = OffscreenTarget(ctx, size)
    framebuffer = target.framebuffer
    outlines: dict[str, OutlineMethod | None] = {"fill": None, "backface": "backface",
                                                 "silhouette": "silhouette"}
    shipped = {name: Settings() for name in outlines}
    for name, settings in shipped.items():
        settings.view.msaa = msaa
        settings.outline.enabled = outlines[name] is not None
        settings.outline.method = outlines[name] or "backface"
    fill = shipped["fill"]
    try:
        rounds = Rounds(ctx)
        rounds.add("baseline", lambda: plain.render(framebuffer, fill, size), frames)
        for name, piece in PIECES.items():
            if piece in shipped:
                rounds.add(name, partial(renderer.render, framebuffer, shipped[piece], size),
                           frames)
            else:
                rounds.add(name, partial(probe.render, framebuffer, fill, size, piece), frames)
        series = rounds.run()
        renderer.render(framebuffer, fill, size)
        shipped_image = target.read()
        probe.render(framebuffer, fill, size, "ramp array")
        probe_image = target.read()
        differing = float(np.any(shipped_image != probe_image, axis=2).mean())
    finally:
        target.release()
        plain.release()
        probe.release()
        renderer.release()
    seconds = {name: s.median for name, s in series.items() if name != "baseline"}
    return ProbeResult(size, msaa, seconds, series["baseline"].median, frames, differing)
