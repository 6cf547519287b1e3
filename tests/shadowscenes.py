"""Scenes for the cast-shadow tests, written by the tests themselves (OBJ + MTL, one material
per part), and the geometry to check their pictures against: where each pixel's ray meets
the floor, and whether that point sees the light past a sphere or a box."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from celviewer.core.io import load_mesh
from celviewer.core.render.camera import camera_matrices
from celviewer.options import Settings

#: The floor's top, its half size, and the parts' sizes, in the file's units.
FLOOR_Y = -0.5
FLOOR_HALF = 1.0
SPHERE_CENTER = (0.0, 0.15, 0.0)
SPHERE_RADIUS = 0.35
CUBE_HALF = 0.3


def write_scene(path: Path, parts: list[tuple[str, object]]) -> Path:
    """An OBJ of ``parts`` ((material name, trimesh mesh)), each part in its material, with
    an MTL of white materials beside it."""
    lines = [f"mtllib {path.stem}.mtl"]
    offset = 1
    for name, mesh in parts:
        lines += [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in mesh.vertices]
        lines.append(f"usemtl {name}")
        lines += [f"f {a} {b} {c}" for a, b, c in np.asarray(mesh.faces) + offset]
        offset += len(mesh.vertices)
    path.write_text("\n".join(lines) + "\n")
    path.with_suffix(".mtl").write_text("".join(f"newmtl {name}\nKd 1 1 1\n"
                                                for name, _mesh in parts))
    return path


def floor_part():
    import trimesh

    floor = trimesh.creation.box(extents=[2 * FLOOR_HALF, 0.02, 2 * FLOOR_HALF])
    floor.apply_translation([0.0, FLOOR_Y - 0.01, 0.0])
    return floor


def sphere_part(subdivisions: int = 4):
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=subdivisions, radius=SPHERE_RADIUS)
    sphere.apply_translation(SPHERE_CENTER)
    return sphere


def cube_part():
    import trimesh

    cube = trimesh.creation.box(extents=[2 * CUBE_HALF] * 3)
    cube.apply_translation([0.0, FLOOR_Y + CUBE_HALF, 0.0])  # resting on the floor
    return cube


@dataclass
class Scene:
    """A loaded scene and the file -> world map the loader applied (``(p - center) * scale``)."""

    mesh: object
    center: np.ndarray
    scale: float

    def world(self, point) -> np.ndarray:
        return (np.asarray(point, dtype=np.float64) - self.center) * self.scale

    def length(self, value: float) -> float:
        return value * self.scale


def load_scene(path: Path) -> Scene:
    mesh = load_mesh(path)
    return Scene(mesh, np.asarray(mesh.source.center, dtype=np.float64), float(mesh.source.scale))


def pixel_rays(settings: Settings, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel centre's ray (origins, unit directions), (H, W, 3) each, top row first."""
    width, height = size
    matrices = camera_matrices(settings.camera, width / height)
    inverse = np.linalg.inv(matrices.view_projection)
    x = (np.arange(width) + 0.5) / width * 2.0 - 1.0
    y = 1.0 - (np.arange(height) + 0.5) / height * 2.0
    ndc_x, ndc_y = np.meshgrid(x, y)
    def unproject(depth: float) -> np.ndarray:
        points = np.stack([ndc_x, ndc_y, np.full_like(ndc_x, depth), np.ones_like(ndc_x)], -1)
        world = points @ inverse.T
        return world[..., :3] / world[..., 3:4]
    near, far = unproject(-1.0), unproject(1.0)
    direction = far - near
    return near, direction / np.linalg.norm(direction, axis=-1, keepdims=True)


def floor_points(scene: Scene, settings: Settings, size: tuple[int, int]) \
        -> tuple[np.ndarray, np.ndarray]:
    """Where each pixel's ray meets the floor's top (H, W, 3), and whether it does, inside
    the floor."""
    origins, directions = pixel_rays(settings, size)
    height = scene.world((0.0, FLOOR_Y, 0.0))[1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (height - origins[..., 1]) / directions[..., 1]
    points = origins + directions * t[..., None]
    half = scene.length(FLOOR_HALF)
    center = scene.world((0.0, FLOOR_Y, 0.0))
    inside = (t > 0) & (np.abs(points[..., 0] - center[0]) < half) & \
        (np.abs(points[..., 2] - center[2]) < half)
    return points, inside


def ray_hits_sphere(origins: np.ndarray, directions: np.ndarray, center: np.ndarray,
                    radius: float, reach: np.ndarray | float = np.inf) -> np.ndarray:
    """Whether each ray meets the sphere ahead of its origin, within ``reach``."""
    offset = origins - center
    b = np.einsum("...i,...i->...", offset, directions)
    c = np.einsum("...i,...i->...", offset, offset) - radius * radius
    disc = b * b - c
    root = np.sqrt(np.maximum(disc, 0.0))
    near = -b - root
    far = -b + root
    ahead = np.where(near > 0, near, far)
    return (disc > 0) & (far > 0) & (ahead < reach)


def ray_hits_box(origins: np.ndarray, directions: np.ndarray, low: np.ndarray,
                 high: np.ndarray) -> np.ndarray:
    """Whether each ray meets the axis-aligned box ahead of its origin (slab test)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (low - origins) / directions
        t2 = (high - origins) / directions
    near = np.nanmax(np.minimum(t1, t2), axis=-1)
    far = np.nanmin(np.maximum(t1, t2), axis=-1)
    return (far >= np.maximum(near, 0.0))


def inside_torus(points: np.ndarray, major: float, minor: float) -> np.ndarray:
    """Whether points are inside a ring about the y axis (radii ``major`` and ``minor``)."""
    ring = np.sqrt(points[..., 0] ** 2 + points[..., 2] ** 2) - major
    return ring * ring + points[..., 1] ** 2 < minor * minor


def march_torus(origins: np.ndarray, directions: np.ndarray, major: float, minor: float,
                reach: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """The first distance along each ray at which it is inside the ring (to ``step``,
    refined by halving), and whether it gets there within ``reach``."""
    shape = origins.shape[:-1]
    hit = np.zeros(shape, dtype=bool)
    distance = np.full(shape, np.inf)
    t = 0.0
    while t < reach and not hit.all():
        inside = inside_torus(origins + directions * t, major, minor) & ~hit
        distance[inside], hit = t, hit | inside
        t += step
    low, high = np.maximum(distance - step, 0.0), distance
    for _ in range(12):
        middle = np.where(hit, (low + high) / 2, 0.0)
        inside = inside_torus(origins + directions * middle[..., None], major, minor)
        high, low = np.where(inside, middle, high), np.where(inside, low, middle)
    return np.where(hit, high, np.inf), hit


def torus_normals(points: np.ndarray, major: float, minor: float) -> np.ndarray:
    ring = np.sqrt(points[..., 0] ** 2 + points[..., 2] ** 2)
    scale = 1.0 - major / np.maximum(ring, 1e-9)
    normals = np.stack([points[..., 0] * scale, points[..., 1], points[..., 2] * scale], -1)
    return normals / np.linalg.norm(normals, axis=-1, keepdims=True)
