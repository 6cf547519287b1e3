"""The page's cel shader, made at export time from celviewer's own GLSL: each material's mesh
program is the variant the renderer compiles for its look (``programs.MeshVariant``, its
vertex and fragment shader text from ``shaders/`` with their ``#include``s), written for
WebGL 2 (GLSL ES 3.00: ``#version`` and precision lines), with the uniforms the fill pass
gives it. So a change to the GLSL (lighting.glsl, look.glsl, mtoon.glsl, mesh.frag ...)
changes the page: there is no second copy of the shading to keep in step.

What the page cannot give the program is compiled out as the renderer would without it: the
look maps but those it binds (``threejs_look.PAGE_MAPS``), cast shadows, per-vertex lighting.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from celviewer.core.render.fill_pass import own_color
from celviewer.core.render.look_terms import LookTerms, look_uniforms
from celviewer.core.render.materials import material_uniforms
from celviewer.core.render.programs import MeshVariant, light_uniforms, mesh_shader_sources
from celviewer.core.shading.lights import pack_lights
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.core.meshdata import Material, RenderMesh

#: What replaces desktop GLSL's version line: three.js's RawShaderMaterial (GLSL3) puts
#: ``#version 300 es`` first; ES has no default float precision in a fragment shader.
ES_PREAMBLE = ("precision highp float;\nprecision highp int;\nprecision highp sampler2D;")


def es_source(source: str) -> str:
    """A desktop shader's text (``#version 330 core`` first) as GLSL ES 3.00's, without its
    version line (three.js writes it)."""
    version, _, rest = source.partition("\n")
    if not version.startswith("#version"):
        raise ValueError("a shader starts with its #version line")
    return f"{ES_PREAMBLE}\n{rest}"


def page_variant(settings: Settings, look: Settings, material: Material, mesh: RenderMesh,
                 mode: str, vertex_color: bool, softness: float, textured: bool,
                 maps: tuple[str, ...] = ()) -> MeshVariant:
    """The mesh program the renderer draws this material with, as the page can run it (the
    look maps of ``maps``' slots alone, no shadows, lit per pixel)."""
    packed = pack_lights(settings.lights)
    terms = LookTerms.of(look, packed, maps, emissive=any(material.emissive), tangents=False)
    return MeshVariant.of(mode, per_vertex=False, vertex_color=vertex_color,
                          band_softness=softness > 0.0, packed=packed,
                          combine=settings.shading.combine, look=terms,
                          alpha=material.alpha_mode,
                          alpha_texture=textured and material.alpha_mode != "OPAQUE",
                          face_normals=bool(mesh.face_normals))


def page_uniforms(settings: Settings, look: Settings, material: Material, mesh: RenderMesh,
                  variant: MeshVariant, softness: float, eye: Any, ramp_size: int
                  ) -> dict[str, Any]:
    """The fill pass's uniforms of this material's program but the samplers (the page binds
    its textures by name: u_ramp, u_texture) and the camera's (the page's own)."""
    values: dict[str, Any] = {
        "u_base_color": tuple(look.shading.base_color), "u_band_softness": float(softness),
        "u_ramp_size": int(ramp_size),
        **material_uniforms(material, mesh.source.vertex_colors, own_color(look, settings))}
    if variant.lit or variant.look.emissive:
        values.update(look_uniforms(look, material.emissive, material.normal_scale, 0.0))
    if variant.look.view_terms:
        from celviewer.core.render.look_terms import eye_uniform

        values["u_eye"] = eye_uniform(settings, eye)
    values.update(light_uniforms(pack_lights(settings.lights), variant.look.light_colors))
    found: dict[str, Any] = {}
    for name, value in values.items():
        if name.endswith("_map"):
            continue  # a sampler's unit: the page binds its textures by name
        array = np.asarray(value, dtype=np.float64)
        found[name] = float(array) if array.ndim == 0 else [float(v) for v in array.ravel()]
    return found


def page_program(variant: MeshVariant) -> dict[str, str]:
    """The variant's vertex and fragment shader text for the page."""
    vertex, fragment = mesh_shader_sources(variant)
    return {"vertex": es_source(vertex), "fragment": es_source(fragment)}
