"""The renderer's shader programs: the mesh program's configurations (:class:`MeshVariant`,
one compiled program each), the outline programs, and :class:`Programs`, which compiles
them on first use and keeps them."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import moderngl
import numpy as np

from celviewer.core.render.glsl import compile_program, shader_source, with_defines
from celviewer.core.render.look_terms import LookTerms
from celviewer.core.shading.lights import PackedLights
from celviewer.core.shading.policies import one_band
from celviewer.options import CombineMode

#: Mesh programs kept compiled; a configuration past this many recompiles (7-17 ms).
MESH_PROGRAM_CACHE = 32
#: Outline method -> (vertex, geometry, fragment) shader files.
OUTLINE_SHADERS: dict[str, tuple[str, str | None, str]] = {
    "backface": ("outline.vert", "outline_backface.geom", "outline.frag"),
    "silhouette": ("outline.vert", "outline_silhouette.geom", "outline.frag"),
    "hull": ("hull.vert", None, "outline.frag"),
}
MESH_SHADERS = ("mesh.vert", "mesh.frag")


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
    #: The lights that cast no shadow, by kind, and those that do (either kind).
    directional_lights: int = 1
    positional_lights: int = 0
    cast_lights: int = 0
    #: How the lights combine (lighting.glsl), "max" where the others would draw the same.
    combine: CombineMode = "max"
    #: The shadow edges are filtered (``shadows.softness`` > 0).
    shadow_soft: bool = False
    #: The shadow map is a moving frame's draft, looked up at the vertices
    #: (``shaders/cast_lights.glsl``; its edges are the faces' interpolation, never filtered).
    shadow_at_vertices: bool = False
    #: With ``shadow_at_vertices``: a casting light is positional, so the pixels need their
    #: position for its direction (a directional one's shadow then needs none).
    cast_positional: bool = False
    #: The terms beyond the article (look_terms.py); all off draws today's program.
    look: LookTerms = field(default_factory=LookTerms)
    #: The material's alpha mode ("OPAQUE", "MASK", "BLEND"), and whether its texture's
    #: alpha takes part (shaders/material.glsl).
    alpha: str = "OPAQUE"
    alpha_texture: bool = False
    #: Each face lit by its own plane (a mesh without normals: ``RenderMesh.face_normals``).
    face_normals: bool = False
    #: Also writes the view-space normal, view depth and material into the target's buffers
    #: (screen-space edges: core/render/screen_edges.py).
    edge_buffers: bool = False
    #: The light drag's kept surfaces (core/render/relight.py): "write" also keeps the surface
    #: under each pixel in the target's buffers, "read" relights them in a full-screen pass.
    surfaces: str = ""

    @classmethod
    def of(cls, mode: str, per_vertex: bool, vertex_color: bool, band_softness: bool,
           packed: PackedLights, combine: CombineMode = "max", look: LookTerms | None = None,
           alpha: str = "OPAQUE", alpha_texture: bool = False, casting: tuple[int, ...] = (),
           shadow_soft: bool = False, shadow_at_vertices: bool = False,
           face_normals: bool = False, edge_buffers: bool = False) -> MeshVariant:
        """The variant for these settings (``casting``: the packed lights that cast a
        shadow), with every choice that cannot matter left at its default so that equal
        pictures share one program. ``face_normals`` lights per pixel whatever
        ``per_vertex`` says (the vertices have no normals)."""
        variant = cls._of(mode, per_vertex, vertex_color, band_softness, packed, combine,
                          look, alpha, alpha_texture, casting, shadow_soft, face_normals)
        if shadow_at_vertices and variant.cast_lights:
            positional = bool((packed.vectors[list(casting), 3] == 1.0).any())
            variant = replace(variant, shadow_at_vertices=True, shadow_soft=False,
                              cast_positional=positional)
        return replace(variant, edge_buffers=edge_buffers)

    @classmethod
    def _of(cls, mode: str, per_vertex: bool, vertex_color: bool, band_softness: bool,
            packed: PackedLights, combine: CombineMode, look: LookTerms | None,
            alpha: str, alpha_texture: bool, casting: tuple[int, ...],
            shadow_soft: bool, face_normals: bool) -> MeshVariant:
        alpha_texture = alpha_texture and alpha != "OPAQUE"
        per_vertex = per_vertex and not face_normals
        if mode == "flat":  # unlit: only the light the surface gives off is added
            glow = LookTerms(emissive=look.emissive, emissive_map=look.emissive_map,
                             uv_animation=look.emissive_map and look.uv_animation,
                             uv_mask=look.emissive_map and look.uv_mask) \
                if look is not None else LookTerms()
            return cls(lit=False, vertex_color=vertex_color, directional_lights=0,
                       look=glow, alpha=alpha, alpha_texture=alpha_texture)
        look = look or LookTerms()
        textured = mode == "textured"
        combine = drawn_policy(combine, packed)
        soft = shadow_soft and bool(casting)
        if per_vertex:  # the CPU lit and combined the vertices already
            if not casting and not (packed.tinted and combine in ("merged", "key")):
                combine = "max"  # the shader only looks the CPU's shade up
            # (the terms that need the normal per pixel are per-pixel terms)
            look = replace(look, eye_position=False, normal_map=False, tangents=False,
                           fresnel_rim=False, matcap=False, rim_map=False)
            return cls(textured=textured, per_vertex=True, vertex_color=vertex_color,
                       band_softness=band_softness, directional_lights=0, combine=combine,
                       look=look, alpha=alpha, alpha_texture=alpha_texture,
                       cast_lights=len(casting), shadow_soft=soft)
        point = packed.vectors[:, 3] == 1.0
        positional = int(np.count_nonzero(point)) - int(np.count_nonzero(point[list(casting)]))
        return cls(textured=textured, vertex_color=vertex_color, band_softness=band_softness,
                   directional_lights=packed.count - len(casting) - positional,
                   positional_lights=positional, combine=combine, look=look, alpha=alpha,
                   alpha_texture=alpha_texture, cast_lights=len(casting), shadow_soft=soft,
                   face_normals=face_normals)

    def relit(self) -> MeshVariant:
        """This variant's relight of kept surfaces: the same lighting, the surface read from
        the buffers (the texture, vertex colour, normal map and alpha test were applied when
        they were kept)."""
        return replace(self, surfaces="read", textured=False, vertex_color=False,
                       alpha="OPAQUE", alpha_texture=False, face_normals=False,
                       edge_buffers=False, look=replace(self.look, normal_map=False,
                                                        tangents=False))

    @property
    def one_band(self) -> bool:
        """One ramp lookup for every channel, the lights' colours a tint (lighting.glsl)."""
        return self.combine in ("merged", "key")

    @property
    def position_varying(self) -> bool:
        casts = self.cast_lights > 0 and (self.cast_positional or not self.shadow_at_vertices)
        return self.lit and self.surfaces != "read" and (casts or self.surfaces == "write" or (
            not self.per_vertex and (self.positional_lights > 0 or self.look.eye_position
                                     or self.look.needs_position or self.face_normals)))

    def defines(self) -> list[str]:
        flags = {"LIT": self.lit, "TEXTURED": self.textured, "PER_VERTEX": self.per_vertex,
                 "VERTEX_COLOR": self.vertex_color, "BAND_SOFTNESS": self.band_softness,
                 "COMBINE_SUM": self.combine == "sum",
                 "COMBINE_MERGED": self.combine == "merged",
                 "COMBINE_KEY": self.combine == "key", "ONE_BAND": self.one_band,
                 "SHADOW_SOFT": self.shadow_soft, "POSITION_VARYING": self.position_varying,
                 "SHADOW_AT_VERTICES": self.shadow_at_vertices,
                 "USES_UV": (self.textured and self.lit) or self.alpha_texture
                            or self.look.uses_uv,
                 "ALPHA_TEXTURE": self.alpha_texture, "ALPHA_MASK": self.alpha == "MASK",
                 "ALPHA_BLEND": self.alpha == "BLEND",
                 "FACE_NORMALS": self.face_normals and self.lit,
                 "EDGE_BUFFERS": self.edge_buffers,
                 "SURFACES_WRITE": self.surfaces == "write",
                 "SURFACES_READ": self.surfaces == "read"}
        lines = [f"#define {name}" for name, on in flags.items() if on]
        lines.append(f"#define DIRECTIONAL_LIGHTS {self.directional_lights}")
        lines.append(f"#define POSITIONAL_LIGHTS {self.positional_lights}")
        lines.append(f"#define CAST_LIGHTS {self.cast_lights}")
        # a per-vertex shade is already in the ramp's domain: a shift of N.L moves it by half
        # in the half-Lambert domain
        if self.per_vertex:
            lines.append(f"#define PER_VERTEX_SHIFT {0.5 if self.look.half_lambert else 1.0:.1f}")
        return lines + self.look.defines()


