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

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import moderngl
import numpy as np

from celviewer.core.meshdata import Material, RenderMesh
from celviewer.core.shading.stops import DrawnRamp


@dataclass
class MaterialPass:
    """One material's share of the mesh and its GL objects."""

    material: Material
    first: int  # first face
    count: int  # faces
    texture: moderngl.Texture | None
    centroid: np.ndarray  # mean of its corners, for blended passes only (zeros otherwise)
    #: The material's other textures (``Material.maps``) by slot.
    maps: dict[str, moderngl.Texture] = field(default_factory=dict)

    @property
    def alpha_texture(self) -> bool:
        return self.texture is not None and self.material.alpha_mode != "OPAQUE"


class MaterialResources:
    """GL objects the material passes share across meshes: the ramps of materials whose
    look has a ramp of its own (by texels), and a 1x1 white texture for materials without
    one."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._ramps: dict[tuple[object, ...], moderngl.Texture] = {}
        self._white: moderngl.Texture | None = None
        #: Images a look names (a shade texture, a matcap...), by path, with the file's
        #: modification time and size they were read at; None where it cannot be read.
        self._images: dict[str, tuple[tuple[int, int], moderngl.Texture | None]] = {}
        #: What went wrong reading them, said once each (the renderer hands them on).
        self.warnings: list[str] = []

    def image(self, path: str, limit: int) -> moderngl.Texture | None:
        """The texture of the image a look names, read once (again when the file changes);
        None, with a warning said once, where it cannot be read."""
        import os

        from celviewer.core.errors import CelviewerError
        from celviewer.core.io.textures import read_texture

        try:
            status = os.stat(path)
            stamp = (status.st_mtime_ns, status.st_size)
        except (OSError, ValueError):
            stamp = (0, -1)
        known = self._images.get(path)
        if known is not None and known[0] == stamp:
            return known[1]
        if known is not None and known[1] is not None:
            known[1].release()
        texture = None
        try:
            image, _name = read_texture(path)
            texture = upload_texture(self.ctx, image, os.path.basename(path), limit,
                                     self.warnings)
        except CelviewerError as error:
            self.warnings.append(f"{error}; the look is drawn without it.")
        if len(self._images) >= 32:  # edits name new files: keep the recent ones
            _stamp, oldest = self._images.pop(next(iter(self._images)))
            if oldest is not None:
                oldest.release()
        self._images[path] = (stamp, texture)
        return texture

    def ramp(self, ramp: DrawnRamp) -> moderngl.Texture:
        """The ramp texture of ``ramp``, made once per distinct ramp."""
        data = ramp.rows()
        key = (data.shape, data.tobytes())
        texture = self._ramps.get(key)
        if texture is None:
            if len(self._ramps) >= 64:  # edits make new ramps: keep the recent ones
                self._ramps.pop(next(iter(self._ramps))).release()
            texture = ramp_texture(self.ctx, ramp.count)
            texture.write(data.tobytes())
            self._ramps[key] = texture
        return texture

    def white(self) -> moderngl.Texture:
        if self._white is None:
            self._white = self.ctx.texture((1, 1), 4, b"\xff\xff\xff\xff")
        return self._white

    def release(self) -> None:
        images = [texture for _stamp, texture in self._images.values() if texture is not None]
        for texture in [*self._ramps.values(), *([self._white] if self._white else []),
                        *images]:
            texture.release()
        self._ramps.clear()
        self._images.clear()
        self._white = None


def ramp_texture(ctx: moderngl.Context, count: int) -> moderngl.Texture:
    """An empty ramp of ``count`` texels (RGB float), read with texelFetch only: row 0 the
    colours, row 1 each texel's band edges (``stops.DrawnRamp``)."""
    texture = ctx.texture((count, 2), 3, dtype="f4")
    # texelFetch ignores these, but nothing else should ever filter or wrap the ramp.
    texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
    texture.repeat_x = texture.repeat_y = False
    return texture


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
    for p in shared:
        for slot, map_texture in p.maps.items():
            uploaded[id(p.material.maps[slot])] = map_texture
    passes = []
    for material, first, count in mesh.source.spans():
        texture: moderngl.Texture | None = None
        image = material.texture if mesh.uvs is not None else None
        if image is not None:
            key = id(image)
            if key not in uploaded:
                uploaded[key] = upload_texture(ctx, image, mesh.name, limit, warnings)
                created.append(uploaded[key])
            texture = uploaded[key]
        maps = {}
        for slot, array in material.maps.items():
            if mesh.uvs is None and slot != "matcap":  # the matcap is placed by the normal
                continue
            if id(array) not in uploaded:
                uploaded[id(array)] = upload_texture(ctx, array, mesh.name, limit, warnings)
                created.append(uploaded[id(array)])
            maps[slot] = uploaded[id(array)]
        # only blended passes are sorted by it; a pass over all of a huge mesh's corners
        # costs the GL thread a second at 10M triangles
        corners = mesh.faces[first:first + count].ravel()
        centroid = (mesh.positions.take(corners, axis=0).mean(axis=0)
                    if len(corners) and material.alpha_mode == "BLEND" else np.zeros(3))
        passes.append(MaterialPass(material, first, count, texture, centroid, maps))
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
    """Opaque and MASK passes in file order, then BLEND passes: those that write depth before
    those that do not, each by their render queue offset, then far to near (MToon's render
    queue; other materials have offset 0 and no depth writes)."""
    solid = [p for p in passes if p.material.alpha_mode != "BLEND"]
    blended = [p for p in passes if p.material.alpha_mode == "BLEND"]
    blended.sort(key=lambda p: (not p.material.z_write, p.material.render_queue,
                                -float(np.sum((p.centroid - eye) ** 2))))
    return solid + blended


def material_uniforms(material: Material, vertex_colors: bool = False,
                      color: Sequence[float] | None = None) -> dict[str, tuple[float, ...] | float]:
    """The uniforms of ``shaders/material.glsl`` for one pass; ``vertex_colors``: the
    mesh's colours are the file's own (else the materials' colours spread on vertices);
    ``color``: a colour the material's look gives it in place of the file's (its alpha
    stays the file's)."""
    own = tuple(float(c) for c in material.color)
    if color is not None:
        own = (*(float(c) for c in color[:3]), own[3])
    return {
        "u_vertex_factor": own if vertex_colors else (1.0, 1.0, 1.0, 1.0),
        "u_material_color": own,
        "u_uv_transform": (*material.uv_scale, *material.uv_offset),
        "u_uv_mirror": tuple(1.0 if wrap == "mirror" else 0.0 for wrap in material.wrap),
        "u_alpha_cutoff": float(material.alpha_cutoff),
    }
