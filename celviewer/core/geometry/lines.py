"""The edges that line types draw: creases, open boundaries, material borders, intersections.

Each kind is a (E, 4, 3) float32 array of ``GL_LINES_ADJACENCY`` primitives, one per edge:
the vertex opposite the edge in the first face, the edge's two ends ``a`` and ``b`` (in the
first face's winding), and the vertex opposite it in the second face (the first face's own
opposite vertex for an open edge; ``a`` and ``b`` again for an intersection segment). The
geometry shader (``shaders/lines.geom``) tests facing from the two opposite vertices in screen
space, as the silhouette does, so "both faces visible" follows the view without CPU work.

The arrays are computed once per mesh (and crease angle) and kept in ``RenderMesh.derived``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from celviewer.core.meshdata import RenderMesh
from celviewer.options import LINE_TYPES, Settings

#: Line kinds made from the mesh's own edges, and the one made of new segments.
EDGE_KINDS = ("crease", "boundary", "material")


def _slot_vertices(mesh: RenderMesh, slots: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For half-edge slots (face f, edge k: slot 3 f + k): the edge's ends, the face's own
    opposite vertex and the vertex across the edge, as render-vertex ids. Only the slots
    asked for are gathered: a mesh has three per face, its lines a few of them."""
    face, edge = np.divmod(np.asarray(slots, dtype=np.intp), 3)
    corners = mesh.faces
    return (corners[face, edge], corners[face, (edge + 1) % 3], corners[face, (edge + 2) % 3],
            mesh.adjacency[face, 2 * edge + 1])


def _primitives(mesh: RenderMesh, slots: np.ndarray) -> np.ndarray:
    a, b, own, across = _slot_vertices(mesh, slots)
    index = np.stack([own, a, b, across], axis=1).astype(np.intp)
    return np.ascontiguousarray(np.take(mesh.positions, index, axis=0), dtype=np.float32)


def _paired_once(mesh: RenderMesh) -> tuple[np.ndarray, np.ndarray]:
    """The half-edge slots with a neighbour of the same winding, each edge once (from its
    lower face), and that neighbour's face."""
    faces = np.arange(len(mesh.faces), dtype=np.int64)[:, None]
    neighbour = mesh.neighbours.astype(np.int64)
    once = (neighbour > faces).ravel()
    slots = np.flatnonzero(once)
    return slots, neighbour.ravel().take(slots)


