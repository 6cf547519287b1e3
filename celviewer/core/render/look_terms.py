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

from collections.abc import Collection
from dataclasses import dataclass

import moderngl
import numpy as np

from celviewer.core.shading.colour import srgb_to_linear
from celviewer.core.shading.lights import (
    PackedLights,
)
from celviewer.options import Settings

#: Texture units of the mesh program: the ramp and base texture, then each map's.
MAP_UNITS: dict[str, int] = {"shade": 2, "shift": 3, "matcap": 4, "rim": 5, "normal": 6,
                             "emissive": 7, "uv_mask": 8}
#: Look options that name a map in place of the file's: slot -> option.
LOOK_MAPS: dict[str, str] = {"shade": "shading.shade_texture", "shift": "shading.shift_texture",
                             "matcap": "rim.matcap"}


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
    #: The MToon terms (shaders/mtoon.glsl), and the half-Lambert ramp domain.
    half_lambert: bool = False
    shade_multiply: bool = False
    #: The shade and lit colours mixed in linear light (MToon's), not the picture's values.
    linear_mix: bool = False
    shade_map: bool = False
    second_shade: bool = False
    shift_map: bool = False
    normal_map: bool = False
    tangents: bool = False
    fresnel_rim: bool = False
    matcap: bool = False
    rim_map: bool = False
    emissive: bool = False
    emissive_map: bool = False
    ambient: bool = False
    uv_animation: bool = False
    uv_mask: bool = False

    @classmethod
    def of(cls, look: Settings, packed: PackedLights, maps: Collection[str] = (),
           emissive: bool = False, tangents: bool = False) -> LookTerms:
        """The terms one material draws with (``look``: its resolved settings; ``maps``: the
        slots it has a texture for, its file's or its look's; ``emissive``: its file gives it
        an emissive colour; ``tangents``: the mesh has the file's tangents)."""
        highlight = float(look.highlight.size) > 0.0
        rim_look = look.rim
        rim = rim_look.style == "band" and float(rim_look.width) > 0.0
        soft = (highlight and look.highlight.softness > 0) or \
            (rim and rim_look.softness > 0)
        fresnel = rim_look.style == "fresnel" and any(rim_look.color[:3]) and \
            rim_look.color[3] > 0
        matcap = "matcap" in maps and any(rim_look.matcap_color[:3])
        shade = look.shading.shade_color is not None
        own_emission = look.shading.emissive_color
        glowing = any(own_emission[:3]) if own_emission is not None else emissive
        uv = look.uv_animation
        moving = any((uv.scroll_x, uv.scroll_y, uv.rotation))
        return cls(light_colors=packed.tinted,
                   shade_color=shade,
                   highlight=highlight, rim=rim, soft_edges=soft,
                   eye_position=(highlight or rim or fresnel or matcap)
                   and look.camera.projection == "perspective",
                   half_lambert=look.shading.ramp_domain == "half-lambert",
                   shade_multiply=shade and look.shading.shade_mode == "multiply",
                   linear_mix=shade and look.shading.shade_mix == "linear",
                   shade_map=shade and "shade" in maps,
                   second_shade=shade and look.shading.second_shade_color is not None,
                   shift_map="shift" in maps and float(look.shading.shift_scale) != 0.0,
                   normal_map="normal" in maps, tangents=tangents and "normal" in maps,
                   fresnel_rim=fresnel, matcap=matcap,
                   rim_map=(fresnel or matcap) and "rim" in maps,
                   emissive=glowing, emissive_map=glowing and "emissive" in maps,
                   ambient=float(look.shading.ambient) > 0.0,
                   uv_animation=moving, uv_mask=moving and "uv_mask" in maps)

    @property
    def view_terms(self) -> bool:
        return self.highlight or self.rim or self.fresnel_rim or self.matcap

    @property
    def additive(self) -> bool:
        """Terms that add light (in linear light): ambient, the MToon rim, emission."""
        return self.ambient or self.fresnel_rim or self.matcap or self.emissive

    @property
    def uses_uv(self) -> bool:
        """Whether any term samples a texture at the uvs (the matcap does not)."""
        return (self.shade_map or self.shift_map or self.normal_map or self.rim_map
                or self.emissive_map or self.uv_animation)

    @property
    def needs_position(self) -> bool:
        """A normal map without the file's tangents takes its frame from the position's
        screen derivatives."""
        return self.normal_map and not self.tangents

    def maps(self) -> tuple[str, ...]:
        """The map slots this variant samples."""
        used = {"shade": self.shade_map, "shift": self.shift_map, "matcap": self.matcap,
                "rim": self.rim_map, "normal": self.normal_map,
                "emissive": self.emissive_map, "uv_mask": self.uv_mask}
        return tuple(slot for slot, on in used.items() if on)

    def defines(self) -> list[str]:
        flags = {"LIGHT_COLORS": self.light_colors, "SHADE_COLOR": self.shade_color,
                 "HIGHLIGHT": self.highlight, "RIM": self.rim, "VIEW_TERMS": self.view_terms,
                 "SOFT_EDGES": self.soft_edges, "HALF_LAMBERT": self.half_lambert,
                 "SHADE_MULTIPLY": self.shade_multiply, "LINEAR_MIX": self.linear_mix,
                 "SHADE_MAP": self.shade_map,
                 "SECOND_SHADE": self.second_shade, "SHIFT_MAP": self.shift_map,
                 "NORMAL_MAP": self.normal_map, "TANGENTS": self.tangents,
                 "FRESNEL_RIM": self.fresnel_rim, "MATCAP": self.matcap,
                 "RIM_MAP": self.rim_map, "EMISSIVE": self.emissive,
                 "EMISSIVE_MAP": self.emissive_map, "AMBIENT": self.ambient,
                 "ADDITIVE": self.additive, "UV_ANIMATION": self.uv_animation,
                 "UV_MASK": self.uv_mask}
        return [f"#define {name}" for name, on in flags.items() if on]


