"""Materials on the GPU: one fill pass per material, each with its own texture and state.

A mesh's faces are grouped by material when read (``SourceMesh.material_spans``), so a pass
is a ``first``/``count`` range of the one index buffer: the vertex buffers, vertex arrays and
programs are shared, and a pass costs a few uniform writes, a texture bind and a draw call.
One pass per material was chosen over a texture array because materials' textures differ in
size, sampler and alpha mode, which an array cannot hold; on llvmpipe the extra draw calls
measured 1.0x-1.1x the single-material frame at 8 materials (docs/benchmarks.md).

Pass order: opaque and MASK materials first (in file order), then BLEND materials back to
front by the distance of their centroid from the eye. Blended faces are not sorted within a
material, and the outline is drawn after every fill: see the README's "Materials" section.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np

from celviewer.core.meshdata import Material, RenderMesh
from celviewer.core.render.chunked import ChunkedVertexArray, chunked_vertex_array
from celviewer.core.render.gl import uniform
from celviewer.options import SPECS, MaterialOverride, Settings, Spec


@dataclass
class MaterialPass:
    """One material's share of the mesh and its GL objects."""

    material: Material
    first: int  # first face
    count: int  # faces
    texture: moderngl.Texture | None
    centroid: np.ndarray  # mean of its corners, for blended passes only (zeros otherwise)

    @property
    def alpha_texture(self) -> bool:
        return self.texture is not None and self.material.alpha_mode != "OPAQUE"


class MaterialResources:
    """GL objects the material passes share across meshes: per-material ramps (by texels),
    a 1x1 white texture for materials without one, and the masked outline programs."""

    def __init__(self, ctx: moderngl.Context,
                 build: Callable[[moderngl.Context, str, list[str]], moderngl.Program]) -> None:
        self.ctx = ctx
        self._build = build  # renderer.build_program
        self._ramps: dict[bytes, moderngl.Texture] = {}
        self._white: moderngl.Texture | None = None
        self.masked_programs: dict[str, moderngl.Program] = {}

    def ramp(self, override: MaterialOverride | None,
             global_ramp: moderngl.Texture) -> moderngl.Texture:
        """The ramp texture of a pass: the global one, or the material's own."""
        if override is None or not override.ramp_texels:
            return global_ramp
        data = np.ascontiguousarray(override.ramp_texels, dtype="f4").reshape(-1, 3)
        key = data.tobytes()
        texture = self._ramps.get(key)
        if texture is None:
            if len(self._ramps) >= 64:  # edits make new ramps: keep the recent ones
                self._ramps.pop(next(iter(self._ramps))).release()
            texture = self.ctx.texture((len(data), 1), 3, key, dtype="f4")
            texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
            texture.repeat_x = texture.repeat_y = False
            self._ramps[key] = texture
        return texture

    def white(self) -> moderngl.Texture:
        if self._white is None:
            self._white = self.ctx.texture((1, 1), 4, b"\xff\xff\xff\xff")
        return self._white

    def masked_program(self, method: str) -> moderngl.Program:
        """The outline program of ``method`` compiled with ALPHA_MASK: it reads the uvs and
        discards where the material's texture is cut out, so lines do not run along holes."""
        program = self.masked_programs.get(method)
        if program is None:
            program = self._build(self.ctx, method, ["#define ALPHA_MASK"])
            self.masked_programs[method] = program
        return program

    def release(self) -> None:
        for texture in [*self._ramps.values(), *([self._white] if self._white else [])]:
            texture.release()
        for program in self.masked_programs.values():
            program.release()
        self._ramps.clear()
        self.masked_programs.clear()
        self._white = None


