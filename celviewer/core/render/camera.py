"""Camera maths (pure numpy): orbit, pan, zoom, framing, projections.

Matrices are row-major numpy arrays acting on column vectors (``clip = P @ V @ p``);
upload them to GLSL with :func:`gl_bytes`, which transposes into the column-major
layout OpenGL expects. Conventions follow Blender and f3d: Y is up, azimuth turns
around Y, and azimuth 0, elevation 0 looks at the target from +Z.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from celviewer.options import CameraSettings, spec

#: The mesh is normalised into the unit sphere, so the scene radius is 1.
SCENE_RADIUS = 1.0
#: The wheel's reach: the distance slider's range.
MIN_DISTANCE, MAX_DISTANCE = spec("camera.distance").gui_range
MAX_ELEVATION = 89.9
#: Where a freshly opened mesh is seen from (and Home returns to): a three-quarter front
#: view from above. The front is +Z (glTF's convention), so azimuth 0 faces it squarely.
FIRST_AZIMUTH, FIRST_ELEVATION = -35.0, 20.0


def gl_bytes(matrix: np.ndarray) -> bytes:
    """Bytes of a 4x4 matrix in OpenGL's column-major order."""
    return np.ascontiguousarray(matrix.T, dtype="f4").tobytes()


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    f = 1.0 / math.tan(math.radians(fov_y_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(half_height: float, aspect: float, near: float, far: float) -> np.ndarray:
    half_width = half_height * aspect
    m = np.identity(4)
    m[0, 0] = 1.0 / half_width
    m[1, 1] = 1.0 / half_height
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return m


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` of two 3-vectors, the same products and differences: numpy's general
    cross cost 24 us a call here, and the window makes the camera's matrices several times a
    frame."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    forward = target - eye
    forward = forward / np.linalg.norm(forward)
    right = _cross(forward, up)
    right = right / np.linalg.norm(right)
    true_up = _cross(right, forward)
    m = np.identity(4)
    m[0, :3], m[1, :3], m[2, :3] = right, true_up, -forward
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def orbit_direction(azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """Unit vector from the target toward the eye."""
    az, el = math.radians(azimuth_deg), math.radians(elevation_deg)
    return np.array([math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az)])


def framing_distance(fov_y_deg: float, aspect: float, radius: float = SCENE_RADIUS,
                     margin: float = 1.08) -> float:
    """Distance at which a sphere of ``radius`` fits the narrower field of view."""
    half_y = math.radians(fov_y_deg) / 2.0
    half_x = math.atan(math.tan(half_y) * aspect)
    return margin * radius / math.sin(min(half_x, half_y))


@dataclass
class CameraMatrices:
    view: np.ndarray
    projection: np.ndarray
    eye: np.ndarray

    @property
    def view_projection(self) -> np.ndarray:
        product: np.ndarray = self.projection @ self.view
        return product


def camera_matrices(camera: CameraSettings, aspect: float) -> CameraMatrices:
    """View and projection for an orbit camera; near and far hug the unit sphere
    so that depth precision is spent where the mesh is."""
    target = np.asarray(camera.target, dtype=float)
    eye = target + camera.distance * orbit_direction(camera.azimuth, camera.elevation)
    view = look_at(eye, target, np.array([0.0, 1.0, 0.0]))
    reach = float(np.linalg.norm(eye)) + SCENE_RADIUS * 1.5
    near = camera.distance - float(np.linalg.norm(target)) - SCENE_RADIUS * 1.5
    if camera.projection == "orthographic":
        # nothing is behind an orthographic eye: a near plane behind it keeps a mesh framed
        # closer than its own depth whole
        far = max(reach, near * 2.0)
        half_height = camera.distance * math.tan(math.radians(camera.fov) / 2.0)
        projection = orthographic(half_height, aspect, near, far)
    else:
        near = max(near, camera.distance * 0.01)
        far = max(reach, near * 2.0)
        projection = perspective(camera.fov, aspect, near, far)
    return CameraMatrices(view, projection, eye)


def orbit(camera: CameraSettings, d_azimuth: float, d_elevation: float) -> None:
    camera.azimuth = (camera.azimuth + d_azimuth + 180.0) % 360.0 - 180.0
    camera.elevation = float(np.clip(camera.elevation + d_elevation, -MAX_ELEVATION, MAX_ELEVATION))


def pan(camera: CameraSettings, dx_px: float, dy_px: float, viewport_height_px: float) -> None:
    """Move the target so the point under the cursor follows it (at target depth)."""
    world_per_px = 2.0 * camera.distance * math.tan(math.radians(camera.fov) / 2.0)
    world_per_px /= max(viewport_height_px, 1.0)
    view = look_at(np.zeros(3), -orbit_direction(camera.azimuth, camera.elevation),
                   np.array([0.0, 1.0, 0.0]))
    right, up = view[0, :3], view[1, :3]
    target = np.asarray(camera.target) - right * dx_px * world_per_px + up * dy_px * world_per_px
    camera.target = (float(target[0]), float(target[1]), float(target[2]))


def zoom(camera: CameraSettings, steps: float) -> None:
    """Wheel zoom: each step moves 10 % closer (positive) or farther (negative)."""
    camera.distance = float(np.clip(camera.distance * 0.9**steps, MIN_DISTANCE, MAX_DISTANCE))


def frame(camera: CameraSettings, aspect: float) -> None:
    """Centre the unit sphere and fit it, keeping the viewing direction."""
    camera.target = (0.0, 0.0, 0.0)
    camera.distance = framing_distance(camera.fov, aspect)


def reset(camera: CameraSettings, aspect: float, zoom_factor: float = 1.0) -> None:
    """The first view: three-quarter front from above, framed (``zoom_factor`` 2 is twice
    as close, so the object covers four times the area)."""
    camera.azimuth, camera.elevation = FIRST_AZIMUTH, FIRST_ELEVATION
    frame(camera, aspect)
    camera.distance = camera.distance / zoom_factor


def key_light_vector(camera: CameraSettings) -> tuple[float, float, float]:
    """The default key light for a camera: from above the camera and a little to its
    right, so the side of the object the camera sees is lit."""
    toward_eye = orbit_direction(camera.azimuth, camera.elevation)
    view = look_at(np.zeros(3), -toward_eye, np.array([0.0, 1.0, 0.0]))
    right, up = view[0, :3], view[1, :3]
    vector = 0.75 * toward_eye + 0.5 * up + 0.3 * right
    vector = vector / np.linalg.norm(vector)
    return (float(vector[0]), float(vector[1]), float(vector[2]))


def project(points: np.ndarray, view_projection: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """World points (N, 3) to window pixels (N, 2), origin at the top left, y down."""
    homogeneous = np.c_[points, np.ones(len(points))] @ view_projection.T
    ndc = homogeneous[:, :3] / homogeneous[:, 3:4]
    x = (ndc[:, 0] * 0.5 + 0.5) * size[0]
    y = (1.0 - (ndc[:, 1] * 0.5 + 0.5)) * size[1]
    pixels: np.ndarray = np.c_[x, y]
    return pixels


def unproject_ray(pixel: tuple[float, float], view_projection: np.ndarray,
                  size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Origin and unit direction of the ray under a window pixel (top-left origin)."""
    x_ndc = 2.0 * pixel[0] / size[0] - 1.0
    y_ndc = 1.0 - 2.0 * pixel[1] / size[1]
    inverse = np.linalg.inv(view_projection)
    near = inverse @ np.array([x_ndc, y_ndc, -1.0, 1.0])
    far = inverse @ np.array([x_ndc, y_ndc, 1.0, 1.0])
    near, far = near[:3] / near[3], far[:3] / far[3]
    direction = far - near
    return near, direction / np.linalg.norm(direction)