def drawn_policy(combine: CombineMode, packed: PackedLights) -> CombineMode:
    """``combine`` where it draws other pixels than the brightest-light rule, else "max":
    one light sums and keys as it maxes, and white lights key as they max."""
    if combine == "merged":
        return "merged" if packed.count > 1 or packed.tinted else "max"
    if combine == "sum":
        return "sum" if packed.count > 1 else "max"
    return "key" if one_band(combine, packed) and packed.count > 1 else "max"


def light_uniforms(packed: PackedLights, colours: bool, casting: tuple[int, ...] = (),
                   tiles: tuple[tuple[int, int], ...] = ()) -> dict[str, np.ndarray | bytes]:
    """The light uniforms of ``shaders/lighting.glsl`` (with ``colours``, the light colours)
    for a program compiled for ``packed``'s counts of each kind: the lights that cast no
    shadow by kind, then those ``casting`` names, with their shadow ``tiles`` (first, count)."""
    point = packed.vectors[:, 3] == 1.0
    rest = np.ones(packed.count, dtype=bool)
    rest[list(casting)] = False
    values: dict[str, np.ndarray | bytes] = {
        "u_directional": packed.vectors[~point & rest, :3],
        "u_positional": np.column_stack([packed.vectors[point & rest, :3],
                                         packed.params[point & rest, 0]])}
    if colours:
        values["u_directional_color"] = packed.colors[~point & rest]
        values["u_positional_color"] = packed.colors[point & rest]
    if casting:
        chosen = list(casting)
        values["u_cast"] = packed.vectors[chosen]
        values["u_cast_radius"] = packed.params[chosen, 0]
        values["u_cast_color"] = packed.colors[chosen]
        values["u_cast_tiles"] = np.asarray(tiles, dtype="i4").tobytes()
    return {name: value for name, value in values.items() if len(value)}