def eye_uniform(settings: Settings, eye: np.ndarray) -> tuple[float, float, float, float]:
    """``u_eye``: the eye position, or for an orthographic camera the unit direction toward
    it (every view ray is parallel)."""
    if settings.camera.projection == "orthographic":
        direction = np.asarray(eye, dtype=np.float64) - np.asarray(settings.camera.target)
        direction /= max(float(np.linalg.norm(direction)), 1e-12)
        return (float(direction[0]), float(direction[1]), float(direction[2]), 0.0)
    return (float(eye[0]), float(eye[1]), float(eye[2]), 1.0)


def _linear(colour: tuple[float, ...]) -> tuple[float, float, float]:
    red, green, blue = (float(c) for c in srgb_to_linear(np.asarray(colour[:3])))
    return (red, green, blue)


def look_uniforms(look: Settings, emissive: tuple[float, float, float] = (0.0, 0.0, 0.0),
                  normal_scale: float = 1.0, time: float = 0.0) \
        -> dict[str, tuple[float, ...] | float | int]:
    """The uniforms of ``shaders/look.glsl``'s and ``mtoon.glsl``'s terms for one material
    (``look``: its resolved settings; ``emissive``: its file's emissive colour, linear;
    ``time``: the frame's, for the UV animation); a variant without a term has none of its
    uniforms, and skips them."""
    highlight, rim, shading, uv = look.highlight, look.rim, look.shading, look.uv_animation
    own = shading.emissive_color
    phase = float(uv.rotation) * time
    return {
        **{f"u_{slot}_map": unit for slot, unit in MAP_UNITS.items()},
        "u_second_shade_color": tuple(shading.second_shade_color or (0.0, 0.0, 0.0, 1.0)),
        "u_second_shade_position": float(shading.second_shade_position),
        "u_shift_scale": float(shading.shift_scale),
        "u_normal_scale": float(normal_scale),
        "u_fresnel_color": (*_linear(rim.color), float(rim.color[3])),
        "u_rim_power": float(rim.fresnel_power),
        "u_rim_lift": float(rim.lift),
        "u_matcap_color": _linear(rim.matcap_color),
        "u_fresnel_light_mix": float(rim.light_mix),
        "u_ambient": float(shading.ambient),
        "u_emissive": _linear(own) if own is not None else emissive,
        # not wrapped: a mask's fraction of a wrapped offset is not the offset's fraction
        "u_uv_animation": (float(uv.scroll_x) * time, float(uv.scroll_y) * time, phase),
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
