"""A simplified copy of a large mesh, drawn while the camera or a light moves.

The copy is made once, on the loading thread, from the ``SourceMesh`` with its
vertices welded where nothing but the file's normal tells them apart (split normals
would otherwise pin the simplifier at every duplicated vertex), then goes through
``build_render_mesh`` like any mesh, so its outlines and bands are the real thing,
only coarser. Every face keeps its material, so a multi-material mesh shows the same
materials while moving (see :func:`reduced_source`).

Two well-kept libraries are supported: ``meshoptimizer`` (the default; on this
project's measurements it is both faster on 4M triangles and keeps silhouettes
closer, see docs/benchmarks.md) and ``fast-simplification`` (quadric edge
collapse). Without either installed there is no reduced mesh and the window draws
the full one while moving (still without MSAA).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from celviewer.core.geometry.weld import weld_positions
from celviewer.core.meshdata import RenderMesh, SourceMesh

#: Above this many triangles a moving frame draws the simplified copy instead. Measured on
#: llvmpipe at 1280x720 (docs/benchmarks.md): 300k triangles draw lit, outlined and without
#: MSAA in about the time a 60 Hz frame allows a GPU driver, and far under f3d's frame.
TRIANGLE_BUDGET = 300_000
#: A coarser copy of a third of the budget, for when the first copy's moving frame is still
#: slower than the window's goal (``view.moving_frame_ms``). On llvmpipe at 1280x720 the window
#: orbits 300k triangles at about 107 ms a frame and 100k at 51 ms (docs/benchmarks.md).
COARSE_SHARE = 3
#: From this many triangles a file's first picture is drawn before its full build
#: (:func:`first_picture`): about 30 ms of building on llvmpipe's machine.
PREVIEW_TRIANGLES = 50_000
BACKENDS = ("meshoptimizer", "fast-simplification")


def available_backend() -> str | None:
    """The first simplifier that imports, or None."""
    for name in BACKENDS:
        try:
            __import__(name.replace("-", "_"))
        except ImportError:
            continue
        return name
    return None


def _simplify_indices(positions: np.ndarray, faces: np.ndarray, target: int) -> np.ndarray:
    """meshoptimizer's simplified faces over the same vertices (some left unused)."""
    import meshoptimizer

    indices = np.ascontiguousarray(faces, dtype=np.uint32).reshape(-1)
    destination = np.empty_like(indices)
    # target_error is relative to the mesh extent; 0.05 lets the budget, not the error,
    # decide where to stop, while sparse-free full simplification keeps the topology.
    count = meshoptimizer.simplify(destination, indices,
                                   np.ascontiguousarray(positions, dtype=np.float32),
                                   target_index_count=3 * int(target), target_error=0.05)
    return destination[:count].reshape(-1, 3)


def simplify_faces(positions: np.ndarray, faces: np.ndarray, target: int,
                   backend: str = "meshoptimizer") -> tuple[np.ndarray, np.ndarray]:
    """Positions and faces of a surface with about ``target`` triangles (welded input)."""
    positions = np.ascontiguousarray(positions, dtype=np.float32)
    faces = np.ascontiguousarray(faces, dtype=np.uint32)
    if backend == "meshoptimizer":
        kept = _simplify_indices(positions, faces, target)
        used, compact = np.unique(kept, return_inverse=True)
        return positions[used], compact.reshape(-1, 3).astype(np.uint32)
    if backend == "fast-simplification":
        import fast_simplification

        points, triangles = fast_simplification.simplify(positions, faces.astype(np.int32),
                                                         target_count=int(target))
        return points.astype(np.float32), triangles.astype(np.uint32)
    raise ValueError(f"unknown simplifier {backend!r}; known: {', '.join(BACKENDS)}")


def _face_materials(source: SourceMesh) -> np.ndarray:
    """The material index of every face (0 for a mesh of one material)."""
    material = np.zeros(len(source.faces), dtype=np.int64)
    for index, first, count in source.material_spans:
        material[first:first + count] = index
    return material


def _unique_rows(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The first row of each distinct key and every row's class, classes in first-row order."""
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=np.int64)
    order = np.argsort(first, kind="stable")
    rank[order] = np.arange(len(first))
    return first[order], rank[inverse.ravel()]


