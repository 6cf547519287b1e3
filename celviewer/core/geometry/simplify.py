"""A simplified copy of a large mesh, drawn while the camera or a light moves.

The copy is made once, on the loading thread, from the welded surface of the
``SourceMesh`` (uv seams and split normals would otherwise pin the simplifier at
every duplicated vertex), then goes through ``build_render_mesh`` like any mesh,
so its outlines and bands are the real thing, only coarser.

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


def simplify_faces(positions: np.ndarray, faces: np.ndarray, target: int,
                   backend: str = "meshoptimizer") -> tuple[np.ndarray, np.ndarray]:
    """Positions and faces of a surface with about ``target`` triangles (welded input)."""
    positions = np.ascontiguousarray(positions, dtype=np.float32)
    faces = np.ascontiguousarray(faces, dtype=np.uint32)
    if backend == "meshoptimizer":
        import meshoptimizer

        indices = faces.reshape(-1)
        destination = np.empty_like(indices)
        # target_error is relative to the mesh extent; 0.05 lets the budget, not the error,
        # decide where to stop, while sparse-free full simplification keeps the topology.
        count = meshoptimizer.simplify(destination, indices, positions,
                                       target_index_count=3 * int(target), target_error=0.05)
        kept = destination[:count].reshape(-1, 3)
        used, compact = np.unique(kept, return_inverse=True)
        return positions[used], compact.reshape(-1, 3).astype(np.uint32)
    if backend == "fast-simplification":
        import fast_simplification

        points, triangles = fast_simplification.simplify(positions, faces.astype(np.int32),
                                                         target_count=int(target))
        return points.astype(np.float32), triangles.astype(np.uint32)
    raise ValueError(f"unknown simplifier {backend!r}; known: {', '.join(BACKENDS)}")


def reduced_source(source: SourceMesh, target: int = TRIANGLE_BUDGET,
                   backend: str | None = None) -> SourceMesh | None:
    """A simplified ``SourceMesh`` of about ``target`` triangles, or None when the mesh is
    already within the budget or no simplifier is installed.

    UVs, colours and file normals are dropped: the copy is only seen while moving, where
    the base colour and the bands matter and a texture's detail does not."""
    if len(source.faces) <= target:
        return None
    backend = backend or available_backend()
    if backend is None:
        return None
    welded, _count, first = weld_positions(source.positions)
    faces = welded[np.asarray(source.faces)]
    positions, faces = simplify_faces(source.positions[first], faces, target, backend)
    if len(faces) == 0:
        return None
    return replace(source, name=source.name, positions=positions, faces=faces, normals=None,
                   uvs=None, colors=None, texture=None, texture_name=None, warnings=[])


def reduced_mesh(source: SourceMesh, crease_angle: float,
                 target: int = TRIANGLE_BUDGET) -> RenderMesh | None:
    """The drawable simplified copy (see :func:`reduced_source`)."""
    from celviewer.core.geometry.render_mesh import build_render_mesh

    reduced = reduced_source(source, target)
    return None if reduced is None else build_render_mesh(reduced, crease_angle)


def preview_mesh(source: SourceMesh) -> RenderMesh:
    """A first picture of a huge mesh straight from the parsed arrays, while the full build
    (welding, crease split, adjacency) runs: per-vertex area-weighted normals (the file's own
    where it has them), no welding across seams, and no outline data, so the window draws it
    without outlines (no ``RenderMesh.adjacency`` rows: :func:`has_outline_data`)."""
    from celviewer.core.geometry.vectors import Z_AXIS, corner_sums, face_cross, unit_rows

    faces = np.ascontiguousarray(source.faces, dtype=np.int64)
    if source.normals is not None:
        normals = unit_rows(np.asarray(source.normals, dtype=np.float32), Z_AXIS)
    else:
        corners = np.ascontiguousarray(faces.T)
        sums = corner_sums(corners, face_cross(source.positions, corners), len(source.positions))
        normals = unit_rows(sums, Z_AXIS)
    # one placeholder row each: GL buffers cannot be empty, and outlines are not drawn
    return RenderMesh(name=source.name, positions=source.positions, normals=normals,
                      smooth_normals=normals, uvs=source.uvs, colors=source.colors,
                      texture=source.texture, faces=faces.astype(np.uint32),
                      adjacency=np.zeros((1, 6), dtype=np.uint32),
                      face_planes=np.zeros((1, 4), dtype=np.float32),
                      neighbours=np.full((1, 3), -1, dtype=np.int32), source=source)


def has_outline_data(mesh: RenderMesh) -> bool:
    """False for a :func:`preview_mesh`: outlines wait for the full build."""
    return len(mesh.adjacency) == len(mesh.faces)
