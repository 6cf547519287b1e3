"""Light gizmos drawn over the scene: positional lights with their radius sphere,
directional lights as handles on a trackball.

Shapes are built each frame in viewport pixels from the same handle positions
that picking uses (``input.light_handles``), so what you see is what you grab.
"""

from __future__ import annotations

import math
from pathlib import Path

import moderngl
import numpy as np

from celviewer.app.viewport.input import ViewportView, light_handles, radius_handle_point
from celviewer.core.render.uniforms import set_uniforms
from celviewer.options import Light

SHADER_DIR = Path(__file__).resolve().parent / "shaders"

POINT_COLOUR = (1.0, 0.85, 0.25)
SUN_COLOUR = (1.0, 0.62, 0.15)
SELECTED_COLOUR = (1.0, 1.0, 1.0)
DISABLED_COLOUR = (0.55, 0.55, 0.55)


def handle_colour(light: Light) -> tuple[float, float, float]:
    """A light's handle: grey when off; a coloured light in its own colour; a white one in
    its kind's colour (yellow point, orange sun), as the handles always were."""
    if not light.enabled:
        return DISABLED_COLOUR
    if tuple(light.color) != (1.0, 1.0, 1.0):
        red, green, blue = light.color
        return (float(red), float(green), float(blue))
    return POINT_COLOUR if light.kind == "point" else SUN_COLOUR
HANDLE_RADIUS = 6.0
CIRCLE_SEGMENTS = 96

# position (2), shape (4), colour (4)
_FLOATS_PER_VERTEX = 10
#: A quad's corners as two triangles.
_QUAD_ORDER = [0, 1, 2, 0, 2, 3]


class ShapeBatch:
    """Triangles for anti-aliased lines, discs and rings, in viewport pixels.
    Widths and radii are given at 100 % display scale and multiplied by ``scale``."""

    def __init__(self, scale: float = 1.0) -> None:
        self.scale = scale
        self._rows: list[np.ndarray] = []

    def _quad(self, corners: np.ndarray, shapes: np.ndarray, colour: tuple[float, ...]) -> None:
        self._quads(corners[None], shapes[None], colour)

    def _quads(self, corners: np.ndarray, shapes: np.ndarray, colour: tuple[float, ...]) -> None:
        """Quads (N, 4, 2) with their shape rows (N, 4, 4), two triangles each."""
        rows = np.zeros((len(corners), 6, _FLOATS_PER_VERTEX), dtype="f4")
        rows[:, :, 0:2] = corners[:, _QUAD_ORDER]
        rows[:, :, 2:6] = shapes[:, _QUAD_ORDER]
        rows[:, :, 6:10] = colour
        self._rows.append(rows.reshape(-1, _FLOATS_PER_VERTEX))

    def line(self, start: np.ndarray, end: np.ndarray, width: float,
             colour: tuple[float, ...]) -> None:
        self.lines(np.asarray(start, dtype=float)[None], np.asarray(end, dtype=float)[None],
                   width, colour)

    def lines(self, starts: np.ndarray, ends: np.ndarray, width: float,
              colour: tuple[float, ...]) -> None:
        """Segments from ``starts`` (N, 2) to ``ends`` (N, 2) in one batch (a gizmo's circle
        is hundreds: one array operation each, not one per segment); empty ones are left out."""
        starts, ends = np.asarray(starts, dtype=float), np.asarray(ends, dtype=float)
        direction = ends - starts
        length = np.hypot(direction[:, 0], direction[:, 1])
        kept = length >= 1e-6
        if not kept.any():
            return
        starts, ends, direction, length = starts[kept], ends[kept], direction[kept], length[kept]
        half = width * self.scale / 2.0
        normal = np.c_[-direction[:, 1], direction[:, 0]] / length[:, None] * (half + 1.0)
        corners = np.stack([starts + normal, starts - normal, ends - normal, ends + normal], 1)
        edge = half + 1.0
        shape = np.array([[0, edge, half, 0], [0, -edge, half, 0],
                          [0, -edge, half, 0], [0, edge, half, 0]], dtype=float)
        self._quads(corners, np.broadcast_to(shape, (len(corners), 4, 4)), colour)

    def polyline(self, points: np.ndarray, visible: np.ndarray, width: float,
                 colour: tuple[float, ...], closed: bool = True) -> None:
        """Segments between consecutive visible points."""
        points = np.asarray(points, dtype=float)
        visible = np.asarray(visible, dtype=bool)
        count = len(points)
        starts = np.arange(count if closed else count - 1)
        following = (starts + 1) % max(count, 1)
        both = visible[starts] & visible[following]
        self.lines(points[starts[both]], points[following[both]], width, colour)

    def disc(self, centre: np.ndarray, radius: float, colour: tuple[float, ...],
             ring_width: float = 0.0) -> None:
        """A filled disc, or a ring of ``ring_width`` when it is not 0."""
        radius, ring_width = radius * self.scale, ring_width * self.scale
        reach = radius + ring_width / 2.0 + 1.0
        offsets = np.array([[-reach, -reach], [reach, -reach], [reach, reach], [-reach, reach]])
        shapes = np.c_[offsets, np.full(4, radius), np.full(4, ring_width / 2.0)]
        self._quad(np.asarray(centre, dtype=float) + offsets, shapes, colour)

    def square(self, centre: np.ndarray, half: float, colour: tuple[float, ...]) -> None:
        half *= self.scale
        offsets = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
        shapes = np.zeros((4, 4))
        shapes[:, 2] = 1e6  # never cut: a square has no round edge
        self._quad(np.asarray(centre, dtype=float) + offsets, shapes, colour)

    def vertices(self) -> np.ndarray:
        if not self._rows:
            return np.zeros((0, _FLOATS_PER_VERTEX), dtype="f4")
        return np.concatenate(self._rows)


