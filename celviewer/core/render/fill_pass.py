"""The fill pass: the mesh's faces, one draw per material, each with its own look.

2.1 flat colours, 2.2-2.3 the ramp lookup of the lights' shade, 3.1 the texture in bands,
and the look terms beyond the article (``look_terms.py``) are the mesh program's variants
(``programs.MeshVariant``); this pass picks each material's variant from its look, writes
its uniforms and binds its ramp and texture. The per-vertex path's shade (the article's
1D texture lookup of a CPU shade) is computed here when the lights change.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import moderngl
import numpy as np

from celviewer.core.render.camera import gl_bytes
from celviewer.core.render.frame import Frame, MaterialDraw
from celviewer.core.render.look_terms import (
    LOOK_MAPS,
    MAP_UNITS,
    LookTerms,
    VertexLookBuffers,
    eye_uniform,
    look_uniforms,
)
from celviewer.core.render.materials import (
    MaterialResources,
    apply_sampler,
    material_uniforms,
    pass_order,
    ramp_texture,
)
from celviewer.core.render.mesh_gpu import MeshGpu
from celviewer.core.render.programs import (
    MeshVariant,
    Programs,
    drawn_policy,
    light_uniforms,
)
from celviewer.core.render.shadow_pass import vertex_shadows
from celviewer.core.render.uniforms import UniformValue, set_uniforms
from celviewer.core.render.vertex_domains import (
    in_domains,
    lighting_in_domains,
    vertex_domains,
)
from celviewer.core.shading.lights import (
    vertex_shade,
    vertex_shade_rgb,
    vertex_terms,
    vertex_view_terms,
)
from celviewer.core.shading.policies import vertex_lighting
from celviewer.core.shading.stops import DrawnRamp, drawn_ramp, texel_ramp
from celviewer.options import Color4, CombineMode, Settings


def own_color(look: Settings, scene: Settings) -> Color4 | None:
    """The colour a material's look gives it in place of the file's colours: its base
    colour where that is not the scene's (a look that inherits the scene's base colour keeps
    the file's colours, as the scene's base colour only colours meshes without any)."""
    color = tuple(look.shading.base_color)
    return color if color != tuple(scene.shading.base_color) else None  # type: ignore[return-value]


#: Pixels over which band edges blend in a frame anti-aliased without multisampling: the
#: smoothstep over one pixel is nearer a 16-sample picture than MSAA 4 on llvmpipe
#: (docs/benchmarks.md, "Export frames").
BAND_AA_PIXELS = 1.0


def band_softness(frame: Frame, look: Settings) -> float:
    """The width in pixels over which ``look``'s band edges blend in ``frame``."""
    own = max(float(look.shading.band_softness), 0.0)
    return max(own, BAND_AA_PIXELS) if frame.band_aa else own


def look_maps(draw: MaterialDraw, images: MaterialResources,
              limit: int) -> dict[str, moderngl.Texture]:
    """The textures a material's terms may sample, by slot: its file's, and in place of
    those the images its look names (``look_terms.LOOK_MAPS``) that could be read."""
    maps = dict(draw.part.maps)
    for slot, name in LOOK_MAPS.items():
        section, key = name.split(".")
        path = getattr(getattr(draw.look, section), key)
        if path:
            texture = images.image(path, limit)
            if texture is not None:
                maps[slot] = texture
    return maps


def fill_variant(frame: Frame, mesh: MeshGpu, draw: MaterialDraw,
                 maps: Mapping[str, object] | None = None) -> MeshVariant:
    """The mesh program one material draws with (``maps``: the textures it may sample, by
    slot; by default its file's)."""
    look, scene, source = draw.look, frame.settings, mesh.mesh.source
    material = draw.part.material
    slots = draw.part.maps if maps is None else maps
    # a face-normals picture reads no normal attribute, so no tangent either
    terms = LookTerms.of(look, frame.lights, slots, emissive=any(material.emissive),
                         tangents="in_tangent" in mesh.attributes
                         and not mesh.mesh.face_normals)
    mode = look.shading.mode
    if mode == "textured" and mesh.texture is None:
        mode = "cel"  # nothing to modulate; the app and CLI say so before this point
    vertex_color = mesh.mesh.colors is not None
    if not source.vertex_colors and (mode == "textured" or own_color(look, scene) is not None):
        vertex_color = False  # material colours spread on vertices: the factor has them
    casting = frame.shadows.lights if frame.shadows is not None else ()
    draft = frame.shadows is not None and frame.shadows.draft and vertex_shadows(mesh, draw.part)
    variant = MeshVariant.of(
        mode, per_vertex=scene.shading.lighting == "vertex", vertex_color=vertex_color,
        band_softness=band_softness(frame, look) > 0.0, packed=frame.lights,
        combine=scene.shading.combine, look=terms,
        alpha=draw.part.material.alpha_mode, alpha_texture=draw.part.alpha_texture,
        casting=casting, shadow_soft=float(scene.shadows.softness) > 0.0,
        shadow_at_vertices=draft, face_normals=mesh.mesh.face_normals,
        edge_buffers="scene" in frame.buffers and not frame.surfaces)
    return replace(variant, surfaces="write") if frame.surfaces == "write" else variant


