"""A ModernGL renderer for Dear ImGui >= 1.92 (imgui-bundle >= 1.92).

Dear ImGui 1.92 made font atlases dynamic: the renderer now owns every texture
ImGui asks for (``ImGuiBackendFlags_RendererHasTextures``) and creates, updates
and destroys them from ``imgui.get_platform_io().textures`` each frame.
moderngl-window 3.1.1's ``integrations.imgui_bundle.ModernglWindowRenderer``
still uses the removed ``get_tex_data_as_rgba32`` and fails on 1.92
(moderngl-window issue #222, fix proposed in PR #224). This module replaces
it; once a moderngl-window release with PR #224 is out it can be dropped.
"""

from __future__ import annotations

import ctypes

import moderngl
import numpy as np
from imgui_bundle import imgui

from celviewer.core.render.uniforms import set_uniforms

VERTEX_SHADER = """
#version 330
uniform mat4 u_projection;
in vec2 in_position;
in vec2 in_uv;
in vec4 in_color;
out vec2 v_uv;
out vec4 v_color;
void main() {
    v_uv = in_uv;
    v_color = in_color;
    gl_Position = u_projection * vec4(in_position, 0.0, 1.0);
}
"""

FRAGMENT_SHADER = """
#version 330
uniform sampler2D u_texture;
in vec2 v_uv;
in vec4 v_color;
out vec4 out_color;
void main() {
    out_color = v_color * texture(u_texture, v_uv);
}
"""


