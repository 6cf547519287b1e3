"""Framing a mesh by what the camera sees of it: its vertices' projected bounds, not the
unit sphere round it.

A mesh is normalised into the unit sphere, so framing the sphere fits every mesh, but a
long or flat one (a fox seen from the side, a helmet on its plinth) then fills half the
frame. Here the camera keeps its direction and moves so that the vertices' projection fills
``FRAME_FILL`` of the frame's limiting dimension, centred.

Everything is computed from the vertices' support function ``h(v) = max p.v`` (a few dot
products per vertex): in perspective, a vertex ``p`` is inside the horizontal half-angle
``atan(k)`` of an eye at ``(a, b)`` (right, forward coordinates) when
``|p.r - a| <= k (p.f - b)``, which bounds ``a - k b`` by ``h(r - k f)`` and ``-a - k b`` by
``h(-r - k f)``; the nearest eye meeting both is where both are equal.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from celviewer.core.render.camera import frame, look_at, orbit_direction
from celviewer.options import CameraSettings

if TYPE_CHECKING:
    from celviewer.core.meshdata import DerivedKey, RenderMesh

#: The share of the frame's limiting dimension a framed mesh's vertices fill: the rest is
#: room for the outline and a margin (f3d and Blender's View Selected leave about as much).
FRAME_FILL = 0.9

#: Rows of vertices per block of the support sums: small enough to stay in the CPU cache.
_CHUNK = 1 << 15

#: The hull of a mesh of more vertices is taken over every n-th of them: the hull of 10M
#: vertices takes seconds, and a scan that dense misses its hull by a hair.
HULL_VERTICES = 2_000_000
#: Framing looks at the vertices themselves below this many: their support sums cost less
#: than importing scipy for a hull (0.85 s on the shared machine), which a still of a plain
#: mesh otherwise never imports.
HULL_FROM = 50_000
#: Qhull takes at most this many points at once (about 600 bytes each while it works):
#: the hull of more is that of their blocks' hulls' vertices.
HULL_BLOCK = 50_000


def _basis(azimuth: float, elevation: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The camera's right, up and forward unit vectors, as ``camera.look_at`` makes them."""
    forward = -orbit_direction(azimuth, elevation)
    view = look_at(np.zeros(3), forward, np.array([0.0, 1.0, 0.0]))
    return view[0, :3], view[1, :3], forward