def upload_passes(ctx: moderngl.Context, mesh: RenderMesh, created: list[moderngl.Texture],
                  limit: int,
                  warnings: list[str], shared: Iterable[MaterialPass] = ()) \
        -> list[MaterialPass]:
    """A pass per material of ``mesh``; textures shared by materials are uploaded once, and
    those of ``shared`` passes (whose owner releases them: not added to ``created``) not at
    all, so a simplified copy draws with its full mesh's textures."""
    uploaded: dict[int, moderngl.Texture] = {
        id(p.material.texture): p.texture for p in shared
        if p.texture is not None and p.material.texture is not None}
    passes = []
    for material, first, count in mesh.source.spans():
        texture = None
        image = material.texture if mesh.uvs is not None else None
        if image is not None:
            key = id(image)
            if key not in uploaded:
                uploaded[key] = upload_texture(ctx, image, mesh.name, limit, warnings)
                created.append(uploaded[key])
            texture = uploaded[key]
        # only blended passes are sorted by it; a pass over all of a huge mesh's corners
        # costs the GL thread a second at 10M triangles
        corners = mesh.faces[first:first + count].ravel()
        centroid = (mesh.positions.take(corners, axis=0).mean(axis=0)
                    if len(corners) and material.alpha_mode == "BLEND" else np.zeros(3))
        passes.append(MaterialPass(material, first, count, texture, centroid))
    if not mesh.source.materials and mesh.texture is not None and passes:
        passes[0].texture = _single(ctx, mesh.name, mesh.texture, created, limit, warnings,
                                    uploaded)
    return passes


def _single(ctx: moderngl.Context, name: str, image: np.ndarray,
            created: list[moderngl.Texture], limit: int, warnings: list[str],
            uploaded: dict[int, moderngl.Texture]) -> moderngl.Texture:
    """The texture of a mesh made without materials (tests build SourceMeshes by hand)."""
    key = id(image)
    if key not in uploaded:
        uploaded[key] = upload_texture(ctx, image, name, limit, warnings)
        created.append(uploaded[key])
    return uploaded[key]


def upload_texture(ctx: moderngl.Context, image: np.ndarray, name: str, limit: int,
                   warnings: list[str]) -> moderngl.Texture:
    """An RGBA texture of an (H, W, 4) top-first image, mipmapped, reduced to ``limit``."""
    image = np.ascontiguousarray(np.flipud(image))  # GL rows start at v = 0, the bottom
    height, width = image.shape[:2]
    if max(width, height) > limit:
        from PIL import Image

        scale = limit / max(width, height)
        size = (max(1, int(width * scale)), max(1, int(height * scale)))
        image = np.asarray(Image.fromarray(image).resize(size, Image.Resampling.LANCZOS))
        warnings.append(f"{name}: texture {width}x{height} is larger than this "
                        f"GPU allows ({limit}); it was reduced to {size[0]}x{size[1]}.")
        height, width = image.shape[:2]
    texture = ctx.texture((width, height), 4, np.ascontiguousarray(image).tobytes())
    texture.build_mipmaps()
    texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    return texture


def apply_sampler(texture: moderngl.Texture, material: Material) -> None:
    """The material's wrap and filter on ``texture`` (shared textures take each pass's)."""
    if material.filter == "nearest":
        texture.filter = (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST)
    else:
        texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    # moderngl's textures switch between repeat and clamp only: a mirrored axis is folded
    # into [0, 1] in the shader (shaders/uv_mirror.glsl, u_uv_mirror) and clamped here
    wrap_x, wrap_y = material.wrap
    texture.repeat_x = wrap_x == "repeat"
    texture.repeat_y = wrap_y == "repeat"


def pass_order(passes: list[MaterialPass], eye: np.ndarray) -> list[MaterialPass]:
    """Opaque and MASK passes in file order, then BLEND passes far to near."""
    solid = [p for p in passes if p.material.alpha_mode != "BLEND"]
    blended = [p for p in passes if p.material.alpha_mode == "BLEND"]
    blended.sort(key=lambda p: -float(np.sum((p.centroid - eye) ** 2)))
    return solid + blended


#: The fields of an override the CLI and the panel set (``name`` is the key, ``ramp_texels``
#: follows ``ramp``).
OVERRIDE_KEYS = ("ramp", "shade_color", "outline_color", "outline_width", "casts_lines")


def override_spec(key: str) -> Spec:
    """The declaration that checks an override field: the global setting's it overrides."""
    found = {f.name: f.metadata["like"] for f in dataclasses.fields(MaterialOverride)}
    return SPECS[found[key]]