def mesh_shader_sources(variant: MeshVariant) -> tuple[str, str]:
    """The vertex and fragment shader text of one mesh program variant."""
    vertex, fragment = (with_defines(shader_source(name), variant.defines())
                        for name in MESH_SHADERS)
    return vertex, fragment


def build_mesh_program(ctx: moderngl.Context, variant: MeshVariant) -> moderngl.Program:
    vertex, fragment = mesh_shader_sources(variant)
    if variant.surfaces == "read":  # a pass over the kept surfaces' tiles
        return compile_program(ctx, "relight", {
            "vertex_shader": ("relight.vert", shader_source("relight.vert")),
            "geometry_shader": None, "fragment_shader": (MESH_SHADERS[1], fragment)})
    return compile_program(ctx, "mesh", {"vertex_shader": (MESH_SHADERS[0], vertex),
                                         "geometry_shader": None,
                                         "fragment_shader": (MESH_SHADERS[1], fragment)})


def build_outline_program(ctx: moderngl.Context, method: str,
                          defines: list[str] | None = None) -> moderngl.Program:
    """An outline program of :data:`OUTLINE_SHADERS` (with ``defines``: ALPHA_MASK)."""
    vertex, geometry, fragment = OUTLINE_SHADERS[method]
    # the quads of a geometry shader carry what the analytic anti-aliasing needs
    defines = [*(defines or []), *(["#define EDGE_QUADS"] if geometry else [])]

    def text(file: str) -> str:
        return with_defines(shader_source(file), defines)

    return compile_program(ctx, method, {
        "vertex_shader": (vertex, text(vertex)),
        "geometry_shader": (geometry, text(geometry)) if geometry else None,
        "fragment_shader": (fragment, text(fragment)),
    })