def support(points: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """``max(points @ d)`` for each row ``d`` of ``directions`` (shape ``(K,)``), a column
    at a time in blocks: on millions of vertices a (N, K) product costs far more in memory
    traffic than the sums."""
    directions = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    best = np.full(len(directions), -np.inf)
    for begin in range(0, len(points), _CHUNK):
        block = np.asarray(points[begin:begin + _CHUNK], dtype=np.float64)
        x, y, z = block[:, 0], block[:, 1], block[:, 2]
        for k, (dx, dy, dz) in enumerate(directions):
            best[k] = max(best[k], float((x * dx + y * dy + z * dz).max()))
    return best


def hull_points(points: np.ndarray) -> np.ndarray:
    """The convex hull's vertices (the same bounds from every side), or the points
    themselves where they have no hull (all in a plane or on a line) or are mostly on it.
    Qhull holds about 600 bytes a point while it works (the hull of the 1.7M points of a
    10M-triangle sphere, all on its hull, took 1 GB and 24 s), so it takes ``HULL_BLOCK``
    points at a time, and then the blocks' hulls' vertices; where the first block is mostly
    on its hull (a sphere's vertices) the points are framed as they are (the same bounds)."""
    from scipy.spatial import ConvexHull, QhullError

    candidates = points
    try:
        while len(candidates) > HULL_BLOCK:
            kept = []
            blocks = -(-len(candidates) // HULL_BLOCK)
            for first in range(blocks):
                # every n-th point: each block has the whole shape's hull, not a patch's
                block = np.asarray(candidates[first::blocks], dtype=np.float64)
                kept.append(block[ConvexHull(block).vertices])
                if len(kept[-1]) > len(block) // 2:
                    return candidates
            candidates = np.concatenate(kept)
        candidates = np.asarray(candidates, dtype=np.float64)
        return candidates[ConvexHull(candidates).vertices]
    except (QhullError, ValueError):
        return np.asarray(points)


def framing_points(mesh: RenderMesh) -> np.ndarray:
    """The vertices framing looks at: ``mesh``'s convex hull (a few hundred to a few
    thousand points, found once and kept with the mesh), or its vertices where they are
    fewer than ``HULL_FROM`` (the same bounds)."""
    if len(mesh.positions) < HULL_FROM:
        return np.asarray(mesh.positions)
    kept = mesh.derived.get(_HULL_KEY)
    if kept is None:
        positions = mesh.positions
        stride = -(-len(positions) // HULL_VERTICES)
        kept = hull_points(positions[::stride] if stride > 1 else positions)
        mesh.derived[_HULL_KEY] = kept
    return kept


_HULL_KEY: DerivedKey = ("framing hull", 0)


def _tangents(fov: float, aspect: float, fill: float) -> tuple[float, float]:
    """The horizontal and vertical half-angle tangents the framed vertices may reach."""
    half_y = math.tan(math.radians(fov) / 2.0)
    return fill * half_y * aspect, fill * half_y


def frame_points(camera: CameraSettings, points: np.ndarray, aspect: float,
                 fill: float = FRAME_FILL) -> None:
    """Move ``camera`` along its own direction and sideways so that ``points`` fill
    ``fill`` of the frame's limiting dimension, centred in it; the target (the orbit's
    pivot) goes to the points' middle depth on the view axis."""
    if len(points) == 0:
        return
    right, up, forward = _basis(camera.azimuth, camera.elevation)
    depth_far, depth_near = support(points, np.array([forward, -forward]))
    middle = 0.5 * (depth_far - depth_near)
    if camera.projection == "orthographic":
        hi_r, lo_r, hi_u, lo_u = support(points, np.array([right, -right, up, -up]))
        half_height = max((hi_u + lo_u) / 2.0, (hi_r + lo_r) / 2.0 / aspect) / fill
        distance = max(half_height, 1e-6) / math.tan(math.radians(camera.fov) / 2.0)
        target = (right * (hi_r - lo_r) / 2.0 + up * (hi_u - lo_u) / 2.0 + forward * middle)
    else:
        kx, ky = _tangents(camera.fov, aspect, fill)
        m1, m2, n1, n2 = support(points, np.array([right - kx * forward, -right - kx * forward,
                                                   up - ky * forward, -up - ky * forward]))
        # the nearest eye that fits each dimension; the farther of the two fits both
        eye_forward = min(-(m1 + m2) / (2.0 * kx), -(n1 + n2) / (2.0 * ky))
        depth = points @ forward - eye_forward
        eye = (right * _centred(points @ right, depth) + up * _centred(points @ up, depth)
               + forward * eye_forward)
        distance = max(middle - eye_forward, 1e-6)
        target = eye + forward * distance
    camera.target = (float(target[0]), float(target[1]), float(target[2]))
    camera.distance = float(distance)


def frame_mesh(camera: CameraSettings, mesh: RenderMesh | None, aspect: float) -> None:
    """Frame ``mesh`` from the camera's direction (its projected bounds), or the unit sphere
    where there is no mesh."""
    if mesh is None:
        frame(camera, aspect)
    else:
        frame_points(camera, framing_points(mesh), aspect)


def _centred(across: np.ndarray, depth: np.ndarray) -> float:
    """The sideways eye position that centres points at ``across`` (sideways) and ``depth``
    (in front of the eye) in a perspective view: where the largest and smallest ``(across -
    a) / depth`` cancel, found by bisection (their sum falls as ``a`` grows)."""
    low, high = float(across.min()), float(across.max())
    for _ in range(60):
        middle = 0.5 * (low + high)
        slopes = (across - middle) / depth
        if slopes.max() + slopes.min() > 0.0:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)


def frame_turn(camera: CameraSettings, points: np.ndarray, aspect: float,
               degrees: Sequence[float], fill: float = FRAME_FILL) -> None:
    """One framing for every view of a turntable (``degrees`` added to the azimuth), so
    the object does not breathe: the target is the bounds' centre, where the turntable's
    axis passes, and the distance the one the widest view needs to fill ``fill``."""
    if len(points) == 0:
        return
    centre = np.asarray(points.min(axis=0) + points.max(axis=0), dtype=np.float64) / 2.0
    relative = np.asarray(points, dtype=np.float64) - centre
    kx, ky = _tangents(camera.fov, aspect, fill)
    directions = []
    for offset in degrees:
        right, up, forward = _basis(camera.azimuth + offset, camera.elevation)
        if camera.projection == "orthographic":
            directions += [right / aspect, -right / aspect, up, -up]
        else:  # |x| <= k (z + distance) for each vertex, x sideways and z in depth
            directions += [right / kx - forward, -right / kx - forward,
                           up / ky - forward, -up / ky - forward]
    reach = float(support(relative, np.array(directions)).max())
    if camera.projection == "orthographic":
        distance = reach / fill / math.tan(math.radians(camera.fov) / 2.0)
    else:
        distance = reach
    camera.target = (float(centre[0]), float(centre[1]), float(centre[2]))
    camera.distance = float(max(distance, 1e-6))
