"""Screen-space edges (``--outline-method screen``): the outline as a post pass over the
frame's buffers, whose cost grows with the pixels, not the triangles.

The fill writes each pixel's view-space normal, view depth and material into buffers of the
scene target (``frame.BUFFER_FORMATS``), at the scene's own sample count. This pass reads
them as drawn (sample 0 of each pixel: a multisample-resolved normal or material index is a
blend of two surfaces, not an edge's side) in two full-screen steps: the edge pixels, where
a pixel and its right or upper neighbour differ by the thresholds (``outline.screen_depth``,
``screen_normal``, ``screen_materials``) or one of them is background, each with the nearer
surface's material's outline colour and width (``shaders/screen_edges.frag``, into the
single-sample ``edges`` target); then every pixel within half a line's width of an edge
pixel takes its colour (``shaders/screen_lines.frag``, into ``scene.color``). Widths follow
the reference height as every line's.
"""

from __future__ import annotations

import math

import moderngl
import numpy as np

from celviewer.core.render.frame import Frame
from celviewer.core.render.glsl import compile_program, shader_source, with_defines
from celviewer.core.render.lines import frame_bases, width_scale
from celviewer.core.render.material_looks import line_color, outline_drawn
from celviewer.core.render.uniforms import set_uniforms

#: The widest line the edge texture's alpha holds (width / 64).
MAX_WIDTH = 64.0


def edge_colours(frame: Frame) -> np.ndarray:
    """(M + 1, 4) float32: row 0 nothing, row k + 1 material k's outline colour with its
    width (scaled) / ``MAX_WIDTH`` as alpha (0 where it draws no outline)."""
    scale = width_scale(frame.settings, frame.height)
    rows = [(0.0, 0.0, 0.0, 0.0)]
    for draw, base in zip(frame.looks, frame_bases(frame), strict=True):
        if not outline_drawn(draw.look):
            rows.append((0.0, 0.0, 0.0, 0.0))
            continue
        colour = line_color(draw.look, "outline", base)
        width = min(float(draw.look.outline.width) * scale, MAX_WIDTH)
        rows.append((colour[0], colour[1], colour[2], width / MAX_WIDTH))
    return np.asarray(rows, dtype=np.float32)


class ScreenEdgePass:
    """Reads ``scene.normal`` and ``scene.material``, writes ``edges.color`` and
    ``scene.color``."""

    name = "screen edges"
    reads: tuple[str, ...] = ("looks", "scene.normal", "scene.material")
    writes: tuple[str, ...] = ("edges.color", "scene.color")

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._programs: dict[bool, moderngl.Program] = {}
        self._lines = self._compile("screen_lines.frag", [])
        self._vaos: dict[int, moderngl.VertexArray] = {}
        self._colours: moderngl.Texture | None = None

    def _compile(self, fragment: str, defines: list[str]) -> moderngl.Program:
        return compile_program(self.ctx, fragment, {
            "vertex_shader": ("fullscreen.vert", shader_source("fullscreen.vert")),
            "geometry_shader": None,
            "fragment_shader": (fragment, with_defines(shader_source(fragment), defines))})

    def _edges_program(self, multisampled: bool) -> moderngl.Program:
        program = self._programs.get(multisampled)
        if program is None:
            program = self._compile("screen_edges.frag",
                                    ["#define MULTISAMPLED"] if multisampled else [])
            self._programs[multisampled] = program
        return program

    def _draw(self, program: moderngl.Program) -> None:
        vao = self._vaos.get(id(program))
        if vao is None:
            vao = self._vaos[id(program)] = self.ctx.vertex_array(program, [])
        vao.render(moderngl.TRIANGLES, vertices=3)

    def _upload_colours(self, rows: np.ndarray) -> moderngl.Texture:
        if self._colours is None or self._colours.width != len(rows):
            if self._colours is not None:
                self._colours.release()
            self._colours = self.ctx.texture((len(rows), 1), 4, dtype="f4")
            self._colours.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._colours.write(np.ascontiguousarray(rows).tobytes())
        return self._colours

    def run(self, frame: Frame) -> None:
        if frame.mesh is None or not frame.looks:
            return
        rows = edge_colours(frame)
        widest = float(rows[:, 3].max()) * MAX_WIDTH
        if widest <= 0.0:
            return
        ctx, outline = self.ctx, frame.settings.outline
        normal, material = frame.texture("scene.normal"), frame.texture("scene.material")
        program = self._edges_program(normal.samples >= 2)
        edges = frame.target("edges")
        edges.use()
        edges.viewport = (0, 0, *frame.size)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
        normal.use(0)
        material.use(1)
        self._upload_colours(rows).use(2)
        set_uniforms(program, {
            "u_normal": 0, "u_material": 1, "u_colours": 2, "u_size": frame.size,
            "u_depth_share": float(outline.screen_depth),
            "u_normal_cos": math.cos(math.radians(float(outline.screen_normal))),
            "u_materials": bool(outline.screen_materials)})
        self._draw(program)
        scene = frame.target("scene")
        scene.use()
        frame.texture("edges").use(0)
        set_uniforms(self._lines, {"u_edges": 0,
                                   "u_reach": max(0, math.ceil((widest - 1.0) / 2.0))})
        self._draw(self._lines)

    def release(self) -> None:
        for vao in self._vaos.values():
            vao.release()
        for program in (*self._programs.values(), self._lines):
            program.release()
        if self._colours is not None:
            self._colours.release()
        self._vaos.clear()
        self._programs.clear()