#: The texture unit of the shadow atlas: past the ramp (0), the material's texture (1) and
#: every look map's unit (``look_terms.MAP_UNITS``).
SHADOW_UNIT = max(MAP_UNITS.values()) + 1


class FillPass:
    name = "fill"
    reads: tuple[str, ...] = ("mesh", "looks", "lights", "camera", "shadow_maps")
    #: ... and the normal and material buffers, where the scene target holds them
    writes: tuple[str, ...] = ("scene.color", "scene.depth", "scene.normal", "scene.material")

    def __init__(self, ctx: moderngl.Context, programs: Programs,
                 materials: MaterialResources) -> None:
        self.ctx = ctx
        self.programs = programs
        #: Per-material ramps, the images looks name and the white stand-in texture.
        self.materials = materials
        #: The largest texture side the GPU takes (images a look names are reduced to it).
        self.texture_limit = int(ctx.info.get("GL_MAX_TEXTURE_SIZE", 8192))
        self.ramp: moderngl.Texture | None = None
        self._ramp_uploaded: np.ndarray | None = None
        self.set_ramp(texel_ramp(np.full((16, 3), 1.0, dtype=np.float32)))

    def set_ramp(self, ramp: DrawnRamp) -> None:
        """Upload the scene's ramp; the texture is only recreated when its width changes."""
        data = ramp.rows()
        if self._ramp_uploaded is not None and np.array_equal(data, self._ramp_uploaded):
            return
        if self.ramp is None or self.ramp.width != ramp.count:
            if self.ramp is not None:
                self.ramp.release()
            self.ramp = ramp_texture(self.ctx, ramp.count)
        self.ramp.write(data.tobytes())
        self._ramp_uploaded = data

    def run(self, frame: Frame) -> None:
        mesh = frame.mesh
        if mesh is None:
            return
        ctx, scene = self.ctx, frame.settings
        self.set_ramp(drawn_ramp(scene.ramp))
        mesh.sync_normals(int(scene.smoothing.normals))
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        view_projection = gl_bytes(frame.camera.view_projection)
        with_buffers = frame.buffers.get("scene")
        if with_buffers is not None:  # the normal and material buffers too
            with_buffers.use()
        by_part = {id(draw.part): draw for draw in frame.looks}
        for part in pass_order([draw.part for draw in frame.looks], frame.camera.eye):
            # keeping surfaces draws what a relight relights; a relit frame draws the rest
            blended = part.material.alpha_mode == "BLEND"
            if (frame.surfaces == "write" and blended) or (frame.surfaces == "read"
                                                             and not blended):
                continue
            self._draw(frame, mesh, by_part[id(part)], view_projection)
        ctx.disable(moderngl.CULL_FACE | moderngl.DEPTH_TEST)
        if with_buffers is not None:
            frame.target("scene").use()

    def _draw(self, frame: Frame, mesh: MeshGpu, draw: MaterialDraw,
              view_projection: bytes) -> None:
        ctx, part = self.ctx, draw.part
        maps = look_maps(draw, self.materials, self.texture_limit)
        variant = fill_variant(frame, mesh, draw, maps)
        program = self.bind(frame, mesh, draw, variant, maps, view_projection)
        vao = mesh.vertex_array(ctx, variant, program)
        if part.material.double_sided:
            ctx.disable(moderngl.CULL_FACE)
        else:
            ctx.enable(moderngl.CULL_FACE)
            ctx.cull_face = "back"
        blend = part.material.alpha_mode == "BLEND"
        target = frame.target("scene")
        if blend:
            ctx.enable(moderngl.BLEND)
            # alpha: what covers the pixel adds up (an exported PNG stays opaque over it)
            ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA,  # type: ignore[assignment]
                              moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)  # (stubs: 2 factors)
            # MToon's transparentWithZWrite writes depth, so its own far faces are hidden
            target.depth_mask = part.material.z_write
        if len(mesh.passes) == 1:
            vao.render(moderngl.TRIANGLES)
        elif part.count:
            vao.render(moderngl.TRIANGLES, vertices=3 * part.count, first=3 * part.first)
        if blend:
            ctx.disable(moderngl.BLEND)
            target.depth_mask = True

    def bind(self, frame: Frame, mesh: MeshGpu, draw: MaterialDraw, variant: MeshVariant,
             maps: Mapping[str, moderngl.Texture], view_projection: bytes) -> moderngl.Program:
        """The program of ``variant`` with one material's uniforms written and its ramp,
        texture and maps bound: what a draw of that material reads (the fill's, and a
        relight's of its kept surfaces: ``relight.py``)."""
        look, part = draw.look, draw.part
        program = self.programs.mesh(variant)
        self._sync_lights(frame, mesh, variant, program)
        ramp = self._ramp_of(look, frame.settings)
        color = own_color(look, frame.settings)
        values: dict[str, UniformValue] = {"u_view_projection": view_projection,
                        "u_base_color": tuple(look.shading.base_color),
                        "u_band_softness": band_softness(frame, look),
                        "u_ramp_size": int(ramp.width), "u_ramp": 0, "u_texture": 1,
                        **material_uniforms(part.material, mesh.mesh.source.vertex_colors,
                                            color)}
        if variant.lit or variant.look.emissive:
            values.update(look_uniforms(look, part.material.emissive,
                                        part.material.normal_scale, frame.time))
        if variant.look.view_terms:
            values["u_eye"] = eye_uniform(frame.settings, frame.camera.eye)
        if variant.edge_buffers:
            values["u_view"] = gl_bytes(frame.camera.view)
        if variant.edge_buffers or variant.surfaces:
            values["u_material_id"] = float(frame.looks.index(draw) + 1)
        if variant.cast_lights and frame.shadows is not None:
            shadows = frame.settings.shadows
            values.update({"u_shadow_atlas": SHADOW_UNIT, "u_shadow_bias": float(shadows.bias),
                           "u_shadow_softness": float(shadows.softness),
                           "u_shadow_receive": float(look.shadows.receive)})
            frame.shadows.atlas.use(SHADOW_UNIT)
        set_uniforms(program, values)
        ramp.use(0)
        if variant.textured or variant.alpha_texture:
            if part.texture is not None:
                apply_sampler(part.texture, part.material)
            (part.texture or self.materials.white()).use(1)
        for slot in variant.look.maps():
            texture = maps[slot]
            if slot != "matcap":  # the matcap is sampled by the normal, inside its disc
                apply_sampler(texture, part.material)
            texture.use(MAP_UNITS[slot])
        return program

    def _ramp_of(self, look: Settings, scene: Settings) -> moderngl.Texture:
        """The scene's ramp texture, or the material's own where its look has another ramp."""
        assert self.ramp is not None
        if look.ramp is scene.ramp or look.ramp == scene.ramp:
            return self.ramp
        return self.materials.ramp(drawn_ramp(look.ramp))

    def _sync_lights(self, frame: Frame, mesh: MeshGpu, variant: MeshVariant,
                     program: moderngl.Program) -> None:
        """The lights' share of a draw: per vertex, the shade buffers (recomputed when the
        lights change); the program's light and shadow uniforms (rewritten when they do)."""
        maps = frame.shadows
        if variant.per_vertex:
            policy = drawn_policy(frame.settings.shading.combine, frame.lights)
            if policy in ("merged", "key") or variant.cast_lights:
                sync_vertex_lighting(self.ctx, mesh, frame, variant, policy)
            elif not variant.look.light_colors:
                sync_vertex_shade(mesh, frame)
            sync_vertex_look(self.ctx, mesh, frame, variant.look,
                             shade_rgb=not (policy in ("merged", "key") or variant.cast_lights))
        written = (frame.lights_key, (maps.key, maps.draft) if maps is not None else None)
        if variant.lit and (not variant.per_vertex or variant.cast_lights) and \
                self.programs.lights_written.get(variant) != written:
            casting = maps.lights if maps is not None and variant.cast_lights else ()
            tiles = maps.tiles if maps is not None and variant.cast_lights else ()
            values: dict[str, UniformValue] = {
                **light_uniforms(frame.lights, variant.look.light_colors, casting, tiles)}
            if casting and maps is not None:
                values.update(maps.uniforms)
            set_uniforms(program, values)
            self.programs.lights_written[variant] = written

    def release(self) -> None:
        if self.ramp is not None:
            self.ramp.release()
            self.ramp = None


