"""The look terms' side of the renderer: which ``#define``s they need, their uniforms, and
the per-vertex buffers of the CPU path.

The terms (``shaders/look.glsl``): coloured lights, MToon's shade colour, a Blinn highlight
band and a rim band. Each is compiled in only when its setting asks for it, so a frame
without them runs today's program and costs what it did.

Where the definitions come from:
- Shade colour: VRM MToon 1.0 (``VRMC_materials_mtoon``) mixes ``shadeColorFactor`` and the
  lit colour by the shading value; here the ramp value is that shading value.
- Rim: MToon's ``rimColor`` shown where ``1 - N.V`` is large (``rimFresnelPower``,
  ``rimLift`` shape it), faded by ``rimLightingMix`` toward the lit side; here a hard band
  N.V < width with an optional soft edge, and ``light_mix`` as rimLightingMix.
- Highlight: Unity Toon Shader's "high colour", a hard-edged Blinn specular (N.H against a
  size threshold), per light.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np

from celviewer.core.render.gl import uniform
from celviewer.core.shading.lights import (
    PackedLights,
    vertex_shade_rgb,
    vertex_terms,
    vertex_view_terms,
)
from celviewer.options import Color4, MaterialOverride, Settings


@dataclass(frozen=True)
class LookTerms:
    """The look terms a frame draws with; all False is the article's picture."""

    light_colors: bool = False
    shade_color: bool = False
    highlight: bool = False
    rim: bool = False
    #: A softened highlight or rim edge (takes a derivative per pixel).
    soft_edges: bool = False
    #: The view vector needs the surface point (a perspective camera): one more varying.
    eye_position: bool = False

    @classmethod
    def of(cls, settings: Settings, packed: PackedLights,
           override: MaterialOverride | None = None) -> LookTerms:
        """The terms of a frame; ``override``: the drawn material's, whose shade colour
        counts like the global one."""
        highlight = float(settings.highlight.size) > 0.0
        rim = float(settings.rim.width) > 0.0
        soft = (highlight and settings.highlight.softness > 0) or \
            (rim and settings.rim.softness > 0)
        return cls(light_colors=packed.tinted,
                   shade_color=shade_color(settings, override) is not None,
                   highlight=highlight, rim=rim, soft_edges=soft,
                   eye_position=(highlight or rim)
                   and settings.camera.projection == "perspective")

    @property
    def view_terms(self) -> bool:
        return self.highlight or self.rim

    def defines(self) -> list[str]:
        flags = {"LIGHT_COLORS": self.light_colors, "SHADE_COLOR": self.shade_color,
                 "HIGHLIGHT": self.highlight, "RIM": self.rim, "VIEW_TERMS": self.view_terms,
                 "SOFT_EDGES": self.soft_edges}
        return [f"#define {name}" for name, on in flags.items() if on]


def _set(program: moderngl.Program, name: str, value: object) -> None:
    if name in program:
        uniform(program, name).value = value


def write_light_colors(program: moderngl.Program, packed: PackedLights) -> None:
    """``u_directional_color`` and ``u_positional_color`` in the order of the light arrays."""
    point = packed.vectors[:, 3] == 1.0
    for name, chosen in (("u_directional_color", ~point), ("u_positional_color", point)):
        colours = packed.colors[chosen]
        if len(colours) and name in program:
            uniform(program, name).write(np.ascontiguousarray(colours, dtype="f4").tobytes())


def eye_uniform(settings: Settings, eye: np.ndarray) -> tuple[float, float, float, float]:
    """``u_eye``: the eye position, or for an orthographic camera the unit direction toward
    it (every view ray is parallel)."""
    if settings.camera.projection == "orthographic":
        direction = np.asarray(eye, dtype=np.float64) - np.asarray(settings.camera.target)
        direction /= max(float(np.linalg.norm(direction)), 1e-12)
        return (float(direction[0]), float(direction[1]), float(direction[2]), 0.0)
    return (float(eye[0]), float(eye[1]), float(eye[2]), 1.0)


def shade_color(settings: Settings, override: MaterialOverride | None) -> Color4 | None:
    """The shade colour a material draws with: its override's, else the global one."""
    if override is not None and override.shade_color is not None:
        return override.shade_color
    return settings.shading.shade_color