def _circle(view: ViewportView, centre: np.ndarray, axis_u: np.ndarray, axis_v: np.ndarray,
            radius: float) -> tuple[np.ndarray, np.ndarray]:
    angles = np.linspace(0.0, 2.0 * math.pi, CIRCLE_SEGMENTS, endpoint=False)
    points = (centre + radius * (np.cos(angles)[:, None] * axis_u
                                 + np.sin(angles)[:, None] * axis_v))
    return view.project(points)


def build_gizmos(lights: list[Light], view: ViewportView, selected: int | None,
                 scale: float = 1.0) -> ShapeBatch:
    """Every light's gizmo; the selected one highlighted with its handles."""
    batch = ShapeBatch(scale)
    selected_sun = selected is not None and selected < len(lights) and \
        lights[selected].kind == "directional"
    if selected_sun:
        centre = view.centre
        angles = np.linspace(0.0, 2.0 * math.pi, CIRCLE_SEGMENTS, endpoint=False)
        ring = centre + view.trackball_radius * np.c_[np.cos(angles), np.sin(angles)]
        batch.polyline(ring, np.ones(len(ring), bool), 1.5, (1.0, 1.0, 1.0, 0.45))
    for index, light in enumerate(lights):
        if light.kind != "point":
            continue
        is_selected = index == selected
        base = handle_colour(light)
        position = np.asarray(light.vector, dtype=float)
        points, visible = _circle(view, position, view.right, view.up, light.radius)
        if is_selected:
            batch.polyline(points, visible, 2.0, (*base, 0.95))
            for u, v in ((np.array([1.0, 0, 0]), np.array([0, 1.0, 0])),
                         (np.array([0, 1.0, 0]), np.array([0, 0, 1.0])),
                         (np.array([1.0, 0, 0]), np.array([0, 0, 1.0]))):
                arc, arc_visible = _circle(view, position, u, v, light.radius)
                batch.polyline(arc, arc_visible, 1.0, (*base, 0.3))
            radius_pixel, in_front = view.project(radius_handle_point(view, light)[None])
            if in_front[0]:
                batch.square(radius_pixel[0], 4.5, (*SELECTED_COLOUR, 1.0))
                batch.square(radius_pixel[0], 3.0, (*base, 1.0))
        else:
            batch.polyline(points, visible, 1.5, (*base, 0.6))
    for handle in light_handles(lights, view, selected):
        light = lights[handle.light]
        if handle.part == "radius":
            continue
        base = handle_colour(light)
        pixel = np.asarray(handle.pixel)
        is_selected = handle.light == selected
        if light.kind == "directional":
            alpha = 0.8 if handle.facing else 0.35
            batch.line(view.centre, pixel, 1.0, (*base, alpha * 0.6))
        if is_selected:
            batch.disc(pixel, HANDLE_RADIUS + 2.5, (*SELECTED_COLOUR, 1.0), ring_width=2.0)
        if handle.facing:
            batch.disc(pixel, HANDLE_RADIUS, (*base, 1.0))
            batch.disc(pixel, HANDLE_RADIUS, (0.0, 0.0, 0.0, 0.6), ring_width=1.0)
        else:
            batch.disc(pixel, HANDLE_RADIUS - 1.0, (*base, 0.9), ring_width=2.0)
    return batch


class GizmoRenderer:
    """Draws a :class:`ShapeBatch` with the gizmo shaders, blended on top of the scene."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._program = ctx.program(
            vertex_shader=(SHADER_DIR / "gizmo_vertex.glsl").read_text(encoding="utf-8"),
            fragment_shader=(SHADER_DIR / "gizmo_fragment.glsl").read_text(encoding="utf-8"),
        )
        self._buffer = ctx.buffer(reserve=4096 * _FLOATS_PER_VERTEX * 4, dynamic=True)
        self._vao = ctx.vertex_array(
            self._program, [(self._buffer, "2f 4f 4f", "in_position", "in_shape", "in_color")])

    def draw(self, target: moderngl.Framebuffer, batch: ShapeBatch,
             viewport_size: tuple[float, float]) -> None:
        """``viewport_size`` in the logical pixels the batch was built in; the target
        may have more pixels (HiDPI)."""
        vertices = batch.vertices()
        if not len(vertices):
            return
        data = vertices.tobytes()
        if len(data) > self._buffer.size:
            self._buffer.orphan(len(data) * 2)
        self._buffer.write(data)
        target.use()
        ctx = self.ctx
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        # moderngl's stubs type blend_func as a pair; it takes the four separate factors too
        ctx.blend_func = (moderngl.SRC_ALPHA,  # type: ignore[assignment]
                          moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE,
                          moderngl.ONE_MINUS_SRC_ALPHA)
        set_uniforms(self._program, {"u_viewport": (float(viewport_size[0]),
                                                    float(viewport_size[1]))})
        self._vao.render(moderngl.TRIANGLES, vertices=len(vertices))
        ctx.disable(moderngl.BLEND)

    def release(self) -> None:
        self._vao.release()
        self._buffer.release()
        self._program.release()