def sync_vertex_shade(mesh: MeshGpu, frame: Frame) -> None:
    """Per-vertex path: one float per vertex, recomputed only when the lights change."""
    settings, packed = frame.settings, frame.lights
    domain_key, domains = vertex_domains(mesh, frame)  # each vertex its material's
    key = (frame.lights_key, settings.shading.combine, mesh.normal_steps, domain_key)
    if key == mesh.shade_key:
        return
    normals = mesh.mesh.normals if mesh.normals is None else mesh.normals
    if packed.positional_count and mesh.vertex_terms is None:
        mesh.vertex_terms = vertex_terms(mesh.mesh.positions, normals)
    shade = in_domains(lambda domain: vertex_shade(
        mesh.mesh.positions, normals, packed, settings.shading.combine, mesh.vertex_terms,
        domain), domains)
    mesh.shade_buffer.write(shade.tobytes())
    mesh.shade_key = key


def sync_vertex_lighting(ctx: moderngl.Context, mesh: MeshGpu, frame: Frame,
                         variant: MeshVariant, policy: CombineMode) -> None:
    """Per-vertex path with a policy of one band or casting lights: the buffers
    ``policies.vertex_lighting`` fills (``in_shade``, ``in_shade_rgb``, ``in_light_values``),
    recomputed when the lights, the policy or the casting lights change."""
    casting = frame.shadows.lights if frame.shadows is not None and variant.cast_lights else ()
    domain_key, domains = vertex_domains(mesh, frame)  # each vertex its material's
    key = ("policy", frame.lights_key, policy, casting, mesh.normal_steps, domain_key)
    if mesh.look is None:
        mesh.look = VertexLookBuffers(ctx, len(mesh.mesh.positions))
    look = mesh.look
    if variant.look.light_colors:
        mesh.attributes["in_shade_rgb"] = (look.buffer("shade_rgb"), "3f")
    if casting:
        mesh.attributes["in_light_values"] = (look.buffer("light_values"), "4f")
    if key == mesh.shade_key:
        return
    normals = mesh.mesh.normals if mesh.normals is None else mesh.normals
    if frame.lights.positional_count and mesh.vertex_terms is None:
        mesh.vertex_terms = vertex_terms(mesh.mesh.positions, normals)
    lighting = lighting_in_domains(lambda domain: vertex_lighting(
        mesh.mesh.positions, normals, frame.lights, policy, casting, mesh.vertex_terms,
        domain), domains)
    if lighting.shade is not None:
        mesh.shade_buffer.write(np.ascontiguousarray(lighting.shade, dtype="f4").tobytes())
    if lighting.rgb is not None:
        look.buffer("shade_rgb").write(np.ascontiguousarray(lighting.rgb, dtype="f4").tobytes())
        look.shade_key = None  # no longer the coloured max/sum of sync_vertex_look
    if lighting.cast is not None:
        look.buffer("light_values").write(np.ascontiguousarray(lighting.cast, dtype="f4")
                                          .tobytes())
    mesh.shade_key = key


