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

import moderngl
import numpy as np

from celviewer.core.shading.lights import (
    PackedLights,
)
from celviewer.options import Settings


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
    def of(cls, look: Settings, packed: PackedLights) -> LookTerms:
        """The terms one material draws with (``look``: its resolved settings)."""
        highlight = float(look.highlight.size) > 0.0
        rim = float(look.rim.width) > 0.0
        soft = (highlight and look.highlight.softness > 0) or \
            (rim and look.rim.softness > 0)
        return cls(light_colors=packed.tinted,
                   shade_color=look.shading.shade_color is not None,
                   highlight=highlight, rim=rim, soft_edges=soft,
                   eye_position=(highlight or rim)
                   and look.camera.projection == "perspective")

    @property
    def view_terms(self) -> bool:
        return self.highlight or self.rim

    def defines(self) -> list[str]:
        flags = {"LIGHT_COLORS": self.light_colors, "SHADE_COLOR": self.shade_color,
                 "HIGHLIGHT": self.highlight, "RIM": self.rim, "VIEW_TERMS": self.view_terms,
                 "SOFT_EDGES": self.soft_edges}
        return [f"#define {name}" for name, on in flags.items() if on]


def eye_uniform(settings: Settings, eye: np.ndarray) -> tuple[float, float, float, float]:
    """``u_eye``: the eye position, or for an orthographic camera the unit direction toward
    it (every view ray is parallel)."""
    if settings.camera.projection == "orthographic":
        direction = np.asarray(eye, dtype=np.float64) - np.asarray(settings.camera.target)
        direction /= max(float(np.linalg.norm(direction)), 1e-12)
        return (float(direction[0]), float(direction[1]), float(direction[2]), 0.0)
    return (float(eye[0]), float(eye[1]), float(eye[2]), 1.0)


def look_uniforms(look: Settings) -> dict[str, tuple[float, ...] | float]:
    """The uniforms of ``shaders/look.glsl``'s terms for one material (``look``: its resolved
    settings); a variant without a term has none of its uniforms, and skips them."""
    highlight, rim = look.highlight, look.rim
    return {
        "u_shade_color": tuple(look.shading.shade_color or (0.0, 0.0, 0.0, 1.0)),
        "u_highlight_color": tuple(highlight.color),
        "u_highlight_size": float(highlight.size),
        "u_highlight_softness": float(highlight.softness),
        "u_rim_color": tuple(rim.color),
        "u_rim_width": float(rim.width),
        "u_rim_softness": float(rim.softness),
        "u_rim_light_mix": float(rim.light_mix),
    }


class VertexLookBuffers:
    """The CPU path's extra per-vertex data, made on first use: the shade per channel
    (coloured lights), (max N.H, N.V) for the highlight and rim, and the casting lights' own
    values (up to four)."""

    def __init__(self, ctx: moderngl.Context, vertex_count: int) -> None:
        self.ctx = ctx
        self.count = max(vertex_count, 1)
        self.shade_rgb: moderngl.Buffer | None = None
        self.view_terms: moderngl.Buffer | None = None
        self.light_values: moderngl.Buffer | None = None
        #: What each buffer was last computed for.
        self.shade_key: object = None
        self.view_key: object = None

    def buffer(self, name: str) -> moderngl.Buffer:
        """``shade_rgb`` (3 floats a vertex), ``view_terms`` (2) or ``light_values`` (4),
        reserved on first use."""
        existing: moderngl.Buffer | None = getattr(self, name)
        if existing is None:
            floats = {"shade_rgb": 3, "view_terms": 2, "light_values": 4}[name]
            existing = self.ctx.buffer(reserve=self.count * 4 * floats, dynamic=True)
            setattr(self, name, existing)
        return existing

    def release(self) -> None:
        for name in ("shade_rgb", "view_terms", "light_values"):
            buffer = getattr(self, name)
            if buffer is not None:
                buffer.release()
                setattr(self, name, None)
