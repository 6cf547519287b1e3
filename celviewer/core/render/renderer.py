"""The moderngl renderer: draws a mesh, cel-shaded, into any framebuffer.

It reads everything from the settings tree on each call and uploads only what
changed since the last frame: a ramp edit writes N texels, a light move writes
uniforms (per-pixel path) or one float per vertex (per-vertex path). Mesh
buffers are uploaded once, in :meth:`Renderer.set_mesh`.

Passes: clear, the filled mesh (2.1 flat, 2.2-2.3 cel, 3.1 textured), then the
outline (2.4) in one of three methods. With MSAA the passes draw into an
internal multisampled framebuffer that is resolved into the target.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from celviewer.core.errors import RenderError, first_line
from celviewer.core.geometry.smoothing import ready_normals
from celviewer.core.render.camera import camera_matrices, gl_bytes
from celviewer.core.render.chunked import ChunkedVertexArray, chunked_vertex_array, face_chunks
from celviewer.core.render.edge_aa import applies
from celviewer.core.render.gl import Releasable, uniform
from celviewer.core.render.glsl import compile_program, shader_source, with_defines
from celviewer.core.render.lines import LinePass
from celviewer.core.render.look_terms import (
    LookTerms,
    VertexLookBuffers,
    sync_vertex_look,
    write_light_colors,
    write_look_uniforms,
)
from celviewer.core.render.materials import (
    MaterialPass,
    MaterialResources,
    apply_sampler,
    overrides_by_name,
    pass_order,
    upload_passes,
    write_material_uniforms,
)
from celviewer.core.render.outline_pass import draw_outline, outline_faces
from celviewer.core.render.outline_pass import set_uniform as _set
from celviewer.core.render.postaa import FxaaPass
from celviewer.core.render.programs import MeshVariant, write_light_uniforms
from celviewer.core.render.staging import StagedBuffers
from celviewer.core.shading.lights import (
    PackedLights,
    VertexTerms,
    pack_lights,
    vertex_shade,
    vertex_terms,
)
from celviewer.core.shading.outline import OutlineMethod as CandidateMethod
from celviewer.options import MaterialOverride, Settings

if TYPE_CHECKING:
    from celviewer.core.meshdata import RenderMesh

#: Mesh programs kept compiled; a configuration past this many recompiles (7-17 ms).
MESH_PROGRAM_CACHE = 32


#: Outline method -> (vertex, geometry, fragment) shader files.
PROGRAMS: dict[str, tuple[str, str | None, str]] = {
    "backface": ("outline.vert", "outline_backface.geom", "outline.frag"),
    "silhouette": ("outline.vert", "outline_silhouette.geom", "outline.frag"),
    "hull": ("hull.vert", None, "outline.frag"),
}
MESH_SHADERS = ("mesh.vert", "mesh.frag")


def mesh_shader_sources(variant: MeshVariant) -> tuple[str, str]:
    """The vertex and fragment shader text of one mesh program variant."""
    defines = variant.defines()
    return tuple(with_defines(shader_source(name), defines)  # type: ignore[return-value]
                 for name in MESH_SHADERS)


def build_program(ctx: moderngl.Context, name: str,
                  defines: list[str] | None = None) -> moderngl.Program:
    """An outline program of :data:`PROGRAMS` (with ``defines``: ALPHA_MASK)."""
    vertex, geometry, fragment = PROGRAMS[name]
    # the quads of a geometry shader carry what the analytic anti-aliasing needs
    defines = [*(defines or []), *(["#define EDGE_QUADS"] if geometry else [])]

    def text(file: str) -> str:
        return with_defines(shader_source(file), defines) if defines else shader_source(file)

    return compile_program(ctx, name, {
        "vertex_shader": (vertex, text(vertex)),
        "geometry_shader": (geometry, text(geometry)) if geometry else None,
        "fragment_shader": (fragment, text(fragment)),
    })


def build_mesh_program(ctx: moderngl.Context, variant: MeshVariant) -> moderngl.Program:
    vertex, fragment = mesh_shader_sources(variant)
    return compile_program(ctx, "mesh", {"vertex_shader": (MESH_SHADERS[0], vertex),
                                  "geometry_shader": None,
                                  "fragment_shader": (MESH_SHADERS[1], fragment)})


def park_framebuffer(ctx: moderngl.Context) -> None:
    """Bind a framebuffer that outlives the one about to be released.

    moderngl rebinds the last used framebuffer after creating a new one; if that
    one was released meanwhile, GL reports GL_INVALID_OPERATION. Standalone
    contexts have no screen to fall back to, so they get a 1x1 one of their own.
    """
    if ctx.screen is not None:
        ctx.screen.use()
        return
    if not isinstance(ctx.extra, dict):
        ctx.extra = {}
    parked = ctx.extra.get("celviewer_parking_framebuffer")
    if parked is None:
        parked = ctx.framebuffer(color_attachments=[ctx.renderbuffer((1, 1), 4)])
        ctx.extra["celviewer_parking_framebuffer"] = parked
    parked.use()


@dataclass
class _MeshBuffers:
    mesh: RenderMesh
    #: Attribute name -> (buffer, format) for the mesh programs' vertex arrays.
    attributes: dict[str, tuple[moderngl.Buffer, str]]
    #: The face indices' buffers: (buffer, first face, faces), see chunked.py.
    faces: list[tuple[moderngl.Buffer, int, int]]
    vao_hull: ChunkedVertexArray
    shade_buffer: moderngl.Buffer
    #: One fill pass per material (core/render/materials.py); they own the textures.
    passes: list[MaterialPass]
    textures: list[moderngl.Texture]
    buffers: list[moderngl.Buffer]
    #: One vertex array per mesh program variant drawn so far.
    mesh_vaos: dict[MeshVariant, ChunkedVertexArray] = field(default_factory=dict)
    #: Made on the first per-vertex frame with a positional light.
    vertex_terms: VertexTerms | None = None
    #: The per-vertex look terms' buffers (coloured shade, N.H and N.V), made on first use.
    look: VertexLookBuffers | None = None
    #: Radius about the origin (where the loader centres meshes) of a sphere holding every
    #: vertex, for the outline's in-front test.
    radius: float = 0.0
    #: The outline's candidate faces: their adjacency rows, a vertex array per method,
    #: how many, and the (method, view) they were found for.
    outline_index: moderngl.Buffer | None = None
    outline_vaos: dict[str, moderngl.VertexArray | ChunkedVertexArray] = field(
        default_factory=dict)
    outline_count: int = 0
    outline_key: tuple[object, ...] | None = None
    #: The shading normals in the normal buffer: the mesh's own, or smoothed this many times.
    normal_steps: int = 0
    normals: np.ndarray | None = None
    #: The candidate faces' indices (ascending), to split the outline draw by material.
    outline_faces: np.ndarray | None = None

    @property
    def texture(self) -> moderngl.Texture | None:
        """A texture of the mesh, if any material has one (textured mode needs one)."""
        return next((p.texture for p in self.passes if p.texture is not None), None)

    def release_outline_index(self) -> None:
        for vao in self.outline_vaos.values():
            vao.release()
        self.outline_vaos.clear()
        if self.outline_index is not None:
            self.outline_index.release()
            self.outline_index = None
        self.outline_key = None

    def release_vaos(self, variant: MeshVariant | None = None) -> None:
        for key in [variant] if variant is not None else list(self.mesh_vaos):
            vao = self.mesh_vaos.pop(key, None)
            if vao is not None:
                vao.release()


class Renderer:
    """Draws one mesh with the settings it is given; owns its GL objects."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._buffers: _MeshBuffers | None = None
        #: Simplified copies of the mesh for moving frames, by level (``render(reduced=1)``
        #: the first, 2 a coarser one).
        self._copies: dict[int, _MeshBuffers] = {}
        self._fxaa: FxaaPass | None = None  # made on the first frame that asks for it
        #: The outline programs, by method.
        self.programs = {name: build_program(ctx, name) for name in PROGRAMS}
        #: Mesh programs by variant, least recently used first.
        self._mesh_programs: OrderedDict[MeshVariant, moderngl.Program] = OrderedDict()
        #: The lights key each mesh program's uniforms were last written with.
        self._program_lights: dict[MeshVariant, tuple[object, ...] | None] = {}
        # The default configuration now, so a driver that cannot compile the mesh
        # shaders says so when the renderer is made, not at the first frame.
        self._mesh_program(MeshVariant())
        self.max_samples = int(ctx.max_samples)
        self.max_texture_size = int(ctx.info.get("GL_MAX_TEXTURE_SIZE", 8192))
        #: Counts set_mesh calls, so callers can tell "same picture" without keeping meshes.
        self.mesh_generation = 0
        self._ramp_texture: moderngl.Texture | None = None
        self._ramp_uploaded: np.ndarray | None = None
        self._lights_key: tuple[object, ...] | None = None
        self._packed_lights = pack_lights([])
        self._shade_key: tuple[object, ...] | None = None
        self._msaa: tuple[tuple[int, int], int, moderngl.Framebuffer] | None = None
        self.warnings: list[str] = []
        #: Crease, boundary, material and intersection lines (core/render/lines.py).
        self.lines = LinePass(ctx)
        #: Per-material ramps, the stand-in white texture, masked outline programs.
        self.material_gl = MaterialResources(ctx, build_program)
        self.set_ramp_texels(np.full((16, 3), 1.0, dtype=np.float32))

    # --- resources --------------------------------------------------------------------------

    @property
    def mesh(self) -> RenderMesh | None:
        return self._buffers.mesh if self._buffers else None

    def set_mesh(self, mesh: RenderMesh | None, staged: StagedBuffers | None = None) -> None:
        """Upload a mesh once; replaces (and frees) the previous one. ``staged`` holds buffers
        of its arrays already written (``staging.py``), which are taken instead.

        If the GPU cannot hold it (OpenGL runs out of memory), raises ``RenderError`` and the
        previous mesh stays."""
        uploaded = None
        if mesh is not None:
            created: list[Releasable] = []
            try:
                uploaded = self._upload(mesh, created) if staged is None \
                    else self._upload(mesh, created, staged=staged)
            except moderngl.Error as error:
                problem = first_line(error, "error")
                self._release_all(created)
                raise RenderError(mesh.name, f"could not be uploaded to the GPU "
                                  f"({problem})") from None
            # moderngl does not raise when a buffer does not fit; OpenGL only sets the flag
            if self.ctx.error == "GL_OUT_OF_MEMORY":
                self._release_all(created)
                raise RenderError(mesh.name, f"is too large for the GPU's memory "
                                  f"({mesh.triangle_count:,} triangles)")
        self._release_copies()
        self._release_mesh()
        self.lines.forget_mesh()
        self._shade_key = None
        self.mesh_generation += 1
        self._buffers = uploaded

    def set_reduced_mesh(self, mesh: RenderMesh | None, level: int = 1) -> None:
        """Upload the simplified copy ``render(reduced=level)`` draws (1: the first copy, 2: a
        coarser one); ``set_mesh`` drops them. A copy the GPU cannot hold is simply not used."""
        self._release_copy(level)
        if mesh is None:
            return
        created: list[Releasable] = []
        try:
            self._copies[level] = self._upload(mesh, created, self._buffers)
        except moderngl.Error:
            self._release_all(created)
            return
        if self.ctx.error == "GL_OUT_OF_MEMORY":
            self._release_copy(level)

    def copy_mesh(self, level: int) -> RenderMesh | None:
        """The simplified copy of ``level``, if there is one."""
        copy = self._copies.get(level)
        return copy.mesh if copy is not None else None

    @property
    def reduced_mesh(self) -> RenderMesh | None:
        return self.copy_mesh(1)

    @property
    def coarse_mesh(self) -> RenderMesh | None:
        return self.copy_mesh(2)

    def _release_copy(self, level: int) -> None:
        copy = self._copies.pop(level, None)
        if copy is None:
            return
        full, self._buffers = self._buffers, copy
        self._release_mesh()
        self._buffers = full

    def _release_copies(self) -> None:
        for level in list(self._copies):
            self._release_copy(level)

    @staticmethod
    def _release_all(objects: list[Releasable]) -> None:
        for item in reversed(objects):
            item.release()

    def _upload(self, mesh: RenderMesh, created: list[Releasable],
                shared: _MeshBuffers | None = None,
                staged: StagedBuffers | None = None) -> _MeshBuffers:
        """The GL objects of ``mesh``; each one is appended to ``created`` as it is made.
        Textures of ``shared`` (the full mesh, for its simplified copy) are used, not copied;
        buffers ``staged`` already holds (``staging.py``) are taken, not uploaded again."""
        ctx = self.ctx

        def buffer(array: np.ndarray | None = None, *, reserve: int = 0,
                   dynamic: bool = False) -> moderngl.Buffer:
            item = staged.take(array) if staged is not None and array is not None else None
            item = item or ctx.buffer(array, reserve=reserve, dynamic=dynamic)
            created.append(item)
            return item

        count = len(mesh.positions)
        position = buffer(np.ascontiguousarray(mesh.positions, dtype="f4"))
        normal = buffer(np.ascontiguousarray(mesh.normals, dtype="f4"))
        smooth_normal = buffer(np.ascontiguousarray(mesh.smooth_normals, dtype="f4"))
        shade = buffer(reserve=max(count, 1) * 4, dynamic=True)
        buffers = [position, normal, smooth_normal, shade]
        attributes = {"in_position": (position, "3f"), "in_normal": (normal, "3f"),
                      "in_shade": (shade, "f")}
        if mesh.uvs is not None:
            uv = buffer(np.ascontiguousarray(mesh.uvs, dtype="f4"))
            buffers.append(uv)
            attributes["in_uv"] = (uv, "2f")
        if mesh.colors is not None:
            color = buffer(np.ascontiguousarray(mesh.colors, dtype="f4"))
            buffers.append(color)
            attributes["in_color"] = (color, "4f")
        faces, first = [], 0
        for part in face_chunks(np.ascontiguousarray(mesh.faces, dtype="u4")):
            faces.append((buffer(part), first, len(part)))
            first += len(part)
        buffers += [item for item, _first, _count in faces]

        def vao(program: str, names: list[str]) -> ChunkedVertexArray:
            content = [(attributes[name][0], attributes[name][1], name) for name in names]
            item = chunked_vertex_array(ctx, self.programs[program], content, faces)
            created.append(item)
            return item

        attributes["in_smooth_normal"] = (smooth_normal, "3f")
        textures: list[moderngl.Texture] = []
        passes = upload_passes(ctx, mesh, textures, self.max_texture_size, self.warnings,
                               shared.passes if shared is not None else ())
        created.extend(textures)
        radius = staged.radius if staged is not None else None
        if radius is None:
            squared = np.einsum("ij,ij->i", mesh.positions, mesh.positions)
            radius = float(np.sqrt(squared.max())) if len(squared) else 0.0
        return _MeshBuffers(
            mesh=mesh,
            radius=radius,
            attributes=attributes,
            faces=faces,
            vao_hull=vao("hull", ["in_position", "in_smooth_normal"]),
            shade_buffer=shade,
            passes=passes,
            textures=textures,
            buffers=buffers,
        )

    def set_ramp_texels(self, texels: np.ndarray) -> None:
        """Upload the ramp: N texels; the texture is only recreated when N changes."""
        texels = np.ascontiguousarray(texels, dtype="f4").reshape(-1, 3)
        if self._ramp_uploaded is not None and np.array_equal(texels, self._ramp_uploaded):
            return
        count = len(texels)
        if self._ramp_texture is None or self._ramp_texture.width != count:
            if self._ramp_texture is not None:
                self._ramp_texture.release()
            self._ramp_texture = self.ctx.texture((count, 1), 3, dtype="f4")
            # texelFetch ignores these, but nothing else should ever filter or wrap the ramp.
            self._ramp_texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._ramp_texture.repeat_x = False
            self._ramp_texture.repeat_y = False
        self._ramp_texture.write(texels.tobytes())
        self._ramp_uploaded = texels.copy()

    def _mesh_program(self, variant: MeshVariant) -> moderngl.Program:
        """The compiled program of ``variant``, compiling it on first use."""
        program = self._mesh_programs.get(variant)
        if program is not None:
            self._mesh_programs.move_to_end(variant)
            return program
        program = build_mesh_program(self.ctx, variant)
        self._mesh_programs[variant] = program
        self._program_lights[variant] = None
        if len(self._mesh_programs) > MESH_PROGRAM_CACHE:
            oldest, stale = self._mesh_programs.popitem(last=False)
            self._program_lights.pop(oldest, None)
            for buffers in (self._buffers, *self._copies.values()):
                if buffers is not None:
                    buffers.release_vaos(oldest)
            stale.release()
        return program

    def _mesh_vao(self, variant: MeshVariant, program: moderngl.Program) -> ChunkedVertexArray:
        """The current mesh's vertex array for ``variant``: only the attributes it reads."""
        buffers = self._buffers
        assert buffers is not None
        vao = buffers.mesh_vaos.get(variant)
        if vao is None:
            content = [(buffer, layout, name) for name, (buffer, layout)
                       in buffers.attributes.items() if name in program]
            vao = chunked_vertex_array(self.ctx, program, content, buffers.faces)
            buffers.mesh_vaos[variant] = vao
        return vao

    def mesh_program(self, settings: Settings) -> moderngl.Program:
        """The mesh program these settings draw with (for tools that time its uniforms)."""
        return self._mesh_program(self._variant(settings, self._sync_lights(settings)))

    def _variant(self, settings: Settings, packed: PackedLights,
                 material: MaterialPass | None = None,
                 override: MaterialOverride | None = None) -> MeshVariant:
        shading = settings.shading
        buffers = self._buffers
        mode = shading.mode
        if mode == "textured" and (buffers is None or buffers.texture is None):
            mode = "cel"  # nothing to modulate; the app and CLI say so before this point
        vertex_color = buffers is not None and buffers.mesh.colors is not None
        if mode == "textured" and buffers is not None and not buffers.mesh.source.vertex_colors:
            vertex_color = False  # material colours spread on vertices: the factor has them
        return MeshVariant.of(
            mode, per_vertex=shading.lighting == "vertex", vertex_color=vertex_color,
            band_softness=float(shading.band_softness) > 0.0, packed=packed,
            combine_sum=shading.combine == "sum",
            look=LookTerms.of(settings, packed, override),
            alpha=material.material.alpha_mode if material is not None else "OPAQUE",
            alpha_texture=material is not None and material.alpha_texture)

    def _release_mesh(self) -> None:
        if self._buffers is None:
            return
        b = self._buffers
        b.release_vaos()
        b.release_outline_index()
        if b.look is not None:
            b.look.release()
        b.vao_hull.release()
        for buffer in b.buffers:
            buffer.release()
        for texture in b.textures:
            texture.release()
        self._buffers = None

    def release(self) -> None:
        self._release_copies()
        if self._fxaa is not None:
            self._fxaa.release()
            self._fxaa = None
        self._release_mesh()
        self.lines.release()
        if self._ramp_texture is not None:
            self._ramp_texture.release()
            self._ramp_texture = None
        self.material_gl.release()
        if self._msaa is not None:
            self._release_msaa()
        for program in (*self.programs.values(), *self._mesh_programs.values()):
            program.release()
        self._mesh_programs.clear()

    def _release_msaa(self) -> None:
        assert self._msaa is not None
        framebuffer = self._msaa[2]
        park_framebuffer(self.ctx)
        for attachment in (*framebuffer.color_attachments, framebuffer.depth_attachment):
            if attachment is not None:
                attachment.release()
        framebuffer.release()
        self._msaa = None

    def _msaa_framebuffer(self, size: tuple[int, int], samples: int) -> moderngl.Framebuffer:
        if self._msaa is not None and self._msaa[:2] == (size, samples):
            return self._msaa[2]
        if self._msaa is not None:
            self._release_msaa()
        framebuffer = self.ctx.framebuffer(
            color_attachments=[self.ctx.renderbuffer(size, 4, samples=samples)],
            depth_attachment=self.ctx.depth_renderbuffer(size, samples=samples),
        )
        self._msaa = (size, samples, framebuffer)
        return framebuffer

    # --- per-frame state --------------------------------------------------------------------

    def _sync_lights(self, settings: Settings) -> PackedLights:
        key = tuple((light.kind, tuple(light.vector), light.radius, light.enabled,
                     tuple(light.color), light.intensity) for light in settings.lights)
        if key != self._lights_key:
            self._lights_key = key
            self._packed_lights = pack_lights(settings.lights)
        return self._packed_lights

    def _sync_vertex_shade(self, settings: Settings, packed: PackedLights) -> None:
        """Per-vertex path: one float per vertex, recomputed only when lights change."""
        assert self._buffers is not None
        key = (id(self._buffers.mesh), self._lights_key, settings.shading.combine,
               self._buffers.normal_steps)
        if key == self._shade_key:
            return
        mesh = self._buffers.mesh
        normals = mesh.normals if self._buffers.normals is None else self._buffers.normals
        if packed.positional_count and self._buffers.vertex_terms is None:
            self._buffers.vertex_terms = vertex_terms(mesh.positions, normals)
        shade = vertex_shade(mesh.positions, normals, packed, settings.shading.combine,
                             self._buffers.vertex_terms)
        self._buffers.shade_buffer.write(shade.tobytes())
        self._shade_key = key

    def _sync_normals(self, settings: Settings) -> None:
        """Swap in the smoothed shading normals once they are computed (core/geometry/
        smoothing.py); until then the previous ones stay."""
        buffers = self._buffers
        assert buffers is not None
        steps = int(settings.smoothing.normals)
        if steps == buffers.normal_steps:
            return
        normals = ready_normals(buffers.mesh, steps)
        if normals is None:
            return
        buffers.attributes["in_normal"][0].write(np.ascontiguousarray(normals, dtype="f4"))
        buffers.normal_steps, buffers.normals, buffers.vertex_terms = steps, normals, None

    # --- drawing ----------------------------------------------------------------------------

    def render(self, target: moderngl.Framebuffer, settings: Settings,
               size: tuple[int, int], *, reduced: int = 0, fxaa: bool = False,
               analytic: bool = False) -> None:
        """Draw the scene into ``target`` (``size`` pixels) as ``settings`` describe it;
        ``reduced`` draws the simplified copy of that level where there is one (moving
        frames; True is the first copy, 2 a coarser one), ``fxaa``
        adds the post-process anti-aliasing pass (``postaa``), ``analytic`` anti-aliases
        the outline and lines from their own geometry (``edge_aa``)."""
        copy = self._copies.get(int(reduced)) if reduced else None
        if copy is not None:
            full, self._buffers = self._buffers, copy
            try:
                self.render(target, settings, size, fxaa=fxaa, analytic=analytic)
            finally:
                self._buffers = full
            return
        if fxaa:
            if self._fxaa is None:
                self._fxaa = FxaaPass(self.ctx, park_framebuffer)
            size = (max(int(size[0]), 1), max(int(size[1]), 1))
            self.render(self._fxaa.source(size), settings, size, analytic=analytic)
            self._fxaa.apply(target)
            return
        ctx = self.ctx
        width, height = max(int(size[0]), 1), max(int(size[1]), 1)
        samples = min(int(settings.view.msaa), self.max_samples)
        samples = samples if samples >= 2 else 0
        draw_target = self._msaa_framebuffer((width, height), samples) if samples else target
        draw_target.use()
        draw_target.viewport = (0, 0, width, height)
        ctx.disable(moderngl.BLEND)
        background = settings.view.background
        alpha = 0.0 if settings.view.transparent else background[3]
        draw_target.clear(background[0], background[1], background[2], alpha, depth=1.0)
        if self._buffers is not None:
            self._draw_mesh(draw_target, settings, width, height,
                            analytic and applies(settings))
        if samples:
            ctx.copy_framebuffer(target, draw_target)
            target.use()

    def _draw_mesh(self, target: moderngl.Framebuffer, settings: Settings, width: int,
                   height: int, analytic: bool = False) -> None:
        ctx = self.ctx
        buffers = self._buffers
        assert buffers is not None
        matrices = camera_matrices(settings.camera, width / height)
        view_projection = gl_bytes(matrices.view_projection)
        shading = settings.shading
        self.set_ramp_texels(np.asarray(settings.ramp.texels, dtype="f4"))
        packed = self._sync_lights(settings)
        self._sync_normals(settings)
        overrides = overrides_by_name(settings)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        single = len(buffers.passes) == 1
        for material_pass in pass_order(buffers.passes, matrices.eye):
            material = material_pass.material
            override = overrides.get(material.name)
            variant = self._variant(settings, packed, material_pass, override)
            program = self._mesh_program(variant)
            if variant.per_vertex:
                if not variant.look.light_colors:
                    self._sync_vertex_shade(settings, packed)
                sync_vertex_look(self.ctx, buffers, settings, variant.look, packed,
                                 matrices.eye, self._lights_key)
            elif variant.lit and self._program_lights.get(variant) != self._lights_key:
                write_light_uniforms(program, packed)
                if variant.look.light_colors:
                    write_light_colors(program, packed)
                self._program_lights[variant] = self._lights_key
            if variant.lit:
                write_look_uniforms(program, settings, variant.look, matrices.eye, override)
            uniform(program, "u_view_projection").write(view_projection)
            _set(program, "u_base_color", tuple(shading.base_color))
            _set(program, "u_band_softness", max(float(shading.band_softness), 0.0))
            assert self._ramp_texture is not None  # the constructor uploads one
            ramp = self.material_gl.ramp(override, self._ramp_texture)
            _set(program, "u_ramp_size", int(ramp.width))
            _set(program, "u_ramp", 0)
            _set(program, "u_texture", 1)
            write_material_uniforms(program, material, override,
                                    buffers.mesh.source.vertex_colors)
            ramp.use(0)
            if variant.textured or variant.alpha_texture:
                if material_pass.texture is not None:
                    apply_sampler(material_pass.texture, material)
                (material_pass.texture or self.material_gl.white()).use(1)
            vao = self._mesh_vao(variant, program)
            if material.double_sided:
                ctx.disable(moderngl.CULL_FACE)
            else:
                ctx.enable(moderngl.CULL_FACE)
                ctx.cull_face = "back"
            blend = material.alpha_mode == "BLEND"
            if blend:
                ctx.enable(moderngl.BLEND)
                # alpha: what covers the pixel adds up (an exported PNG stays opaque over it);
                # moderngl's stubs type blend_func as a pair, it takes the four factors too
                ctx.blend_func = (moderngl.SRC_ALPHA,  # type: ignore[assignment]
                                  moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE,
                                  moderngl.ONE_MINUS_SRC_ALPHA)
                target.depth_mask = False
            if single:
                vao.render(moderngl.TRIANGLES)
            elif material_pass.count:
                vao.render(moderngl.TRIANGLES, vertices=3 * material_pass.count,
                           first=3 * material_pass.first)
            if blend:
                ctx.disable(moderngl.BLEND)
                target.depth_mask = True
        ctx.disable(moderngl.CULL_FACE)

        outline = settings.outline
        if outline.enabled and outline.width > 0:
            draw_outline(ctx, target, buffers, self.programs, self.material_gl, settings,
                         matrices.view_projection, width, height, analytic)
        self.lines.draw(target, buffers.mesh, settings, matrices.view_projection, width, height,
                        analytic)
        ctx.depth_func = "<"
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)

    def _outline_faces(self, method: CandidateMethod, view_projection: np.ndarray) -> int:
        """How many candidate faces draw ``method``'s outline from this view (uploaded:
        core/render/outline_pass.py)."""
        assert self._buffers is not None
        return outline_faces(self.ctx, self._buffers, method, view_projection)
