"""The two mesh data classes: what was read from a file, and what the GPU draws.

Readers (``celviewer.core.io``) make a ``SourceMesh``; ``build_render_mesh``
(``celviewer.core.geometry``) makes the ``RenderMesh`` from it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: glTF alpha modes; an MTL ``d``/``map_d`` material is read as MASK.
ALPHA_MODES = ("OPAQUE", "MASK", "BLEND")

#: What ``RenderMesh.derived`` keeps an array under: its kind, then what it was made with.
DerivedKey = tuple[str, str, float | None] | tuple[str, int]


@dataclass
class Material:
    """One material of a mesh: what its faces are drawn with.

    ``color`` multiplies ``texture`` (glTF ``baseColorFactor`` x ``baseColorTexture``; MTL ``Kd``
    x ``map_Kd``). ``texture`` rows are top-first as in the image file; its alpha is the cut-out
    (MASK) or coverage (BLEND). ``uv_scale``/``uv_offset`` are MTL ``-s``/``-o``. ``wrap`` and
    ``filter`` are the glTF sampler's ("repeat", "clamp", "mirror"; "linear", "nearest").
    """

    name: str
    color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    texture: np.ndarray | None = None
    texture_name: str | None = None
    alpha_mode: str = "OPAQUE"
    alpha_cutoff: float = 0.5
    double_sided: bool = True
    uv_scale: tuple[float, float] = (1.0, 1.0)
    uv_offset: tuple[float, float] = (0.0, 0.0)
    wrap: tuple[str, str] = ("repeat", "repeat")
    filter: str = "linear"
    #: Textures beyond the base colour, by slot (``MAP_SLOTS``), each (H, W, 4) uint8
    #: top-first like ``texture``, sampled at the base colour's uvs.
    maps: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    #: glTF normalTexture.scale: how far the normal map bends the normals.
    normal_scale: float = 1.0
    #: Linear light the surface gives off (glTF emissiveFactor x KHR_materials_emissive_strength);
    #: the ``emissive`` map, where there is one, multiplies it.
    emissive: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: A BLEND material that writes depth (MToon's transparentWithZWrite).
    z_write: bool = False
    #: MToon's renderQueueOffsetNumber: later in its alpha mode's queue the higher it is.
    render_queue: int = 0
    #: The look the file gives the material (MToon, read as option values by dotted name:
    #: ``core/io/mtoon.py``), which it opens in; None for a material without one.
    file_look: dict[str, Any] | None = None
    #: The material's number in its file (glTF ``materials``), for writing it back.
    index: int | None = None

    @property
    def textured(self) -> bool:
        return self.texture is not None


#: The texture slots of ``Material.maps``: glTF's normal and emissive maps and MToon's
#: (shadeMultiply, shadingShift, matcap, rimMultiply, outlineWidthMultiply, uvAnimationMask).
MAP_SLOTS = ("normal", "emissive", "shade", "shift", "matcap", "rim", "outline_width",
             "uv_mask")


@dataclass
class SourceMesh:
    """What was read from disk, normalised into the unit sphere.

    ``positions`` are centred on the bounding-box centre and scaled so the farthest vertex is at
    radius 1: ``original = positions / scale + center``. Vertices no face uses are dropped.
    ``uvs`` follow the OpenGL convention (v = 0 at the bottom of the image); ``texture`` rows are
    top-first as stored in the image file, so the renderer flips it on upload. ``warnings`` holds
    one sentence per thing that was read but cannot be shown (extra textures, a missing image).
    """

    name: str
    path: str
    positions: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None
    uvs: np.ndarray | None
    colors: np.ndarray | None
    texture: np.ndarray | None
    texture_name: str | None
    center: np.ndarray
    scale: float
    warnings: list[str] = field(default_factory=list)
    #: Every material, and ``(material index, first face, face count)`` runs covering the faces
    #: in order (faces are grouped by material when read). Empty: one default material.
    materials: list[Material] = field(default_factory=list)
    material_spans: list[tuple[int, int, int]] = field(default_factory=list)
    #: Whether ``colors`` are the file's vertex colours (glTF COLOR_0, PLY colours) rather than
    #: material colours spread over the vertices so cel mode shows them.
    vertex_colors: bool = True
    #: (n, 4) float32 glTF TANGENT (xyz, w the bitangent's sign), where the file has them.
    tangents: np.ndarray | None = None
    #: What kind of file the mesh came from, where it matters: "vrm0", "vrm1" (a VRM 0.x or
    #: 1.0 avatar), or "" (any other).
    kind: str = ""

    def spans(self) -> list[tuple[Material, int, int]]:
        """``(material, first face, face count)`` covering every face, in face order."""
        if not self.materials or not self.material_spans:
            only = self.materials[0] if self.materials else Material("default")
            return [(only, 0, len(self.faces))]
        return [(self.materials[i], first, count) for i, first, count in self.material_spans]


@dataclass
class RenderMesh:
    """What the GPU draws; see ``build_render_mesh`` for how each array is made.

    Arrays may be shared with ``source`` (positions, uvs, colours, faces, texture when nothing
    was split or welded): treat both as read-only.
    """

    name: str
    positions: np.ndarray
    normals: np.ndarray
    smooth_normals: np.ndarray
    uvs: np.ndarray | None
    colors: np.ndarray | None
    texture: np.ndarray | None
    faces: np.ndarray
    adjacency: np.ndarray
    #: (F, 4) float32 face planes and (F, 3) int32 neighbour faces (-1: none of the same
    #: winding), for finding the triangles that can draw an outline (core/shading/outline.py).
    face_planes: np.ndarray
    neighbours: np.ndarray
    source: SourceMesh
    #: (n, 4) float32 tangents per render vertex (the file's, where it has them).
    tangents: np.ndarray | None = None
    #: The folded and crumpled patches of scans the build found, each an array of faces
    #: (``core/geometry/folds.py``).
    fold_patches: list[np.ndarray] = field(default_factory=list, repr=False)
    #: No normals given (``normals`` is a placeholder row): the fill shades each face by its
    #: own plane, as a first picture drawn before the build (``simplify.preview_mesh``).
    face_normals: bool = False
    #: Arrays derived on demand and kept with the mesh (line edges, smoothed normals), by key;
    #: see ``core/geometry/lines.py`` and ``core/geometry/smoothing.py``.
    derived: dict[DerivedKey, np.ndarray] = field(default_factory=dict, repr=False)
    #: The key of the mesh's entry in the cache of derived arrays (``core/cache.py``): what
    #: its content was made from (the files' hashes, the preparation settings). Set by
    #: ``core/io/prepared.py`` for meshes read from files; None for others, whose derived
    #: arrays are not cached.
    cache_key: str | None = field(default=None, repr=False)

    @property
    def triangle_count(self) -> int:
        return len(self.faces)

    @property
    def vertex_count(self) -> int:
        return len(self.positions)
