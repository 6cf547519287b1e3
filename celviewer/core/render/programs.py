"""The mesh program's configurations (:class:`MeshVariant`, one compiled program each, see
``renderer.build_mesh_program``) and the light uniforms every lit variant reads."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import moderngl
import numpy as np

from celviewer.core.render.gl import uniform
from celviewer.core.render.look_terms import LookTerms
from celviewer.core.shading.lights import PackedLights


@dataclass(frozen=True)
class MeshVariant:
    """One configuration of the mesh program, compiled in as ``#define``s.

    A single program for every mode paid for all of them on llvmpipe: five
    attributes fetched and 13 floats interpolated per vertex where per-pixel cel
    needs two and six, and a loop over a uniform light count with a kind test per
    light. Compiled per configuration, the cel fill measured 1.1x a plain Lambert
    draw instead of 1.8x at 1.3M triangles (docs/benchmarks.md).
    """

    lit: bool = True
    textured: bool = False
    per_vertex: bool = False
    vertex_color: bool = False
    band_softness: bool = False
    directional_lights: int = 1
    positional_lights: int = 0
    combine_sum: bool = False
    #: The terms beyond the article (look_terms.py); all off draws today's program.
    look: LookTerms = field(default_factory=LookTerms)
    #: The material's alpha mode ("OPAQUE", "MASK", "BLEND"), and whether its texture's
    #: alpha takes part (shaders/material.glsl).
    alpha: str = "OPAQUE"
    alpha_texture: bool = False

    @classmethod
    def of(cls, mode: str, per_vertex: bool, vertex_color: bool, band_softness: bool,
           packed: PackedLights, combine_sum: bool, look: LookTerms | None = None,
           alpha: str = "OPAQUE", alpha_texture: bool = False) -> MeshVariant:
        """The variant for these settings, with every choice that cannot matter left
        at its default so that equal pictures share one program."""
        alpha_texture = alpha_texture and alpha != "OPAQUE"
        if mode == "flat":
            return cls(lit=False, vertex_color=vertex_color, directional_lights=0,
                       alpha=alpha, alpha_texture=alpha_texture)
        look = look or LookTerms()
        textured = mode == "textured"
        if per_vertex:  # the CPU lit and combined the vertices already
            return cls(textured=textured, per_vertex=True, vertex_color=vertex_color,
                       band_softness=band_softness, directional_lights=0,
                       look=replace(look, eye_position=False), alpha=alpha,
                       alpha_texture=alpha_texture)
        positional = packed.positional_count
        return cls(textured=textured, vertex_color=vertex_color, band_softness=band_softness,
                   directional_lights=packed.count - positional, positional_lights=positional,
                   combine_sum=combine_sum and packed.count > 1, look=look, alpha=alpha,
                   alpha_texture=alpha_texture)

    @property
    def position_varying(self) -> bool:
        return self.lit and not self.per_vertex and (self.positional_lights > 0
                                                     or self.look.eye_position)

    def defines(self) -> list[str]:
        flags = {"LIT": self.lit, "TEXTURED": self.textured, "PER_VERTEX": self.per_vertex,
                 "VERTEX_COLOR": self.vertex_color, "BAND_SOFTNESS": self.band_softness,
                 "COMBINE_SUM": self.combine_sum, "POSITION_VARYING": self.position_varying,
                 "USES_UV": (self.textured and self.lit) or self.alpha_texture,
                 "ALPHA_TEXTURE": self.alpha_texture, "ALPHA_MASK": self.alpha == "MASK",
                 "ALPHA_BLEND": self.alpha == "BLEND"}
        lines = [f"#define {name}" for name, on in flags.items() if on]
        lines.append(f"#define DIRECTIONAL_LIGHTS {self.directional_lights}")
        lines.append(f"#define POSITIONAL_LIGHTS {self.positional_lights}")
        return lines + self.look.defines()


def write_light_uniforms(program: moderngl.Program, packed: PackedLights) -> None:
    """Fill the light uniforms of ``shaders/lighting.glsl`` (a program compiled for
    ``packed``'s counts of directional and positional lights)."""
    point = packed.vectors[:, 3] == 1.0
    directional = packed.vectors[~point, :3]
    positional = np.column_stack([packed.vectors[point, :3], packed.params[point, 0]])
    if len(directional) and "u_directional" in program:
        uniform(program, "u_directional").write(
            np.ascontiguousarray(directional, dtype="f4").tobytes())
    if len(positional) and "u_positional" in program:
        uniform(program, "u_positional").write(
            np.ascontiguousarray(positional, dtype="f4").tobytes())