class ImGuiRenderer:
    """Draws ``imgui.get_draw_data()`` into a moderngl framebuffer.

    Texture ids handed to ImGui are GL texture names.
    """

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._textures: dict[int, moderngl.Texture] = {}
        #: Textures the panels show with ``imgui.image`` (by GL name); their owners free them.
        self.images: dict[int, moderngl.Texture] = {}
        self._program = ctx.program(vertex_shader=VERTEX_SHADER, fragment_shader=FRAGMENT_SHADER)
        set_uniforms(self._program, {"u_texture": 0})
        self._vertices = ctx.buffer(reserve=imgui.VERTEX_SIZE * 4096, dynamic=True)
        self._indices = ctx.buffer(reserve=4 * 8192, dynamic=True)
        self._vao = ctx.vertex_array(
            self._program,
            [(self._vertices, "2f 2f 4f1", "in_position", "in_uv", "in_color")],
            index_buffer=self._indices,
            index_element_size=4,
        )
        io = imgui.get_io()
        io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
        max_size = int(ctx.info["GL_MAX_TEXTURE_SIZE"])
        platform_io = imgui.get_platform_io()
        platform_io.renderer_texture_max_width = max_size
        platform_io.renderer_texture_max_height = max_size

    # --- textures ------------------------------------------------------------------------------

    def _update_textures(self) -> None:
        for texture_data in imgui.get_platform_io().textures:
            status = texture_data.status
            if status == imgui.ImTextureStatus.want_create:
                self._create_texture(texture_data)
            elif status == imgui.ImTextureStatus.want_updates:
                self._write_updates(texture_data)
            elif status == imgui.ImTextureStatus.want_destroy and texture_data.unused_frames > 0:
                self._destroy_texture(texture_data)

    def _create_texture(self, data: imgui.ImTextureData) -> None:
        components = data.bytes_per_pixel
        texture = self.ctx.texture((data.width, data.height), components,
                                   data.get_pixels_array().tobytes())
        if components == 1:  # alpha8 atlas: white glyphs with coverage in alpha
            texture.swizzle = "111R"
        # ImGui's anti-aliased lines sample the atlas bilinearly.
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        texture.repeat_x = texture.repeat_y = False
        self._textures[texture.glo] = texture
        data.set_tex_id(texture.glo)
        data.set_status(imgui.ImTextureStatus.ok)

    def _write_updates(self, data: imgui.ImTextureData) -> None:
        texture = self._textures[int(data.tex_id)]
        pixels = data.get_pixels_array().reshape(data.height, data.width, data.bytes_per_pixel)
        for rect in data.updates:
            block = np.ascontiguousarray(pixels[rect.y:rect.y + rect.h, rect.x:rect.x + rect.w])
            texture.write(block.tobytes(), viewport=(rect.x, rect.y, rect.w, rect.h))
        data.set_status(imgui.ImTextureStatus.ok)

    def _destroy_texture(self, data: imgui.ImTextureData) -> None:
        texture = self._textures.pop(int(data.tex_id), None)
        if texture is not None:
            texture.release()
        data.set_tex_id(0)
        data.set_status(imgui.ImTextureStatus.destroyed)

    # --- drawing -------------------------------------------------------------------------------

    def render(self, draw_data: imgui.ImDrawData, target: moderngl.Framebuffer) -> None:
        """Draw one frame of ImGui output over whatever ``target`` holds."""
        self._update_textures()
        scale_x, scale_y = draw_data.framebuffer_scale.x, draw_data.framebuffer_scale.y
        origin_x, origin_y = draw_data.display_pos.x, draw_data.display_pos.y
        width, height = draw_data.display_size.x, draw_data.display_size.y
        fb_width, fb_height = int(width * scale_x), int(height * scale_y)
        if fb_width <= 0 or fb_height <= 0:
            return
        ctx = self.ctx
        target.use()
        target.viewport = (0, 0, fb_width, fb_height)
        left, right, top, bottom = origin_x, origin_x + width, origin_y, origin_y + height
        set_uniforms(self._program, {"u_projection": np.array([
            [2.0 / (right - left), 0.0, 0.0, 0.0],
            [0.0, 2.0 / (top - bottom), 0.0, 0.0],
            [0.0, 0.0, -1.0, 0.0],
            [(right + left) / (left - right), (top + bottom) / (bottom - top), 0.0, 1.0],
        ], dtype="f4").tobytes()})
        ctx.enable_only(moderngl.BLEND)
        ctx.blend_equation = (moderngl.FUNC_ADD, moderngl.FUNC_ADD)
        # Separate alpha factors keep the framebuffer's alpha meaningful for screenshots
        # (moderngl's stubs type blend_func as a pair; it takes the four factors too).
        ctx.blend_func = (moderngl.SRC_ALPHA,  # type: ignore[assignment]
                          moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE,
                          moderngl.ONE_MINUS_SRC_ALPHA)
        first_index = self._upload(draw_data)
        for draw_list, first in zip(draw_data.cmd_lists, first_index, strict=True):
            for command in draw_list.cmd_buffer:
                if command.elem_count == 0:
                    continue
                x1 = (command.clip_rect.x - origin_x) * scale_x
                y1 = (command.clip_rect.y - origin_y) * scale_y
                x2 = (command.clip_rect.z - origin_x) * scale_x
                y2 = (command.clip_rect.w - origin_y) * scale_y
                x1, y1 = max(x1, 0.0), max(y1, 0.0)
                x2, y2 = min(x2, fb_width), min(y2, fb_height)
                if x2 <= x1 or y2 <= y1:
                    continue
                target.scissor = (int(x1), int(fb_height - y2), int(x2 - x1), int(y2 - y1))
                texture_id = int(command.tex_ref.get_tex_id())
                texture = self._textures.get(texture_id) or self.images.get(texture_id)
                if texture is None:
                    continue
                texture.use(0)
                self._vao.render(moderngl.TRIANGLES, vertices=command.elem_count,
                                 first=first + command.idx_offset)
        target.scissor = None  # type: ignore[assignment]  # None: no scissor (stubs: a box)
        ctx.disable(moderngl.BLEND)

    def _upload(self, draw_data: imgui.ImDrawData) -> list[int]:
        """Upload every draw list in one write each for vertices and indices, and
        return where each list's indices start.

        One write per frame, not one per list: rewriting a buffer the GPU is still
        reading from makes the driver wait (llvmpipe: a full flush). Indices are
        rebased onto the shared vertex buffer, since moderngl cannot pass a base vertex.
        """
        vertex_parts, index_parts, first_index = [], [], []
        vertex_count = index_count = 0
        index_type = np.uint16 if imgui.INDEX_SIZE == 2 else np.uint32
        for draw_list in draw_data.cmd_lists:
            vertices = draw_list.vtx_buffer.size()
            indices = draw_list.idx_buffer.size()
            vertex_parts.append(ctypes.string_at(draw_list.vtx_buffer.data_address(),
                                                 vertices * imgui.VERTEX_SIZE))
            raw = ctypes.string_at(draw_list.idx_buffer.data_address(), indices * imgui.INDEX_SIZE)
            index_parts.append(np.frombuffer(raw, dtype=index_type).astype(np.uint32)
                               + vertex_count)
            first_index.append(index_count)
            vertex_count += vertices
            index_count += indices
        vertex_bytes = b"".join(vertex_parts)
        index_bytes = np.concatenate(index_parts).tobytes() if index_parts else b""
        for buffer, data in ((self._vertices, vertex_bytes), (self._indices, index_bytes)):
            buffer.orphan(buffer.size if len(data) <= buffer.size else len(data) * 2)
            buffer.write(data)
        return first_index

    def release(self) -> None:
        """Free every GL object, including ImGui's textures (call before the context goes)."""
        for texture_data in imgui.get_platform_io().textures:
            if texture_data.status != imgui.ImTextureStatus.destroyed:
                self._destroy_texture(texture_data)
        self._textures.clear()
        self._vao.release()
        self._vertices.release()
        self._indices.release()
        self._program.release()
        imgui.get_io().backend_flags &= ~imgui.BackendFlags_.renderer_has_textures
