"""A light drag relit from kept surfaces: one full-screen pass a frame in place of the fill.

While a light is dragged only the lights change; the surfaces seen do not. So at the drag's
start :meth:`Relighter.keep` draws the fill once with each material's ``SURFACES_WRITE``
variant of the mesh program (``shaders/mesh.frag``): beside the colour it keeps, per pixel,
the normal the lighting uses (after the normal map, turned toward the camera), the position
and window depth, the base colour before lighting (texture x factor x vertex colour, after
the alpha test) and the material's index. Each later frame is the plan
:meth:`Relighter.plan` makes: clear, :class:`RelightPass` (per material, over the box of its
kept pixels, a full-screen pass of that material's ``SURFACES_READ`` variant: the same
``mesh.frag`` lighting code with the same uniforms, the surface read from the buffers in
place of the varyings), then the fill of the blended materials alone, drawn forward and
tested against the kept depth, since a pixel holds one kept surface and blending needs all.

What a relight does not reproduce, the caller draws forward, whole (:func:`refusal` says
why): flat colours (nothing to relight), per-vertex lighting (the CPU's shade at the
vertices), casting lights (the shadow maps move with the light), maps the lighting samples
at the uvs (shade, shift, rim and emissive maps, the UV animation), multisampling, and the
screen-space outline's buffers. Band edges and soft highlight or rim edges take a screen
derivative: at a surface's border the relight takes it across the neighbouring pixel's
surface, where the fill took the triangle's extrapolation, so a few border pixels differ by
part of a blend (``tests/core/render/test_relight.py`` states the tolerance).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from celviewer.core.render.camera import gl_bytes
from celviewer.core.render.fill_pass import SHADOW_UNIT, FillPass, fill_variant, look_maps
from celviewer.core.render.frame import Frame, FramePlan, RenderPass, check_plan
from celviewer.core.render.shadow_pass import requested_casters
from celviewer.core.render.targets import ClearPass, park_framebuffer
from celviewer.core.render.uniforms import set_uniforms
from celviewer.core.shading.stops import drawn_ramp

if TYPE_CHECKING:
    from celviewer.core.render.programs import MeshVariant

#: The side of the square tiles a material's relight covers, in pixels: the tiles holding
#: any of its kept pixels (a material's bounding box held 2-10 times its pixels on Flight
#: Helmet, each discarded pixel a texel fetch).
TILE = 16
#: The kept buffers' texture units, past every unit a mesh program samples.
KEPT_UNITS = {"u_kept_position": SHADOW_UNIT + 1, "u_kept_normal": SHADOW_UNIT + 2,
              "u_kept_albedo": SHADOW_UNIT + 3}


@dataclass
class KeptSurfaces:
    """The surfaces a frame kept (``SURFACES_WRITE``), and the frame they were kept for."""

    size: tuple[int, int]
    #: What the surfaces were drawn from, the caller's (everything but the lights).
    key: object
    #: The mesh drawn (``Renderer.render``'s ``reduced``).
    reduced: int
    framebuffer: moderngl.Framebuffer
    #: position (xyz, window depth), normal (xyz, material index + 1), albedo (rgb, alpha).
    textures: dict[str, moderngl.Texture]
    resources: list[moderngl.Texture | moderngl.Renderbuffer]
    #: Material index + 1 -> the lower-left corners of the tiles holding its kept pixels,
    #: (N, 2) float32 pixels, as a buffer of instances.
    tiles: dict[int, moderngl.Buffer] = field(default_factory=dict)
    counts: dict[int, int] = field(default_factory=dict)

    def set_tiles(self, ctx: moderngl.Context, material_index: np.ndarray) -> None:
        """The tiles of each material from the kept material index, (height, width)."""
        self.release_tiles()
        height, width = material_index.shape
        rows, columns = -(-height // TILE), -(-width // TILE)
        padded = np.zeros((rows * TILE, columns * TILE), dtype=np.float32)
        padded[:height, :width] = material_index
        blocks = padded.reshape(rows, TILE, columns, TILE).transpose(0, 2, 1, 3) \
            .reshape(rows, columns, TILE * TILE)
        for material in np.unique(blocks):
            if material <= 0.0:
                continue
            row, column = np.nonzero((blocks == material).any(axis=2))
            corners = np.column_stack([column, row]).astype(np.float32) * TILE
            self.tiles[int(material)] = ctx.buffer(corners.tobytes())
            self.counts[int(material)] = len(corners)

    def release_tiles(self) -> None:
        for buffer in self.tiles.values():
            buffer.release()
        # new tables, not emptied ones: the relight's vertex arrays are made for the old
        self.tiles, self.counts = {}, {}

    def release(self) -> None:
        self.release_tiles()
        self.framebuffer.release()
        for resource in self.resources:
            resource.release()


def refusal(frame: Frame, fill: FillPass) -> str | None:
    """Why ``frame`` cannot be relit from kept surfaces, or None where it can."""
    mesh = frame.mesh
    if mesh is None:
        return "nothing drawn"
    if frame.settings.outline.method == "screen":
        return "the screen-space outline reads the fill's own buffers"
    if requested_casters(frame.settings, frame.lights):
        return "a light casts shadows"
    for draw in frame.looks:
        if draw.part.material.alpha_mode == "BLEND":
            continue  # drawn forward over the relit surfaces
        variant = fill_variant(frame, mesh, draw,
                               look_maps(draw, fill.materials, fill.texture_limit))
        reason = _variant_refusal(variant)
        if reason is not None:
            return f"material {draw.part.material.name!r}: {reason}"
    return None


def _variant_refusal(variant: MeshVariant) -> str | None:
    if not variant.lit:
        return "flat colours do not change with the lights"
    if variant.per_vertex:
        return "lit at the vertices"
    if variant.cast_lights:
        return "a light casts shadows"
    look = variant.look
    if look.shade_map or look.shift_map or look.rim_map or look.emissive_map \
            or look.uv_animation:
        return "its lighting samples a map at the uvs"
    return None


class RelightPass:
    """Each kept material lit again by the frame's lights, over the box of its pixels."""

    name = "relight"
    reads: tuple[str, ...] = ("looks", "lights", "camera")
    writes: tuple[str, ...] = ("scene.color", "scene.depth")

    def __init__(self, ctx: moderngl.Context, fill: FillPass) -> None:
        self.ctx = ctx
        self.fill = fill
        self.kept: KeptSurfaces | None = None
        #: (program, material) -> its tiles' vertex array, for the kept surfaces' tiles.
        self._vaos: dict[tuple[int, int], moderngl.VertexArray] = {}
        self._vaos_for: object = None
        #: Each material's relit variant and maps, for ``variants_for`` (the kept surfaces'
        #: view and the lights): a drag's frame computes them once.
        self._variants: dict[int, tuple[MeshVariant, dict[str, moderngl.Texture]]] = {}
        self.variants_for: object = None
        #: Material passes drawn (tests: a light drag relights instead of filling).
        self.passes_drawn = 0

    def run(self, frame: Frame) -> None:
        kept, mesh = self.kept, frame.mesh
        assert kept is not None and mesh is not None
        ctx = self.ctx
        if self._vaos_for is not kept.tiles:
            self.release()
            self._vaos_for = kept.tiles
        self.fill.set_ramp(drawn_ramp(frame.settings.ramp))
        target = frame.target("scene")
        target.use()
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        for name, unit in KEPT_UNITS.items():
            kept.textures[name].use(unit)
        view_projection = gl_bytes(frame.camera.view_projection)
        for index, draw in enumerate(frame.looks):
            tiles = kept.tiles.get(index + 1)
            if tiles is None or draw.part.material.alpha_mode == "BLEND":
                continue
            found = self._variants.get(index)
            if found is None:
                maps = look_maps(draw, self.fill.materials, self.fill.texture_limit)
                found = self._variants[index] = (fill_variant(frame, mesh, draw, maps).relit(),
                                                 maps)
            variant, maps = found
            program = self.fill.bind(frame, mesh, draw, variant, maps, view_projection)
            set_uniforms(program, {**KEPT_UNITS, "u_tile": float(TILE),
                                   "u_frame_size": (float(frame.width), float(frame.height))})
            vao = self._vaos.get((program.glo, index))
            if vao is None:
                vao = self._vaos[program.glo, index] = ctx.vertex_array(
                    program, [(tiles, "2f/i", "in_tile")])
            vao.render(moderngl.TRIANGLES, vertices=6, instances=kept.counts[index + 1])
            self.passes_drawn += 1
        ctx.disable(moderngl.DEPTH_TEST)

    def forget_variants(self, lights: object = None) -> None:
        """The variants are computed again (for ``lights``: new kept surfaces or lights)."""
        self._variants, self.variants_for = {}, lights

    def release(self) -> None:
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        self._vaos_for = None


