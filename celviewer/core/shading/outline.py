"""Which triangles can draw an outline from this viewpoint, found on the CPU.

The outline geometry shaders (silhouette: edges between a front- and a back-facing
triangle, article 2.4.1; backface: the wireframe of back faces beside a front face,
2.4.2) decide per triangle in screen space. Run on every triangle they cost about a
plain draw on llvmpipe at a million triangles, where geometry shading runs on one
thread, while only a few thousand triangles emit anything.

So the renderer feeds them only the candidates: triangles whose own facing and a
neighbour's differ. Facing needs no projection per vertex. For the 3x4 matrix M of
the clip rows x, y, w, the screen-space signed area of a triangle in front of the
camera has the sign of ``plane . E``, where ``plane`` is the triangle's plane
``(n, -n . p0)`` and ``E`` the camera's homogeneous centre, M's null vector by
cofactors: ``(eye, 1)`` for a perspective camera, ``(direction, 0)`` for an
orthographic one. Planes are made once per mesh, so a new viewpoint costs one
(F, 4) matrix-vector product and a gather of neighbour facings.

The test is a superset: facings within a margin of edge-on count as both, and
edges the shader might treat as open (boundaries, non-manifold edges, neighbours of
opposite winding) always qualify; the shader still makes the exact decision, so the
picture is the one drawing every triangle gives. Where a vertex may lie behind the
camera (clip w <= 0) the screen-space sign no longer follows the plane, but the shaders'
rules there are simple (:func:`faces_near_the_eye`): a triangle with a vertex behind the
camera draws nothing, and a neighbour with one counts as facing away. So those faces are
left out, faces within a margin of w = 0 always go to the shader, and their neighbours'
edges qualify; a camera inside a huge mesh still sends only the faces that can draw.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

#: Facing within this share of edge-on counts as both front and back: covers the
#: geometry shader's float32 screen-space area for triangles down to about 0.1 px^2.
FACING_MARGIN = 2e-3
#: Clip w within this share of the largest |w| counts as at the camera's plane (either side).
W_MARGIN = 1e-5

OutlineMethod = Literal["silhouette", "backface"]
_CANDIDATE_BLOCK = 1 << 20  # faces per block in outline_candidates


def face_planes(cross: np.ndarray, origins: np.ndarray) -> np.ndarray:
    """(F, 4) float32 planes ``(n, -n . p0)`` from each face's ``(p1 - p0) x (p2 - p0)`` and
    ``p0``: unit ``n`` in the faces' winding, zero for faces without area (they fall within the
    margin, so the shader decides them)."""
    cross = np.asarray(cross, dtype=np.float32)
    length = np.sqrt(np.einsum("ij,ij->i", cross, cross))
    inverse = np.divide(1.0, length, out=np.zeros_like(length), where=length > 0.0)
    planes = np.empty((len(cross), 4), dtype=np.float32)
    normal = planes[:, :3]
    np.multiply(cross, inverse[:, None], out=normal)
    planes[:, 3] = -np.einsum("ij,ij->i", normal, np.asarray(origins, dtype=np.float32))
    return planes


def camera_centre(view_projection: np.ndarray) -> np.ndarray:
    """Unit homogeneous centre E of the camera, signed so that ``plane . E > 0`` exactly when
    the triangle is counter-clockwise (front-facing) on screen."""
    rows = np.asarray(view_projection, dtype=np.float64)[[0, 1, 3]]
    centre = np.array([(-1.0) ** column * np.linalg.det(np.delete(rows, column, axis=1))
                       for column in range(4)])
    norm = np.linalg.norm(centre)
    return centre / norm if norm > 0.0 else centre


def all_in_front(positions: np.ndarray, view_projection: np.ndarray, sphere_centre: np.ndarray,
                 radius: float) -> bool:
    """Whether every vertex has clip w > 0: by the bounding sphere when it settles it,
    otherwise vertex by vertex."""
    w_row = np.asarray(view_projection, dtype=np.float64)[3]
    reach = radius * float(np.linalg.norm(w_row[:3]))
    nearest = float(w_row[:3] @ sphere_centre + w_row[3]) - reach
    if nearest > 0.0:
        return True
    w = positions @ w_row[:3].astype(np.float32)
    return bool(len(w) == 0 or float(w.min()) + float(w_row[3]) > 0.0)


def faces_near_the_eye(positions: np.ndarray, faces: np.ndarray,
                       view_projection: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Per face: (near, behind). ``near``: a vertex within a margin of clip w = 0 or behind
    it, where the CPU's facing test is not the shader's; ``behind``: a vertex surely behind
    the camera, where the outline shaders emit nothing for the triangle. None when every
    vertex is clearly in front."""
    w_row = np.asarray(view_projection, dtype=np.float64)[3]
    w = positions @ w_row[:3].astype(np.float32)
    w += np.float32(w_row[3])
    margin = np.float32(W_MARGIN * max(float(np.abs(w).max(initial=0.0)), 1e-30))
    near_vertex = w <= margin
    if not near_vertex.any():
        return None
    near = near_vertex.take(faces).any(axis=1)
    behind = (w < -margin).take(faces).any(axis=1)
    return near, behind


def outline_candidates(planes: np.ndarray, neighbours: np.ndarray, view_projection: np.ndarray,
                       method: OutlineMethod,
                       near: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """Indices of the faces that can emit an outline edge, ascending; ``near``:
    :func:`faces_near_the_eye` where a vertex may lie behind the camera.

    ``neighbours`` (F, 3) int32: the face across edge k (corner k to k + 1), or -1 where the
    shader sees no neighbour of the same winding.
    """
    facing = planes @ camera_centre(view_projection).astype(np.float32)
    front = facing > -FACING_MARGIN
    back = facing < FACING_MARGIN
    del facing
    own, other = (front, back) if method == "silhouette" else (back, front)
    if near is not None:
        close, behind = near
        own &= ~close  # the plane's facing holds only clear of w = 0
        other |= close  # a neighbour there may count as facing away
    # a block of faces at a time: whole, the gathers of a 10M-triangle mesh's neighbours
    # would take 300 MB in the middle of its frame
    found = []
    for begin in range(0, len(own), _CANDIDATE_BLOCK):
        faces = np.flatnonzero(own[begin:begin + _CANDIDATE_BLOCK])
        across = neighbours[begin:begin + _CANDIDATE_BLOCK].take(faces, axis=0)
        # -1 picks the last face; "open" overrides whatever it says
        emits = other.take(across)
        emits |= across < 0
        found.append(faces.compress(emits.any(axis=1)) + begin)
    chosen = np.concatenate(found) if found else np.zeros(0, dtype=np.intp)
    if near is None:
        return chosen
    # faces at w = 0 go to the shader as they are; those surely behind it draw nothing
    undecided = np.flatnonzero(close & ~behind)
    return np.union1d(chosen, undecided)
