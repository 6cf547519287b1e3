"""The shadow pass (issue 24): the casting lights' shadow maps, drawn into one depth atlas
only when the mesh drawn, a casting light or a shadow setting changes.

Lights are fixed to the world, so an orbit redraws no map; a turntable that turns its lights
with the camera changes them every frame, and they are redrawn every frame. Each mesh the
frame may draw (the full mesh, a simplified copy) keeps its own maps, so the surfaces a
moving frame draws are the ones that cast on it (no acne from a caster finer than the
receiver) and going back to the full mesh redraws nothing.

A moving frame (``Frame.moving``: a drag) whose light moved draws a draft instead: a map of
:data:`DRAFT_MAP_SIZE` texels, kept beside the whole maps, that the fill looks up at the
vertices (``shaders/cast_lights.glsl``). A light drag redraws its map every frame, and on
llvmpipe a 2048-texel map and a lookup per pixel cost more than the frame without shadows
(docs/benchmarks.md); the still frame after the drag draws the whole map again, so the
picture a drag ends on is the one a render of those settings gives. A moving frame whose
lights did not move (an orbit) uses the whole maps, as a still one does.

Which lights cast: with ``shadows.enabled``, each light whose ``shadow`` is on, the first
:data:`~celviewer.options.MAX_SHADOW_LIGHTS` of them; a positional light that reaches no part
of the mesh casts nothing (it lights nothing it could shadow). Where each map looks from and
where it lies in the atlas: ``shadow_maps.py``.
"""

from __future__ import annotations

import moderngl
import numpy as np

from celviewer.core.render.frame import Frame
from celviewer.core.render.glsl import compile_program, shader_source, with_defines
from celviewer.core.render.materials import MaterialPass, material_uniforms
from celviewer.core.render.mesh_gpu import MeshGpu
from celviewer.core.render.shader_constants import CUBE_FACES
from celviewer.core.render.shadow_maps import (
    AtlasLayout,
    LightShadow,
    ShadowMaps,
    atlas_layout,
    atlas_matrix,
    light_shadows,
    mesh_bounds,
    tile_rect,
)
from celviewer.core.render.uniforms import UniformValue, set_uniforms
from celviewer.core.shading.lights import PackedLights
from celviewer.options import MAX_SHADOW_LIGHTS, Settings

SHADOW_SHADERS = ("shadow_depth.vert", "shadow_depth.frag")
#: Tiles the shaders' arrays hold (``MAX_SHADOW_TILES`` in GLSL).
MAX_TILES = MAX_SHADOW_LIGHTS * CUBE_FACES
#: A draft map's side (a cube's faces: half of it), or the whole map's where that is smaller.
DRAFT_MAP_SIZE = 256
#: A draft is looked up at the vertices of a material whose faces' longest edges are at most
#: this share of the mesh's bounding radius; a material with larger faces (a floor of a few
#: triangles) looks it up per pixel, or a shadow falling inside a face would be lost.
FINE_EDGE = 1.0 / 16.0


def requested_casters(settings: Settings, packed: PackedLights) -> list[int]:
    """The packed lights asked to cast: none with shadows off, else those whose shadow is
    on, the first ``MAX_SHADOW_LIGHTS``."""
    if not settings.shadows.enabled or not len(packed.shadows):
        return []
    return [int(k) for k in np.flatnonzero(packed.shadows)[:MAX_SHADOW_LIGHTS]]


def shadow_key(settings: Settings, packed: PackedLights, casters: list[int]) -> object:
    """Equal for frames whose maps are the same: the casting lights' kinds and places, the
    map size."""
    return (int(settings.shadows.map_size),
            tuple((tuple(float(v) for v in packed.vectors[k]), float(packed.params[k][0]))
                  for k in casters))