def _material_vertices(source: SourceMesh, face_material: np.ndarray) \
        -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The vertices the seam-aware simplifier works on: file vertices welded where they share
    a position, a uv and a material (split normals go; uv seams and material borders stay as
    seams, which meshoptimizer keeps closed). Returns the file vertex each one is taken
    from, the faces over them and each one's material."""
    faces = np.asarray(source.faces, dtype=np.int64)
    welded, _count, _ = weld_positions(source.positions)
    key = welded.astype(np.int64)
    if source.uvs is not None:
        uvs = np.asarray(source.uvs, dtype=np.float32)
        uv_id, uv_count, _ = weld_positions(np.column_stack([uvs, np.zeros(len(uvs), "f4")]))
        key = key * uv_count + uv_id
    materials = max(len(source.materials), 1)
    vertex_material = np.zeros(len(key), dtype=np.int64)
    vertex_material[faces] = face_material[:, None]
    if materials > 1 and np.any(vertex_material[faces] != face_material[:, None]):
        # a file vertex shared by faces of two materials becomes one vertex per material
        corner_keys = (key[faces] * materials + face_material[:, None]).ravel()
        first, classes = _unique_rows(corner_keys)
        origin = faces.ravel()[first]
        return origin, classes.reshape(-1, 3), face_material.repeat(3)[first]
    first, classes = _unique_rows(key * materials + vertex_material)
    return first, classes[faces], vertex_material[first]


def _into_spans(source: SourceMesh, faces: np.ndarray, face_material: np.ndarray) \
        -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """Faces grouped by material in the order the source's spans first name them."""
    if not source.material_spans:
        return faces, []
    rank: dict[int, int] = {}
    for index, _first, _count in source.material_spans:
        rank.setdefault(index, len(rank))
    order_of = np.array([rank.get(i, len(rank)) for i in range(len(source.materials))])
    order = np.argsort(order_of[face_material], kind="stable")
    faces, face_material = faces[order], face_material[order]
    spans, first = [], 0
    for index in sorted(rank, key=rank.__getitem__):
        count = int(np.count_nonzero(face_material == index))
        if count:
            spans.append((int(index), first, count))
            first += count
    return faces, spans


def reduced_source(source: SourceMesh, target: int = TRIANGLE_BUDGET,
                   backend: str | None = None) -> SourceMesh | None:
    """A simplified ``SourceMesh`` of about ``target`` triangles, or None when the mesh is
    already within the budget or no simplifier is installed.

    Every face keeps its material (the copy's ``material_spans`` cover its own faces), so each
    material keeps its base colour while moving. With meshoptimizer the copy also keeps uvs and
    vertex colours (uv seams and material borders are seams it keeps closed), so textured
    materials stay textured; with fast-simplification, which knows no seams, the welded surface
    is simplified, each face takes the material of the nearest original face, and uvs are
    dropped (textured materials show their base colour). File normals are always dropped: the
    copy's are made from its own faces."""
    if len(source.faces) <= target:
        return None
    backend = backend or available_backend()
    if backend is None:
        return None
    face_material = _face_materials(source)
    if backend == "meshoptimizer":
        origin, faces, vertex_material = _material_vertices(source, face_material)
        kept = _simplify_indices(source.positions[origin], faces, target)
        if len(kept) == 0:
            return None
        used, compact = np.unique(kept, return_inverse=True)
        origin = origin[used]
        faces = compact.reshape(-1, 3).astype(np.uint32)
        positions = source.positions[origin]
        uvs = None if source.uvs is None else source.uvs[origin]
        colors = None if source.colors is None else source.colors[origin]
        face_material = vertex_material[used][faces[:, 0]]
    else:
        welded, _count, first = weld_positions(source.positions)
        positions, faces = simplify_faces(source.positions[first],
                                          welded[np.asarray(source.faces)], target, backend)
        if len(faces) == 0:
            return None
        positions, faces, colors, face_material = _nearest_materials(
            source, face_material, positions, faces)
        uvs = None
    faces, spans = _into_spans(source, faces, face_material)
    return replace(source, name=source.name, positions=positions, faces=faces, normals=None,
                   uvs=uvs, colors=colors,
                   texture=source.texture if uvs is not None else None,
                   texture_name=source.texture_name if uvs is not None else None,
                   warnings=[], material_spans=spans)