def material_override(settings: Settings, name: str, create: bool = False) \
        -> MaterialOverride | None:
    """The override of material ``name`` (made and added when ``create``)."""
    for override in settings.materials:
        if override.name == name:
            return override
    if not create:
        return None
    override = MaterialOverride(name=name)
    settings.materials.append(override)
    return override


def overrides_by_name(settings: Settings) -> dict[str, MaterialOverride]:
    return {override.name: override for override in settings.materials}


def write_material_uniforms(program: moderngl.Program, material: Material,
                            override: MaterialOverride | None,
                            vertex_colors: bool = False) -> None:
    """The uniforms of ``shaders/material.glsl`` for one pass; ``vertex_colors``: the
    mesh's colours are the file's own (else the materials' colours spread on vertices)."""
    values = {
        "u_vertex_factor": (tuple(float(c) for c in material.color) if vertex_colors
                            else (1.0, 1.0, 1.0, 1.0)),
        "u_material_color": tuple(float(c) for c in material.color),
        "u_uv_transform": (*material.uv_scale, *material.uv_offset),
        "u_uv_mirror": tuple(1.0 if wrap == "mirror" else 0.0 for wrap in material.wrap),
        "u_alpha_cutoff": float(material.alpha_cutoff),
    }
    for name, value in values.items():
        if name in program:
            uniform(program, name).value = value


def plain(passes: list[MaterialPass], settings: Settings) -> bool:
    """Whether the outline can be drawn in one draw for the whole mesh: no material masks
    holes, and no override changes the outline of one material."""
    if any(p.alpha_texture and p.material.alpha_mode == "MASK" for p in passes):
        return False
    names = {p.material.name for p in passes}
    return not any(o.name in names and (not o.casts_lines or o.outline_color is not None
                                        or o.outline_width is not None)
                   for o in settings.materials)


def outline_runs(passes: list[MaterialPass], settings: Settings) \
        -> list[tuple[int, int, tuple[float, ...], float, MaterialPass | None]]:
    """``(first face, face count, colour, width, masked)`` of each material that draws
    outlines; ``masked`` is the pass of a MASK material with a texture (else None)."""
    overrides = overrides_by_name(settings)
    runs = []
    for material_pass in passes:
        override = overrides.get(material_pass.material.name)
        color, width = tuple(settings.outline.color), float(settings.outline.width)
        if override is not None:
            if not override.casts_lines:
                continue
            color = tuple(override.outline_color) if override.outline_color else color
            width = float(override.outline_width) if override.outline_width is not None \
                else width
        masked = material_pass if (material_pass.alpha_texture
                                   and material_pass.material.alpha_mode == "MASK") else None
        runs.append((material_pass.first, material_pass.count, color, width, masked))
    return runs


def masked_vao(ctx: moderngl.Context, program: moderngl.Program, buffers: Any, kind: str,
               material_pass: MaterialPass) -> moderngl.VertexArray | ChunkedVertexArray:
    """The vertex array a masked outline program draws (``kind``: "hull", or "candidates"
    for the outline's candidate faces), with the material's
    texture and uniforms bound. Kept with the mesh's outline vertex arrays (``buffers``:
    the renderer's ``_MeshBuffers``), so they are freed and rebuilt with them."""
    key = f"masked {kind}"
    vao: moderngl.VertexArray | ChunkedVertexArray | None = buffers.outline_vaos.get(key)
    if vao is None:
        names = ["in_position", "in_smooth_normal", "in_uv"] if kind == "hull" else \
            ["in_position", "in_uv"]
        content = [(buffers.attributes[n][0], buffers.attributes[n][1], n) for n in names
                   if n in program]
        if kind == "hull":
            vao = chunked_vertex_array(ctx, program, content, buffers.faces)
        else:
            vao = ctx.vertex_array(program, content, index_buffer=buffers.outline_index,
                                   index_element_size=4)
        buffers.outline_vaos[key] = vao
    write_material_uniforms(program, material_pass.material, None)
    if "u_texture" in program:
        uniform(program, "u_texture").value = 0
    assert material_pass.texture is not None
    apply_sampler(material_pass.texture, material_pass.material)
    material_pass.texture.use(0)
    return vao