class ShadowPass:
    name = "shadows"
    reads: tuple[str, ...] = ("mesh", "lights")
    writes: tuple[str, ...] = ("shadow_maps",)

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.largest = int(ctx.info.get("GL_MAX_TEXTURE_SIZE", 8192))
        self._programs: dict[bool, moderngl.Program] = {}
        #: How many times maps were drawn (tests and the bench count them).
        self.draws = 0
        #: Said once each: more casting lights than the shaders hold.
        self.warnings: list[str] = []

    def run(self, frame: Frame) -> None:
        mesh = frame.mesh
        frame.shadows = None
        if mesh is None:
            return
        casters = requested_casters(frame.settings, frame.lights)
        if not casters:
            return
        if int(np.count_nonzero(frame.lights.shadows)) > MAX_SHADOW_LIGHTS and frame.settings \
                .shadows.enabled and not self.warnings:
            self.warnings.append(f"only the first {MAX_SHADOW_LIGHTS} lights cast shadows")
        key = shadow_key(frame.settings, frame.lights, casters)
        size = int(frame.settings.shadows.map_size)
        maps = mesh.shadows
        draft = frame.moving and not (maps is not None and maps.key == key)
        if draft:
            maps, size = mesh.draft_shadows, min(size, DRAFT_MAP_SIZE)
        if maps is None or maps.key != key:
            if mesh.bounds is None:
                mesh.bounds = mesh_bounds(mesh.mesh.positions)
            shadows = light_shadows(frame.lights.vectors, frame.lights.params, casters,
                                    mesh.bounds, size)
            if not shadows:  # no casting light reaches the mesh: nothing to draw
                return
            maps = self._draw(mesh, shadows, draft)
            maps.key = key
        frame.shadows = maps

    def _draw(self, mesh: MeshGpu, shadows: list[LightShadow], draft: bool) -> ShadowMaps:
        layout = atlas_layout(shadows, self.largest)
        maps = mesh.draft_shadows if draft else mesh.shadows
        if maps is None or maps.atlas.size != layout.size:
            if maps is not None:
                maps.release()
            atlas = self.ctx.depth_texture(layout.size)
            atlas.repeat_x = atlas.repeat_y = False
            atlas.filter = (moderngl.LINEAR, moderngl.LINEAR)
            atlas.compare_func = "<="
            maps = ShadowMaps(atlas, self.ctx.framebuffer(depth_attachment=atlas), (), (), {},
                              draft=draft)
            if draft:
                mesh.draft_shadows = maps
            else:
                mesh.shadows = maps
        maps.lights = tuple(shadow.light for shadow in shadows)
        maps.tiles, maps.uniforms = _tile_uniforms(shadows, layout)
        self._render(mesh, maps, shadows, layout)
        self.draws += 1
        return maps

    def _render(self, mesh: MeshGpu, maps: ShadowMaps, shadows: list[LightShadow],
                layout: AtlasLayout) -> None:
        ctx = self.ctx
        previous = ctx.fbo
        maps.framebuffer.use()
        maps.framebuffer.clear(depth=1.0)
        ctx.enable(moderngl.DEPTH_TEST)
        # open meshes and thin sheets cast from both sides; a closed mesh's surface nearest a
        # light faces it, so a draft draws only the faces toward the light (every view is a
        # look_at, never mirrored: counter-clockwise faces face the light)
        if maps.draft and _closed(mesh):
            ctx.enable(moderngl.CULL_FACE)
        else:
            ctx.disable(moderngl.CULL_FACE)
        ctx.depth_func = "<"
        masked = [part for part in mesh.passes if part.material.alpha_mode == "MASK"
                  and part.texture is not None and "in_uv" in mesh.attributes]
        for shadow, tiles in zip(shadows, layout.tiles, strict=True):
            for view, tile in zip(shadow.views, tiles, strict=True):
                maps.framebuffer.viewport = (tile.x, tile.y, tile.size, tile.size)
                matrix = np.ascontiguousarray(view.view_projection.T, dtype="f4").tobytes()
                self._draw_casters(mesh, matrix, masked)
        ctx.disable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.CULL_FACE)
        if previous is not None:  # the window's framebuffer stays bound as it was
            previous.use()

    def _draw_casters(self, mesh: MeshGpu, matrix: bytes, masked: list[MaterialPass]) -> None:
        plain = self._program(False)
        set_uniforms(plain, {"u_light_view_projection": matrix})
        vao = mesh.program_array(self.ctx, "shadow", plain)
        if not masked:
            vao.render(moderngl.TRIANGLES)
            return
        cut = self._program(True)
        set_uniforms(cut, {"u_light_view_projection": matrix, "u_texture": 0})
        cut_vao = mesh.program_array(self.ctx, "shadow_masked", cut)
        for part in mesh.passes:
            if not part.count:
                continue
            if part in masked:
                assert part.texture is not None
                set_uniforms(cut, material_uniforms(part.material))
                part.texture.use(0)
                cut_vao.render(moderngl.TRIANGLES, vertices=3 * part.count, first=3 * part.first)
            else:
                vao.render(moderngl.TRIANGLES, vertices=3 * part.count, first=3 * part.first)

    def _program(self, masked: bool) -> moderngl.Program:
        program = self._programs.get(masked)
        if program is None:
            defines = ["#define ALPHA_MASK"] if masked else []
            vertex, fragment = (with_defines(shader_source(name), defines)
                                for name in SHADOW_SHADERS)
            program = self._programs[masked] = compile_program(
                self.ctx, "shadow", {"vertex_shader": (SHADOW_SHADERS[0], vertex),
                                     "geometry_shader": None,
                                     "fragment_shader": (SHADOW_SHADERS[1], fragment)})
        return program

    def release(self) -> None:
        for program in self._programs.values():
            program.release()
        self._programs.clear()