def _nearest_materials(source: SourceMesh, face_material: np.ndarray, positions: np.ndarray,
                       faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None,
                                                   np.ndarray]:
    """A simplified welded surface given materials: each face takes the material of the
    original face whose centre is nearest its own, vertices are split where materials meet,
    and colours come from the material (colours spread from materials) or the nearest original
    vertex (the file's own colours)."""
    from scipy.spatial import cKDTree

    original = np.asarray(source.faces, dtype=np.int64)
    if len(source.materials) > 1:
        centres = source.positions[original].mean(axis=1)
        _, nearest = cKDTree(centres).query(positions[faces].mean(axis=1))
        material = face_material[nearest]
        corner_keys = (faces.astype(np.int64) * len(source.materials)
                       + material[:, None]).ravel()
        first, classes = _unique_rows(corner_keys)
        origin = faces.ravel()[first]
        positions, faces = positions[origin], classes.reshape(-1, 3).astype(np.uint32)
        vertex_material = material.repeat(3)[first]
    else:
        material = np.zeros(len(faces), dtype=np.int64)
        vertex_material = np.zeros(len(positions), dtype=np.int64)
    colors = None
    if source.colors is not None:
        if source.vertex_colors:
            _, nearest = cKDTree(source.positions).query(positions)
            colors = np.asarray(source.colors)[nearest]
        else:  # one colour per material: the colour of a vertex of its first face
            first_face = np.zeros(max(len(source.materials), 1), dtype=np.int64)
            for index, start, count in reversed(source.material_spans):
                if count:
                    first_face[index] = start
            colors = np.asarray(source.colors)[original[first_face, 0]][vertex_material]
    return positions, faces, colors, material


def reduced_mesh(source: SourceMesh, crease_angle: float,
                 target: int = TRIANGLE_BUDGET) -> RenderMesh | None:
    """The drawable simplified copy (see :func:`reduced_source`)."""
    from celviewer.core.geometry.render_mesh import build_render_mesh

    reduced = reduced_source(source, target)
    return None if reduced is None else build_render_mesh(reduced, crease_angle)


def preview_mesh(source: SourceMesh) -> RenderMesh:
    """A first picture of a mesh straight from the parsed arrays, while the full build
    (welding, crease split, adjacency) runs: the file's own normals where it has them, else
    none (``RenderMesh.face_normals``: the fill shades each face flat from its screen-space
    derivatives, as f3d draws such a file, at no cost before the first frame), and no outline
    data, so the window draws it without outlines (:func:`has_outline_data`)."""
    from celviewer.core.geometry.vectors import Z_AXIS, unit_rows

    faces = np.ascontiguousarray(source.faces, dtype=np.uint32)
    flat = source.normals is None
    normals = np.zeros((1, 3), dtype=np.float32) if flat else \
        unit_rows(np.asarray(source.normals, dtype=np.float32), Z_AXIS)
    # one placeholder row each: GL buffers cannot be empty, and outlines are not drawn
    return RenderMesh(name=source.name, positions=source.positions, normals=normals,
                      smooth_normals=normals, uvs=source.uvs, colors=source.colors,
                      texture=source.texture, faces=faces,
                      adjacency=np.zeros((1, 6), dtype=np.uint32),
                      face_planes=np.zeros((1, 4), dtype=np.float32),
                      neighbours=np.full((1, 3), -1, dtype=np.int32), source=source,
                      face_normals=flat)


def first_picture(source: SourceMesh, budget: int = TRIANGLE_BUDGET) -> RenderMesh | None:
    """What the window draws while the full build runs (None below ``PREVIEW_TRIANGLES``,
    which build in a few tens of milliseconds): above the budget a clustered copy of a third
    of it (``core/geometry/cluster.py``: its one frame is a third of a moving frame's cost),
    else the parsed mesh itself; either way :func:`preview_mesh`, without outlines. Making
    it is the part of the preparation that comes before the first picture
    (docs/benchmarks.md, "Preparation")."""
    if len(source.faces) > budget:
        from celviewer.core.geometry.cluster import clustered_source

        return preview_mesh(clustered_source(source, max(budget // 3, 1)))
    if len(source.faces) >= PREVIEW_TRIANGLES:
        return preview_mesh(source)
    return None


def has_outline_data(mesh: RenderMesh) -> bool:
    """False for a :func:`preview_mesh`: outlines wait for the full build."""
    return len(mesh.adjacency) == len(mesh.faces)
