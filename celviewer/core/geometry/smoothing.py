"""Smoothed shading normals, for clean bands on noisy (scanned) surfaces.

A scan's vertex normals carry the scanner's noise; quantised into cel bands, the noise
becomes islands of the neighbouring band. ``N`` Laplacian steps average each render
vertex's normal with its neighbours' over the mesh's edges: the positions, the faces and
so the silhouette never move, only the shading does. Render vertices split at a crease are
not joined by an edge, so creases stay sharp. Normals do not shrink the way positions do
under Laplacian smoothing (they are renormalised each step), so Taubin's counter-step is
not needed.

Computed once per (mesh, N) on the loading thread and kept in ``RenderMesh.derived``; the
renderer only picks up a result that is there.
"""

from __future__ import annotations

import numpy as np

from celviewer.core.meshdata import RenderMesh

#: Weight of the neighbours' average in each step.
STEP = 0.5


def _key(iterations: int) -> tuple[str, int]:
    return ("normals", int(iterations))


def laplacian_normals(normals: np.ndarray, faces: np.ndarray, iterations: int) -> np.ndarray:
    """``normals`` (V, 3) after ``iterations`` steps of n <- unit((1 - STEP) n + STEP mean(n_j))
    over the neighbours j of each vertex along the edges of ``faces``."""
    from scipy.sparse import coo_matrix

    count = len(normals)
    faces = np.asarray(faces, dtype=np.int64)
    rows = np.concatenate([faces[:, 0], faces[:, 1], faces[:, 2],
                           faces[:, 1], faces[:, 2], faces[:, 0]])
    cols = np.concatenate([faces[:, 1], faces[:, 2], faces[:, 0],
                           faces[:, 0], faces[:, 1], faces[:, 2]])
    adjacency = coo_matrix((np.ones(len(rows), dtype=np.float32), (rows, cols)),
                           shape=(count, count)).tocsr()
    adjacency.data[:] = 1.0  # an edge shared by two faces counts once
    degree = np.asarray(adjacency.sum(axis=1)).ravel()
    weight = (STEP / np.maximum(degree, 1.0)).astype(np.float32)[:, None]
    keep = np.where(degree > 0, 1.0 - STEP, 1.0).astype(np.float32)[:, None]
    result: np.ndarray = np.asarray(normals, dtype=np.float32).copy()
    for _ in range(int(iterations)):
        result = keep * result + weight * (adjacency @ result)
        length = np.linalg.norm(result, axis=1, keepdims=True)
        result /= np.maximum(length, 1e-12)
    return result


def smooth_normals(mesh: RenderMesh, iterations: int) -> np.ndarray:
    """The mesh's shading normals after ``iterations`` steps (its own for 0), computed once
    and kept with the mesh. Meant for the loading thread."""
    if iterations <= 0:
        return mesh.normals
    found = mesh.derived.get(_key(iterations))
    if found is None:
        found = laplacian_normals(mesh.normals, mesh.faces, iterations)
        mesh.derived[_key(iterations)] = found
    return found


def ready_normals(mesh: RenderMesh, iterations: int) -> np.ndarray | None:
    """The shading normals for ``iterations`` if they are computed, else None."""
    return mesh.normals if iterations <= 0 else mesh.derived.get(_key(iterations))
