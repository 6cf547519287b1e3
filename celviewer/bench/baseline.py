"""The yardstick: a plain one-pass lit draw, the least any viewer has to do.

A minimal moderngl program (position + normal buffers, one Lambert light, one
indexed draw call) into the same framebuffer, at the same size and MSAA as the
renderer. Every renderer variant is reported as a ratio to this, measured in
the same run, so the machine's noise mostly cancels.
"""

from __future__ import annotations

from typing import Any

import moderngl
import numpy as np

from celviewer.core.render.camera import camera_matrices, gl_bytes
from celviewer.core.render.targets import park_framebuffer
from celviewer.core.render.uniforms import set_uniforms
from celviewer.options import Settings

VERTEX = """
#version 330 core
uniform mat4 u_view_projection;
in vec3 in_position;
in vec3 in_normal;
out vec3 v_normal;
void main() {
    v_normal = in_normal;
    gl_Position = u_view_projection * vec4(in_position, 1.0);
}
"""

FRAGMENT = """
#version 330 core
uniform vec3 u_light;
uniform vec3 u_color;
in vec3 v_normal;
out vec4 f_color;
void main() {
    f_color = vec4(u_color * max(dot(normalize(v_normal), u_light), 0.0), 1.0);
}
"""


class PlainDraw:
    """One Lambert-lit draw of a mesh's positions, normals and faces."""

    def __init__(self, ctx: moderngl.Context, mesh: Any) -> None:
        self.ctx = ctx
        self.program = ctx.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT)
        self._buffers = [ctx.buffer(np.ascontiguousarray(mesh.positions, dtype="f4")),
                         ctx.buffer(np.ascontiguousarray(mesh.normals, dtype="f4")),
                         ctx.buffer(np.ascontiguousarray(mesh.faces, dtype="u4"))]
        position, normal, faces = self._buffers
        self.vao = ctx.vertex_array(self.program, [(position, "3f", "in_position"),
                                                   (normal, "3f", "in_normal")],
                                    index_buffer=faces, index_element_size=4)
        light = np.array([0.45, 0.55, 0.7])
        set_uniforms(self.program, {"u_light": tuple(light / np.linalg.norm(light)),
                                    "u_color": (0.95, 0.66, 0.42)})
        self._msaa: tuple[tuple[int, int], int, moderngl.Framebuffer, list[Any]] | None = None

    def _msaa_target(self, size: tuple[int, int], samples: int) -> moderngl.Framebuffer:
        if self._msaa is not None and self._msaa[:2] == (size, samples):
            return self._msaa[2]
        self._release_msaa()
        color = self.ctx.renderbuffer(size, 4, samples=samples)
        depth = self.ctx.depth_renderbuffer(size, samples=samples)
        framebuffer = self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        self._msaa = (size, samples, framebuffer, [color, depth])
        return framebuffer

    def _release_msaa(self) -> None:
        if self._msaa is None:
            return
        park_framebuffer(self.ctx)
        self._msaa[2].release()
        for attachment in self._msaa[3]:
            attachment.release()
        self._msaa = None

    def render(self, target: moderngl.Framebuffer, settings: Settings,
               size: tuple[int, int]) -> None:
        """Clear, draw once, resolve if multisampled: what the renderer does minus its extras."""
        ctx = self.ctx
        samples = min(int(settings.view.msaa or 0), int(ctx.max_samples))
        samples = samples if samples >= 2 else 0
        draw = self._msaa_target(size, samples) if samples else target
        draw.use()
        draw.viewport = (0, 0, *size)
        draw.clear(0.7, 0.7, 0.7, 1.0, depth=1.0)
        matrices = camera_matrices(settings.camera, size[0] / size[1])
        set_uniforms(self.program, {"u_view_projection": gl_bytes(matrices.view_projection)})
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        self.vao.render(moderngl.TRIANGLES)
        ctx.disable(moderngl.DEPTH_TEST)
        if samples:
            ctx.copy_framebuffer(target, draw)
            target.use()

    def release(self) -> None:
        self._release_msaa()
        self.vao.release()
        for buffer in self._buffers:
            buffer.release()
        self.program.release()