def write_look_uniforms(program: moderngl.Program, settings: Settings, terms: LookTerms,
                        eye: np.ndarray, override: MaterialOverride | None = None) -> None:
    """The per-frame uniforms of the terms ``terms`` compiled in (``override``: the drawn
    material's)."""
    if terms.shade_color:
        _set(program, "u_shade_color", tuple(shade_color(settings, override) or (0, 0, 0, 1)))
    if terms.highlight:
        highlight = settings.highlight
        _set(program, "u_highlight_color", tuple(highlight.color))
        _set(program, "u_highlight_size", float(highlight.size))
        _set(program, "u_highlight_softness", float(highlight.softness))
    if terms.rim:
        rim = settings.rim
        _set(program, "u_rim_color", tuple(rim.color))
        _set(program, "u_rim_width", float(rim.width))
        _set(program, "u_rim_softness", float(rim.softness))
        _set(program, "u_rim_light_mix", float(rim.light_mix))
    if terms.view_terms:
        _set(program, "u_eye", eye_uniform(settings, eye))


class VertexLookBuffers:
    """The CPU path's extra per-vertex data, made on first use: the shade per channel
    (coloured lights) and (max N.H, N.V) for the highlight and rim."""

    def __init__(self, ctx: moderngl.Context, vertex_count: int) -> None:
        self.ctx = ctx
        self.count = max(vertex_count, 1)
        self.shade_rgb: moderngl.Buffer | None = None
        self.view_terms: moderngl.Buffer | None = None
        self.shade_key: tuple[object, ...] | None = None
        self.view_key: tuple[object, ...] | None = None

    def buffer(self, name: str) -> moderngl.Buffer:
        """``shade_rgb`` (3 floats a vertex) or ``view_terms`` (2), reserved on first use."""
        existing: moderngl.Buffer | None = getattr(self, name)
        if existing is None:
            floats = 3 if name == "shade_rgb" else 2
            existing = self.ctx.buffer(reserve=self.count * 4 * floats, dynamic=True)
            setattr(self, name, existing)
        return existing

    def release(self) -> None:
        for name in ("shade_rgb", "view_terms"):
            buffer = getattr(self, name)
            if buffer is not None:
                buffer.release()
                setattr(self, name, None)


def sync_vertex_look(ctx: moderngl.Context, buffers: Any, settings: Settings, terms: LookTerms,
                     packed: PackedLights, eye: np.ndarray,
                     lights_key: tuple[object, ...] | None) -> None:
    """Per-vertex path with look terms: fill ``buffers`` (the renderer's mesh buffers) with
    the shade per channel (coloured lights) and the view terms (highlight, rim), recomputed
    when the lights or the camera change, and name them among its attributes."""
    if not (terms.light_colors or terms.view_terms):
        return
    mesh = buffers.mesh
    if buffers.look is None:
        buffers.look = VertexLookBuffers(ctx, len(mesh.positions))
    look = buffers.look
    if packed.positional_count and buffers.vertex_terms is None:
        buffers.vertex_terms = vertex_terms(mesh.positions, mesh.normals)
    if terms.light_colors:
        target = look.buffer("shade_rgb")
        buffers.attributes["in_shade_rgb"] = (target, "3f")
        shade_key = (lights_key, settings.shading.combine)
        if shade_key != look.shade_key:
            shade = vertex_shade_rgb(mesh.positions, mesh.normals, packed,
                                     settings.shading.combine, buffers.vertex_terms)
            target.write(shade.tobytes())
            look.shade_key = shade_key
    if terms.view_terms:
        target = look.buffer("view_terms")
        buffers.attributes["in_view_terms"] = (target, "2f")
        orthographic = settings.camera.projection == "orthographic"
        key = (lights_key, tuple(eye), tuple(settings.camera.target), orthographic)
        if key != look.view_key:
            toward = eye - np.asarray(settings.camera.target) if orthographic else eye
            values = vertex_view_terms(mesh.positions, mesh.normals, packed, toward,
                                       orthographic, buffers.vertex_terms)
            target.write(values.tobytes())
            look.view_key = key
