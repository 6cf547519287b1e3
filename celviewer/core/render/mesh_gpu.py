"""A mesh on the GPU: its buffers, its material passes' textures, and what the passes derive
from it and keep with it (vertex arrays per program, the per-vertex shade, the outline's
candidate faces). The renderer holds one for the mesh and one per simplified copy, and a
frame draws the one its caller chose."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import moderngl
import numpy as np

from celviewer.core.geometry.smoothing import ready_normals
from celviewer.core.render.chunked import ChunkedVertexArray, chunked_vertex_array, face_chunks
from celviewer.core.render.look_terms import VertexLookBuffers
from celviewer.core.render.materials import MaterialPass, upload_passes
from celviewer.core.render.programs import MeshVariant
from celviewer.core.render.staging import StagedBuffers
from celviewer.core.shading.lights import VertexTerms

if TYPE_CHECKING:
    from celviewer.core.meshdata import RenderMesh
    from celviewer.core.render.shadow_maps import Bounds, ShadowMaps


@dataclass
class MeshGpu:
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
    #: What the per-vertex shade in ``shade_buffer`` was computed for.
    shade_key: tuple[object, ...] | None = None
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
    #: Vertex arrays of other passes' programs by name (the shadow casters').
    program_vaos: dict[str, ChunkedVertexArray] = field(default_factory=dict)
    #: The mesh's bounding box and sphere (shadow maps are fitted to them), made on first use.
    bounds: Bounds | None = None
    #: The shadow maps drawn of this mesh (core/render/shadow_pass.py), kept while the
    #: casting lights stay.
    shadows: ShadowMaps | None = None
    #: The drafts a moving frame drew where a light moved (kept apart, so an orbit after
    #: the drag still finds the whole maps of the lights where they were).
    draft_shadows: ShadowMaps | None = None
    #: No face has an edge without a neighbour of its winding (shadow drafts cull), found
    #: on first use.
    closed: bool | None = None
    #: By material pass (its first face): whether its faces are small enough for a shadow
    #: draft to be looked up at its vertices (``shadow_pass.vertex_shadows``).
    fine_parts: dict[int, bool] = field(default_factory=dict)

    @property
    def texture(self) -> moderngl.Texture | None:
        """A texture of the mesh, if any material has one (textured mode needs one)."""
        return next((p.texture for p in self.passes if p.texture is not None), None)

    def vertex_array(self, ctx: moderngl.Context, variant: MeshVariant,
                     program: moderngl.Program) -> ChunkedVertexArray:
        """The vertex array of ``variant``'s program: only the attributes it reads."""
        vao = self.mesh_vaos.get(variant)
        if vao is None:
            content = [(buffer, layout, name) for name, (buffer, layout)
                       in self.attributes.items() if name in program]
            vao = self.mesh_vaos[variant] = chunked_vertex_array(ctx, program, content,
                                                                 self.faces)
        return vao

    def program_array(self, ctx: moderngl.Context, name: str,
                      program: moderngl.Program) -> ChunkedVertexArray:
        """The vertex array of another pass's ``program`` (one per ``name``)."""
        vao = self.program_vaos.get(name)
        if vao is None:
            content = [(buffer, layout, attribute) for attribute, (buffer, layout)
                       in self.attributes.items() if attribute in program]
            vao = self.program_vaos[name] = chunked_vertex_array(ctx, program, content,
                                                                 self.faces)
        return vao

    def sync_normals(self, steps: int) -> None:
        """Swap in the smoothed shading normals once they are computed (core/geometry/
        smoothing.py); until then the previous ones stay."""
        if steps == self.normal_steps:
            return
        normals = ready_normals(self.mesh, steps)
        if normals is None:
            return
        self.attributes["in_normal"][0].write(np.ascontiguousarray(normals, dtype="f4"))
        self.normal_steps, self.normals, self.vertex_terms = steps, normals, None
        self.shade_key = None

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

    def release(self) -> None:
        self.release_vaos()
        for vao in self.program_vaos.values():
            vao.release()
        self.program_vaos.clear()
        for maps in (self.shadows, self.draft_shadows):
            if maps is not None:
                maps.release()
        self.shadows = self.draft_shadows = None
        self.release_outline_index()
        if self.look is not None:
            self.look.release()
        self.vao_hull.release()
        for buffer in self.buffers:
            buffer.release()
        for texture in self.textures:
            texture.release()


class Releasable(Protocol):
    """A GL object (buffer, texture, vertex array...) freed by ``release``."""

    def release(self) -> None: ...


def release_all(objects: list[Releasable]) -> None:
    for item in reversed(objects):
        item.release()


def upload_mesh(ctx: moderngl.Context, mesh: RenderMesh, hull_program: moderngl.Program,
                created: list[Releasable], max_texture_size: int, warnings: list[str],
                shared: MeshGpu | None = None, staged: StagedBuffers | None = None) -> MeshGpu:
    """The GL objects of ``mesh``; each one is appended to ``created`` as it is made.
    Textures of ``shared`` (the full mesh, for its simplified copy) are used, not copied;
    buffers ``staged`` already holds (``staging.py``) are taken, not uploaded again."""

    def buffer(array: np.ndarray | None = None, reserve: int = 0) -> moderngl.Buffer:
        """``array``'s buffer (the staged one where there is one), or ``reserve`` bytes."""
        item = staged.take(array) if staged is not None and array is not None else None
        if item is None:
            item = ctx.buffer(array) if array is not None else \
                ctx.buffer(reserve=reserve, dynamic=True)
        created.append(item)
        return item

    count = len(mesh.positions)
    position = buffer(np.ascontiguousarray(mesh.positions, dtype="f4"))
    normal = buffer(np.ascontiguousarray(mesh.normals, dtype="f4"))
    smooth_normal = buffer(np.ascontiguousarray(mesh.smooth_normals, dtype="f4"))
    shade = buffer(reserve=max(count, 1) * 4)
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
    if mesh.tangents is not None:
        tangent = buffer(np.ascontiguousarray(mesh.tangents, dtype="f4"))
        buffers.append(tangent)
        attributes["in_tangent"] = (tangent, "4f")
    faces, first = [], 0
    for part in face_chunks(np.ascontiguousarray(mesh.faces, dtype="u4")):
        faces.append((buffer(part), first, len(part)))
        first += len(part)
    buffers += [item for item, _first, _count in faces]
    hull = chunked_vertex_array(ctx, hull_program, [(position, "3f", "in_position"),
                                                    (smooth_normal, "3f", "in_smooth_normal")],
                                faces)
    created.append(hull)
    attributes["in_smooth_normal"] = (smooth_normal, "3f")
    textures: list[moderngl.Texture] = []
    passes = upload_passes(ctx, mesh, textures, max_texture_size, warnings,
                           shared.passes if shared is not None else ())
    created.extend(textures)
    radius = staged.radius if staged is not None else None
    if radius is None:
        squared = np.einsum("ij,ij->i", mesh.positions, mesh.positions)
        radius = float(np.sqrt(squared.max())) if len(squared) else 0.0
    return MeshGpu(mesh=mesh, radius=radius, attributes=attributes, faces=faces,
                   vao_hull=hull, shade_buffer=shade, passes=passes, textures=textures,
                   buffers=buffers)