def _crease_slots(mesh: RenderMesh, angle: float) -> tuple[np.ndarray, np.ndarray]:
    slots, other = _paired_once(mesh)
    normals = mesh.face_planes[:, :3]
    cosine = np.einsum("ij,ij->i", normals.take(slots // 3, axis=0),
                       normals.take(other, axis=0))
    sharp = cosine < math.cos(math.radians(min(max(angle, 0.0), 180.0))) - 1e-6
    # a face without a plane has no angle to a neighbour: no area, or the face of a scan's
    # folded or crumpled patch, whose edges are noise, not creases (folds.py)
    flat = ~normals.any(axis=1)
    sharp &= ~(flat.take(slots // 3) | flat.take(other))
    return slots.compress(sharp), other.compress(sharp)


def crease_edges(mesh: RenderMesh, angle: float) -> np.ndarray:
    """Edges whose two faces meet at a dihedral angle above ``angle`` degrees (the angle
    between their normals: 0 on a flat surface, 90 at a box's edge)."""
    return _primitives(mesh, _crease_slots(mesh, angle)[0])


def _boundary_slots(mesh: RenderMesh) -> tuple[np.ndarray, np.ndarray]:
    # edge k's slot across holds the face's own opposite vertex (corner k + 2) when open
    open_edge = np.empty((len(mesh.faces), 3), dtype=bool)
    for edge in range(3):
        np.equal(mesh.faces[:, (edge + 2) % 3], mesh.adjacency[:, 2 * edge + 1],
                 out=open_edge[:, edge])
    slots = np.flatnonzero(open_edge)
    return slots, slots // 3


def boundary_edges(mesh: RenderMesh) -> np.ndarray:
    """Open edges: no neighbour across them (the slot holds the face's own opposite vertex),
    the edges the silhouette shader treats as open."""
    return _primitives(mesh, _boundary_slots(mesh)[0])


def face_materials(mesh: RenderMesh) -> np.ndarray | None:
    """(F,) int32 material index of every face, from ``SourceMesh.material_spans``; None
    when the mesh has fewer than two materials (no material lines)."""
    spans = mesh.source.material_spans
    if len({index for index, _, _ in spans}) < 2:
        return None
    ids = np.zeros(len(mesh.faces), dtype=np.int32)
    for index, first, count in spans:
        ids[first:first + count] = index
    return ids


def _material_slots(mesh: RenderMesh) -> tuple[np.ndarray, np.ndarray]:
    ids = face_materials(mesh)
    if ids is None:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    slots, other = _paired_once(mesh)
    border = ids.take(slots // 3) != ids.take(other)
    return slots.compress(border), other.compress(border)


def material_edges(mesh: RenderMesh) -> np.ndarray:
    """Edges between faces of different materials."""
    return _primitives(mesh, _material_slots(mesh)[0])


def _edges_key(kind: str, crease_angle: float,
               what: str = "lines") -> tuple[str, str, float | None]:
    """Where ``derived`` keeps ``what`` ("lines": the primitives, "line faces": their faces)."""
    return (what, kind, float(crease_angle) if kind == "crease" else None)


def ready_edges(mesh: RenderMesh, kind: str, crease_angle: float = 60.0) -> np.ndarray | None:
    """The primitives of ``kind`` if they are computed, else None."""
    return mesh.derived.get(_edges_key(kind, crease_angle))


def line_edges(mesh: RenderMesh, kind: str, crease_angle: float = 60.0) -> np.ndarray:
    """The primitives of line ``kind`` ("crease", "boundary", "material", "intersection"),
    computed on first use and kept with the mesh."""
    key = _edges_key(kind, crease_angle)
    found = mesh.derived.get(key)
    if found is not None:
        return found
    if kind == "intersection":
        segments, faces = cached_crossings(mesh)
        result = np.ascontiguousarray(segments[:, [0, 0, 1, 1]], dtype=np.float32)
    else:
        if kind == "crease":
            slots, other = _crease_slots(mesh, crease_angle)
        elif kind == "boundary":
            slots, other = _boundary_slots(mesh)
        elif kind == "material":
            slots, other = _material_slots(mesh)
        else:
            raise ValueError(f"no line kind {kind!r}")
        result = _primitives(mesh, slots)
        faces = np.stack([slots // 3, other], axis=1).astype(np.int64)
    mesh.derived[_edges_key(kind, crease_angle, "line faces")] = faces
    mesh.derived[key] = result
    return result


#: Bumped when the intersection search's results change, so cached ones are not reused (the
#: mesh's key already changes with any change of core/geometry's source).
INTERSECTIONS_VERSION = 2


def cached_crossings(mesh: RenderMesh) -> tuple[np.ndarray, np.ndarray]:
    """The mesh's intersection segments and their faces (``intersections.crossing_faces``),
    from the prepared-mesh cache (``core/cache.py``: on disk, across runs and processes) when
    this mesh was searched before; a mesh not read from a file is searched every time."""
    from celviewer.core.cache import cached_arrays
    from celviewer.core.geometry.intersections import crossing_faces

    def search() -> dict[str, np.ndarray]:
        segments, faces = crossing_faces(mesh.positions, mesh.faces)
        return {"segments": segments, "faces": faces}

    found = cached_arrays(mesh.cache_key, "intersections", {"version": INTERSECTIONS_VERSION},
                          search)
    return found["segments"], found["faces"]


def line_faces(mesh: RenderMesh, kind: str, crease_angle: float = 60.0) -> np.ndarray | None:
    """(E, 2) the two faces each primitive of ``kind`` lies between (the one face twice for an
    open edge), once ``line_edges`` computed them; else None."""
    return mesh.derived.get(_edges_key(kind, crease_angle, "line faces"))


def _wanted(settings: Settings, looks: Iterable[Settings]) -> set[tuple[str, float]]:
    """(kind, crease angle) of every line type ``settings`` or a material's look turns on."""
    return {(kind, float(look.lines.crease_angle) if kind == "crease" else 0.0)
            for look in (settings, *looks) for kind in LINE_TYPES if getattr(look.lines, kind)}


def prepare(mesh: RenderMesh, settings: Settings, looks: Iterable[Settings] = ()) -> None:
    """Compute what ``settings`` (and the materials' ``looks``) need of ``mesh`` beyond the
    build (the line edges of every enabled type, smoothed normals), so the drawing thread
    only uploads. Call it where the mesh is loaded: the window's loading thread, or before
    an export."""
    from celviewer.core.geometry.smoothing import smooth_normals

    for kind, angle in _wanted(settings, looks):
        line_edges(mesh, kind, angle)
    smooth_normals(mesh, int(settings.smoothing.normals))


def missing(mesh: RenderMesh, settings: Settings, looks: Iterable[Settings] = ()) -> bool:
    """Whether ``prepare`` has work to do for these settings."""
    from celviewer.core.geometry.smoothing import ready_normals

    if any(ready_edges(mesh, kind, angle) is None for kind, angle in _wanted(settings, looks)):
        return True
    return ready_normals(mesh, int(settings.smoothing.normals)) is None