class Programs:
    """Every program the renderer draws with, compiled on first use: the mesh program per
    variant (the :data:`MESH_PROGRAM_CACHE` most recent), the outline program per method and
    its masked twin (ALPHA_MASK: the lines stop at a MASK material's holes)."""

    def __init__(self, ctx: moderngl.Context,
                 evicted: Callable[[MeshVariant], None] = lambda variant: None) -> None:
        self.ctx = ctx
        #: Told when a mesh program is dropped, so vertex arrays made for it go too.
        self._evicted = evicted
        self.outline = {method: build_outline_program(ctx, method)
                        for method in OUTLINE_SHADERS}
        self._masked: dict[str, moderngl.Program] = {}
        #: Mesh programs by variant, least recently used first.
        self._mesh: OrderedDict[MeshVariant, moderngl.Program] = OrderedDict()
        #: The lights each mesh program's light uniforms were last written with.
        self.lights_written: dict[MeshVariant, object] = {}

    def __len__(self) -> int:
        """How many mesh programs are compiled."""
        return len(self._mesh)

    def mesh(self, variant: MeshVariant) -> moderngl.Program:
        """The compiled program of ``variant``, compiling it on first use."""
        program = self._mesh.get(variant)
        if program is not None:
            self._mesh.move_to_end(variant)
            return program
        program = build_mesh_program(self.ctx, variant)
        self._mesh[variant] = program
        if len(self._mesh) > MESH_PROGRAM_CACHE:
            oldest, stale = self._mesh.popitem(last=False)
            self.lights_written.pop(oldest, None)
            self._evicted(oldest)
            stale.release()
        return program

    def mtoon_outline(self, width_map: bool, lighting_mix: bool,
                      textured: bool) -> moderngl.Program:
        """The hull program of an MToon outline (hull.vert's MTOON_OUTLINE): with the width
        texture, and with the lit colour mixed in (from the material's texture)."""
        key = f"mtoon {width_map} {lighting_mix} {textured}"
        program = self._masked.get(key)
        if program is None:
            defines = ["#define MTOON_OUTLINE"]
            if width_map:
                defines.append("#define OUTLINE_WIDTH_MAP")
            if lighting_mix:
                defines.append("#define LIGHTING_MIX")
            if width_map or (lighting_mix and textured):
                defines.append("#define MTOON_UV")
            program = self._masked[key] = build_outline_program(self.ctx, "hull", defines)
        return program

    def masked_outline(self, method: str) -> moderngl.Program:
        """The outline program of ``method`` compiled with ALPHA_MASK: it reads the uvs and
        discards where the material's texture is cut out, so lines do not run along holes."""
        program = self._masked.get(method)
        if program is None:
            program = self._masked[method] = build_outline_program(
                self.ctx, method, ["#define ALPHA_MASK"])
        return program

    def release(self) -> None:
        for program in (*self.outline.values(), *self._masked.values(), *self._mesh.values()):
            program.release()
        self._mesh.clear()
        self._masked.clear()
        self.lights_written.clear()
