"""The two mesh data classes: what was read from a file, and what the GPU draws.

Readers (``celviewer.core.io``) make a ``SourceMesh``; ``build_render_mesh``
(``celviewer.core.geometry``) makes the ``RenderMesh`` from it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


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
    #: (F,) int32 material group of each face (``core/io/materials.py``), or None for one.
    material_ids: np.ndarray | None = None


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
    #: Arrays derived on demand and kept with the mesh (line edges, smoothed normals), by key;
    #: see ``core/geometry/lines.py`` and ``core/geometry/smoothing.py``.
    derived: dict = field(default_factory=dict, repr=False)

    @property
    def triangle_count(self) -> int:
        return len(self.faces)

    @property
    def vertex_count(self) -> int:
        return len(self.positions)
