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
from collections.abc import Sequence

import moderngl
import numpy as np
from imgui_bundle import imgui

from celviewer.app.gui.gui_cache import Box, GuiCache, ListDraw
from celviewer.core.render.uniforms import set_uniforms

#: One draw command: its clip box in framebuffer pixels (top-left origin), texture (GL name),
#: index count and first index in the shared buffer.
Command = tuple[tuple[float, float, float, float], int, int, int]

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

    def __init__(self, ctx: moderngl.Context, cache: bool = True) -> None:
        self.ctx = ctx
        self._textures: dict[int, moderngl.Texture] = {}
        #: Bumped whenever one of ImGui's textures changes (the kept GUI is drawn again).
        self.texture_generation = 0
        #: The GUI beside the viewport kept between frames (None: drawn every frame).
        self.cache = GuiCache(ctx) if cache else None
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
        self.texture_generation += 1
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
        self.texture_generation += 1
        texture = self._textures[int(data.tex_id)]
        pixels = data.get_pixels_array().reshape(data.height, data.width, data.bytes_per_pixel)
        for rect in data.updates:
            block = np.ascontiguousarray(pixels[rect.y:rect.y + rect.h, rect.x:rect.x + rect.w])
            texture.write(block.tobytes(), viewport=(rect.x, rect.y, rect.w, rect.h))
        data.set_status(imgui.ImTextureStatus.ok)

    def _destroy_texture(self, data: imgui.ImTextureData) -> None:
        self.texture_generation += 1
        texture = self._textures.pop(int(data.tex_id), None)
        if texture is not None:
            texture.release()
        data.set_tex_id(0)
        data.set_status(imgui.ImTextureStatus.destroyed)

    # --- drawing -------------------------------------------------------------------------------

    def render(self, draw_data: imgui.ImDrawData, target: moderngl.Framebuffer,
               scene: tuple[int, int] | None = None,
               background: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)) -> None:
        """Draw one frame of ImGui output over whatever ``target`` holds. ``scene``: the
        size of the viewport, ``target``'s bottom-left corner; the GUI beside it lies over
        ``background`` alone, and is kept between frames where it did not change
        (``gui_cache``) while ``cache`` is set."""
        self._update_textures()
        scale_x, scale_y = draw_data.framebuffer_scale.x, draw_data.framebuffer_scale.y
        origin_x, origin_y = draw_data.display_pos.x, draw_data.display_pos.y
        width, height = draw_data.display_size.x, draw_data.display_size.y
        fb_width, fb_height = int(width * scale_x), int(height * scale_y)
        if fb_width <= 0 or fb_height <= 0:
            return
        left, right, top, bottom = origin_x, origin_x + width, origin_y, origin_y + height
        set_uniforms(self._program, {"u_projection": np.array([
            [2.0 / (right - left), 0.0, 0.0, 0.0],
            [0.0, 2.0 / (top - bottom), 0.0, 0.0],
            [0.0, 0.0, -1.0, 0.0],
            [(right + left) / (left - right), (top + bottom) / (bottom - top), 0.0, 1.0],
        ], dtype="f4").tobytes()})
        lists, commands = self._upload(draw_data)

        def draw_lists(into: moderngl.Framebuffer, indices: Sequence[int],
                       limit: Box | None = None) -> None:
            self._draw(into, [commands[index] for index in indices],
                       limit or (0, 0, fb_width, fb_height), (fb_width, fb_height))

        if scene is None or self.cache is None:
            draw_lists(target, range(len(lists)))
            return
        textures = (self.texture_generation,
                    tuple((name, id(texture)) for name, texture in self.images.items()))
        self.cache.draw(target, (fb_width, fb_height), lists, scene, background, textures,
                        draw_lists)

    def _draw(self, target: moderngl.Framebuffer, commands: Sequence[Sequence[Command]],
              limit: Box, size: tuple[int, int]) -> None:
        """Draw the commands of some lists into ``target`` (``size`` pixels), within
        ``limit`` (top-left origin)."""
        ctx, fb_height = self.ctx, size[1]
        target.use()
        target.viewport = (0, 0, *size)
        ctx.enable_only(moderngl.BLEND)
        ctx.blend_equation = (moderngl.FUNC_ADD, moderngl.FUNC_ADD)
        # Separate alpha factors keep the framebuffer's alpha meaningful for screenshots
        # (moderngl's stubs type blend_func as a pair; it takes the four factors too).
        ctx.blend_func = (moderngl.SRC_ALPHA,  # type: ignore[assignment]
                          moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE,
                          moderngl.ONE_MINUS_SRC_ALPHA)
        for list_commands in commands:
            for (x1, y1, x2, y2), texture_id, count, first in list_commands:
                x1, y1 = max(x1, limit[0]), max(y1, limit[1])
                x2, y2 = min(x2, limit[2]), min(y2, limit[3])
                if x2 <= x1 or y2 <= y1:
                    continue
                texture = self._textures.get(texture_id) or self.images.get(texture_id)
                if texture is None:
                    continue
                target.scissor = (int(x1), int(fb_height - y2), int(x2 - x1), int(y2 - y1))
                texture.use(0)
                self._vao.render(moderngl.TRIANGLES, vertices=count, first=first)
        target.scissor = None  # type: ignore[assignment]  # None: no scissor (stubs: a box)
        ctx.disable(moderngl.BLEND)

    def _upload(self, draw_data: imgui.ImDrawData) -> tuple[list[ListDraw],
                                                            list[list[Command]]]:
        """Upload every draw list in one write each for vertices and indices; return each
        list's hash and box (``gui_cache``) and its commands, ready to draw.

        One write per frame, not one per list: rewriting a buffer the GPU is still
        reading from makes the driver wait (llvmpipe: a full flush). Indices are
        rebased onto the shared vertex buffer, since moderngl cannot pass a base vertex.
        """
        vertex_parts, index_parts = [], []
        lists: list[ListDraw] = []
        commands: list[list[Command]] = []
        vertex_count = index_count = 0
        index_type = np.uint16 if imgui.INDEX_SIZE == 2 else np.uint32
        scale_x, scale_y = draw_data.framebuffer_scale.x, draw_data.framebuffer_scale.y
        origin_x, origin_y = draw_data.display_pos.x, draw_data.display_pos.y
        for draw_list in draw_data.cmd_lists:
            vertices = draw_list.vtx_buffer.size()
            indices = draw_list.idx_buffer.size()
            vertex_bytes = ctypes.string_at(draw_list.vtx_buffer.data_address(),
                                            vertices * imgui.VERTEX_SIZE)
            raw = ctypes.string_at(draw_list.idx_buffer.data_address(), indices * imgui.INDEX_SIZE)
            vertex_parts.append(vertex_bytes)
            index_parts.append(np.frombuffer(raw, dtype=index_type).astype(np.uint32)
                               + vertex_count)
            own: list[Command] = []
            for command in draw_list.cmd_buffer:
                if command.elem_count == 0:
                    continue
                clip = command.clip_rect
                own.append((((clip.x - origin_x) * scale_x, (clip.y - origin_y) * scale_y,
                             (clip.z - origin_x) * scale_x, (clip.w - origin_y) * scale_y),
                            int(command.tex_ref.get_tex_id()), int(command.elem_count),
                            index_count + int(command.idx_offset)))
            commands.append(own)
            lists.append(ListDraw(hash((vertex_bytes, raw, tuple(
                (box, texture, count, first - index_count)
                for box, texture, count, first in own))),
                _drawn_box(vertex_bytes, own, scale_x, scale_y, origin_x, origin_y)))
            vertex_count += vertices
            index_count += indices
        vertex_bytes = b"".join(vertex_parts)
        index_bytes = np.concatenate(index_parts).tobytes() if index_parts else b""
        for buffer, data in ((self._vertices, vertex_bytes), (self._indices, index_bytes)):
            buffer.orphan(buffer.size if len(data) <= buffer.size else len(data) * 2)
            buffer.write(data)
        return lists, commands

    def release(self) -> None:
        """Free every GL object, including ImGui's textures (call before the context goes)."""
        for texture_data in imgui.get_platform_io().textures:
            if texture_data.status != imgui.ImTextureStatus.destroyed:
                self._destroy_texture(texture_data)
        self._textures.clear()
        if self.cache is not None:
            self.cache.release()
        self._vao.release()
        self._vertices.release()
        self._indices.release()
        self._program.release()
        imgui.get_io().backend_flags &= ~imgui.BackendFlags_.renderer_has_textures


def _drawn_box(vertex_bytes: bytes, commands: Sequence[Command], scale_x: float,
               scale_y: float, origin_x: float, origin_y: float) -> tuple[float, float,
                                                                         float, float]:
    """The box a draw list can cover, in framebuffer pixels: its vertices' box within its
    commands' clip boxes (a pixel is covered when its centre is inside a triangle, so a
    list ending on a region's edge does not reach into it)."""
    if not vertex_bytes or not commands:
        return (0.0, 0.0, 0.0, 0.0)
    positions = np.frombuffer(vertex_bytes, dtype=np.float32).reshape(
        -1, imgui.VERTEX_SIZE // 4)[:, :2]
    low, high = positions.min(axis=0), positions.max(axis=0)
    clips = np.array([clip for clip, _, _, _ in commands])
    return (max((float(low[0]) - origin_x) * scale_x, float(clips[:, 0].min())),
            max((float(low[1]) - origin_y) * scale_y, float(clips[:, 1].min())),
            min((float(high[0]) - origin_x) * scale_x, float(clips[:, 2].max())),
            min((float(high[1]) - origin_y) * scale_y, float(clips[:, 3].max())))