def sync_vertex_look(ctx: moderngl.Context, mesh: MeshGpu, frame: Frame,
                     terms: LookTerms, shade_rgb: bool = True) -> None:
    """Per-vertex path with look terms: the shade per channel (coloured lights, where
    ``shade_rgb``: else sync_vertex_lighting wrote it) and the view terms (highlight, rim) in
    buffers of ``mesh``, recomputed when the lights or the camera change, and named among
    its attributes."""
    if not ((terms.light_colors and shade_rgb) or terms.view_terms):
        return
    settings, packed, eye = frame.settings, frame.lights, frame.camera.eye
    positions, normals = mesh.mesh.positions, mesh.mesh.normals
    if mesh.look is None:
        mesh.look = VertexLookBuffers(ctx, len(positions))
    look = mesh.look
    if packed.positional_count and mesh.vertex_terms is None:
        mesh.vertex_terms = vertex_terms(positions, normals)
    if terms.light_colors and shade_rgb:
        target = look.buffer("shade_rgb")
        mesh.attributes["in_shade_rgb"] = (target, "3f")
        domain_key, domains = vertex_domains(mesh, frame)
        shade_key = (frame.lights_key, settings.shading.combine, domain_key)
        if shade_key != look.shade_key:
            shade = in_domains(lambda domain: vertex_shade_rgb(
                positions, normals, packed, settings.shading.combine, mesh.vertex_terms,
                domain), domains)
            target.write(shade.tobytes())
            look.shade_key = shade_key
    if terms.view_terms:
        target = look.buffer("view_terms")
        mesh.attributes["in_view_terms"] = (target, "2f")
        orthographic = settings.camera.projection == "orthographic"
        view_key = (frame.lights_key, tuple(eye), tuple(settings.camera.target), orthographic)
        if view_key != look.view_key:
            toward = eye - np.asarray(settings.camera.target) if orthographic else eye
            values = vertex_view_terms(positions, normals, packed, toward, orthographic,
                                       mesh.vertex_terms)
            target.write(values.tobytes())
            look.view_key = view_key