def vertex_shadows(mesh: MeshGpu, part: MaterialPass) -> bool:
    """Whether a draft may be looked up at ``part``'s vertices (see :data:`FINE_EDGE`)."""
    fine = mesh.fine_parts.get(part.first)
    if fine is None:
        if mesh.bounds is None:
            mesh.bounds = mesh_bounds(mesh.mesh.positions)
        corners = mesh.mesh.positions[mesh.mesh.faces[part.first:part.first + part.count]]
        longest = max(float(np.einsum("ij,ij->i", edge, edge).max(initial=0.0))
                      for edge in (corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 1],
                                   corners[:, 0] - corners[:, 2]))
        fine = mesh.fine_parts[part.first] = longest <= (FINE_EDGE * mesh.bounds.radius) ** 2
    return fine


def _closed(mesh: MeshGpu) -> bool:
    """Every face of the mesh has a neighbour of the same winding on each edge."""
    if mesh.closed is None:
        mesh.closed = not bool((mesh.mesh.neighbours < 0).any())
    return mesh.closed


def _tile_uniforms(shadows: list[LightShadow], layout: AtlasLayout) \
        -> tuple[tuple[tuple[int, int], ...], dict[str, UniformValue]]:
    """Each light's (first tile, tiles) and the tiles' uniforms, padded to ``MAX_TILES``."""
    matrices = np.tile(np.identity(4, dtype="f4"), (MAX_TILES, 1, 1))
    rects = np.zeros((MAX_TILES, 4), dtype="f4")
    texels = np.zeros((MAX_TILES, 2), dtype="f4")
    ranges, first = [], 0
    for shadow, tiles in zip(shadows, layout.tiles, strict=True):
        ranges.append((first, len(tiles)))
        for view, tile in zip(shadow.views, tiles, strict=True):
            matrices[first] = atlas_matrix(view, tile, layout.size).T  # column-major
            rects[first] = tile_rect(tile, layout.size)
            # the tiles shrink where the atlas would be too large: their texels grow
            texels[first] = (view.texel * shadow.size / tile.size,
                             1.0 if view.perspective else 0.0)
            first += 1
    step = (1.0 / layout.size[0], 1.0 / layout.size[1])
    return tuple(ranges), {"u_shadow_matrix": matrices.tobytes(), "u_shadow_rect": rects,
                           "u_shadow_texel": texels, "u_shadow_step": step}