class KeepPass:
    """The kept buffers cleared (material 0: nothing drawn) before the fill keeps into them."""

    name = "keep"
    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ("scene.color", "scene.depth")

    def run(self, frame: Frame) -> None:
        ClearPass("scene").run(frame)
        kept = frame.target("kept")
        kept.use()
        kept.depth_mask = False
        try:
            kept.clear(0.0, 0.0, 0.0, 0.0)
        finally:
            kept.depth_mask = True
        frame.target("scene").use()


class Relighter:
    """Keeps a frame's surfaces and relights them (the renderer's light-drag frames)."""

    def __init__(self, ctx: moderngl.Context, fill: FillPass,
                 shadows: RenderPass) -> None:
        self.ctx = ctx
        self.fill = fill
        self.relight = RelightPass(ctx, fill)
        self.kept: KeptSurfaces | None = None
        self._kept_only: moderngl.Framebuffer | None = None
        self._refusal: str | None = None
        self._keep_plan = FramePlan([shadows, KeepPass(), fill], {"scene": "output"})
        self._relight_plan = FramePlan([shadows, ClearPass("scene"), self.relight, fill],
                                       {"scene": "output"})
        check_plan(self._keep_plan)
        check_plan(self._relight_plan)

    def keep(self, frame: Frame, key: object, reduced: int) -> KeptSurfaces | str:
        """Draw ``frame``'s fill keeping its surfaces (the frame's colour too, in buffers of
        its own); the kept surfaces, or why the frame cannot be relit."""
        reason = refusal(frame, self.fill)
        if reason is not None:
            return reason
        self.relight.forget_variants()
        kept = self._buffers(frame.size, key, reduced)
        assert self._kept_only is not None
        frame.surfaces = "write"
        frame.targets.update({"output": kept.framebuffer, "scene": kept.framebuffer,
                              "kept": self._kept_only})
        for render_pass in self._keep_plan.passes:
            render_pass.run(frame)
        normal = np.frombuffer(kept.textures["u_kept_normal"].read(), dtype=np.float32)
        kept.set_tiles(self.ctx, normal.reshape(frame.height, frame.width, 4)[..., 3])
        return kept

    def draw(self, target: moderngl.Framebuffer, frame: Frame) -> str | None:
        """Draw ``frame`` into ``target`` from the kept surfaces; None, or why it cannot be
        (the caller then draws it forward)."""
        kept = self.kept
        if kept is None or kept.size != frame.size:
            return "no surfaces kept at this size"
        # only the lights change between frames of one kept view
        for_lights = (kept.key, kept.reduced, frame.lights_key)
        if self.relight.variants_for != for_lights:
            self._refusal = refusal(frame, self.fill)
            self.relight.forget_variants(for_lights)
        if self._refusal is not None:
            return self._refusal
        frame.surfaces = "read"
        frame.targets.update({"output": target, "scene": target})
        self.relight.kept = kept
        try:
            for render_pass in self._relight_plan.passes:
                render_pass.run(frame)
        finally:
            self.relight.kept = None
        return None

    def _buffers(self, size: tuple[int, int], key: object, reduced: int) -> KeptSurfaces:
        kept = self.kept
        if kept is not None and kept.size == size:
            kept.key, kept.reduced = key, reduced
            return kept
        self.forget()
        ctx = self.ctx
        colour = ctx.renderbuffer(size, 4)
        depth = ctx.depth_renderbuffer(size)
        textures = {name: ctx.texture(size, 4, dtype="f4") for name in KEPT_UNITS}
        for texture in textures.values():
            texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        ordered = [textures["u_kept_position"], textures["u_kept_normal"],
                   textures["u_kept_albedo"]]
        framebuffer = ctx.framebuffer(color_attachments=[colour, *ordered],
                                      depth_attachment=depth)
        self._kept_only = ctx.framebuffer(color_attachments=ordered)
        self.kept = KeptSurfaces(size, key, reduced, framebuffer, textures,
                                 [colour, depth, *ordered])
        return self.kept

    def forget(self) -> None:
        """Drop the kept surfaces (a still frame was drawn, or the mesh changed)."""
        if self.kept is not None:
            park_framebuffer(self.ctx)
            self.kept.release()
            self.kept = None
        if self._kept_only is not None:
            self._kept_only.release()
            self._kept_only = None
        self.relight.forget_variants()

    def release(self) -> None:
        self.forget()
        self.relight.release()
