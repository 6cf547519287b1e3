"""Window-free input logic: the viewport drag state machine and the maths of
picking and dragging lights (the keys are in :mod:`celviewer.app.actions`).

Everything here works in viewport pixels (origin at the viewport's top left,
y down, logical pixels like the mouse events) and edits the settings tree
directly; nothing imports a window or GL, so it is unit-tested as is.
Conventions follow Blender and f3d: left drag orbits (grab the object and turn
it), middle or shift+left drag pans, the wheel zooms toward the target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Literal

import numpy as np

from celviewer.core.render import camera as camera_math
from celviewer.options import CameraSettings, Light, Settings, spec

# --- tuning ------------------------------------------------------------------------------------

#: Orbit speed: degrees of azimuth or elevation per pixel dragged.
ORBIT_DEGREES_PER_PIXEL = 0.4
#: Right drag zoom: wheel steps per pixel dragged (up zooms in).
ZOOM_STEPS_PER_PIXEL = 0.02
#: A press and release closer than this is a click, not a drag.
CLICK_SLOP_PIXELS = 3.0
#: How close to a handle a press must be to grab it.
PICK_RADIUS_PIXELS = 10.0
#: The directional-light trackball, as a fraction of the viewport's smaller side.
TRACKBALL_RADIUS_FRACTION = 0.38
#: Each wheel step while a positional light is held scales its radius by this.
RADIUS_WHEEL_FACTOR = 1.1
#: Bounds for the wheel and the panels' sliders, from the options' declared GUI ranges.
MIN_LIGHT_RADIUS, MAX_LIGHT_RADIUS = spec("lights.radius").gui_range
MAX_OUTLINE_WIDTH = spec("outline.width").gui_range[1]


# --- help ----------------------------------------------------------------------------------------

#: Mouse gestures, for the help overlay.
MOUSE_HELP: tuple[tuple[str, str], ...] = (
    ("Left drag", "Orbit (turn the object)"),
    ("Middle drag, Shift+left drag", "Pan"),
    ("Wheel, right drag", "Zoom"),
    ("Click a light", "Select it"),
    ("Drag a light", "Move it in the plane facing you"),
    ("Ctrl+drag a light", "Move it toward or away from you"),
    ("Wheel while dragging a light", "Change its radius"),
    ("Drag the square on a radius", "Change the radius"),
    ("Drag a sun handle on the ball", "Turn a directional light"),
    ("Alt+click the model", "Find its material in the Materials section"),
    ("Drop a file on the window", "Open a mesh, texture, ramp, session or look"),
)


# --- the camera seen through a viewport ---------------------------------------------------------


@dataclass(frozen=True)
class ViewportView:
    """An orbit camera looking through a viewport of ``size`` pixels."""

    camera: CameraSettings
    size: tuple[int, int]
    view_projection: np.ndarray
    eye: np.ndarray
    right: np.ndarray
    up: np.ndarray
    forward: np.ndarray

    @classmethod
    def of(cls, camera: CameraSettings, size: tuple[int, int]) -> ViewportView:
        width, height = max(int(size[0]), 1), max(int(size[1]), 1)
        matrices = camera_math.camera_matrices(camera, width / height)
        view = matrices.view
        return cls(camera, (width, height), matrices.view_projection, matrices.eye,
                   view[0, :3].copy(), view[1, :3].copy(), -view[2, :3].copy())

    @property
    def centre(self) -> np.ndarray:
        return np.array([self.size[0] / 2.0, self.size[1] / 2.0])

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World points (N, 3) to pixels (N, 2), and whether each is in front of the eye."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        clip = np.c_[points, np.ones(len(points))] @ self.view_projection.T
        in_front = clip[:, 3] > 1e-9
        w = np.where(in_front, clip[:, 3], 1.0)
        ndc = clip[:, :2] / w[:, None]
        pixels = np.c_[(ndc[:, 0] * 0.5 + 0.5) * self.size[0],
                       (0.5 - ndc[:, 1] * 0.5) * self.size[1]]
        return pixels, in_front

    def ray(self, pixel: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
        return camera_math.unproject_ray(pixel, self.view_projection, self.size)

    def world_per_pixel(self, point: np.ndarray) -> float:
        """How far one pixel of mouse motion is, in world units, at ``point``'s depth."""
        tan_half = math.tan(math.radians(self.camera.fov) / 2.0)
        if self.camera.projection == "orthographic":
            depth = self.camera.distance
        else:
            depth = max(float(np.dot(np.asarray(point) - self.eye, self.forward)), 1e-6)
        return 2.0 * depth * tan_half / self.size[1]

    def to_camera(self, vector: np.ndarray) -> np.ndarray:
        """A world direction in camera axes (x right, y up, z toward the eye)."""
        return np.array([vector @ self.right, vector @ self.up, -(vector @ self.forward)])

    def from_camera(self, vector: np.ndarray) -> np.ndarray:
        return vector[0] * self.right + vector[1] * self.up - vector[2] * self.forward

    @property
    def trackball_radius(self) -> float:
        return TRACKBALL_RADIUS_FRACTION * min(self.size)


@dataclass
class Viewport:
    """The scene's rectangle in the window, in logical pixels."""

    x: float
    y: float
    width: float
    height: float

    def contains(self, x: float, y: float) -> bool:
        return self.x <= x < self.x + self.width and self.y <= y < self.y + self.height

    def local(self, x: float, y: float) -> tuple[float, float]:
        return (x - self.x, y - self.y)

    @property
    def size(self) -> tuple[int, int]:
        return (max(int(self.width), 1), max(int(self.height), 1))


def intersect_plane(origin: np.ndarray, direction: np.ndarray, point: np.ndarray,
                    normal: np.ndarray) -> np.ndarray | None:
    """Where a ray meets a plane, or None if it runs parallel to it."""
    denominator = float(direction @ normal)
    if abs(denominator) < 1e-12:
        return None
    t = float((point - origin) @ normal) / denominator
    return origin + t * direction


def trackball_point(view: ViewportView, pixel: tuple[float, float], *,
                    back: bool = False) -> np.ndarray:
    """The unit vector (camera axes) under ``pixel`` on the directional-light trackball.

    Inside the ball the mapping is the orthographic view of a sphere, so a handle
    follows the cursor exactly; outside it the point keeps turning past the rim
    onto the other half (one more ball radius reaches straight behind), so every
    direction can be reached in one drag. ``back`` reads the ball's back half under the
    cursor (a handle grabbed there, a back or rim light): the front half's point would
    turn the light the mirror way, away from the cursor.
    """
    point = _front_trackball_point(view, pixel)
    if back:
        point[2] = -point[2]
    return point


def _front_trackball_point(view: ViewportView, pixel: tuple[float, float]) -> np.ndarray:
    offset = (np.asarray(pixel, dtype=float) - view.centre) / view.trackball_radius
    offset[1] = -offset[1]
    length = float(np.linalg.norm(offset))
    if length <= 1.0:
        return np.array([offset[0], offset[1], math.sqrt(max(1.0 - length * length, 0.0))])
    angle = min(math.pi / 2.0 * length, math.pi)  # from the view axis: 90 degrees at the rim
    planar = offset / length
    return np.array([planar[0] * math.sin(angle), planar[1] * math.sin(angle), math.cos(angle)])


def trackball_pixel(view: ViewportView, direction: np.ndarray) -> tuple[np.ndarray, bool]:
    """Where a world direction's handle sits on the trackball, and whether it faces us."""
    local = view.to_camera(np.asarray(direction, dtype=float))
    length = float(np.linalg.norm(local))
    if length == 0.0:
        return view.centre.copy(), True
    local /= length
    pixel = view.centre + view.trackball_radius * np.array([local[0], -local[1]])
    return pixel, bool(local[2] >= 0.0)


def rotate_between(start: np.ndarray, end: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``vector`` turned by the shortest rotation that takes unit ``start`` to unit ``end``."""
    axis = np.cross(start, end)
    sine = float(np.linalg.norm(axis))
    cosine = float(np.clip(start @ end, -1.0, 1.0))
    if sine < 1e-12:
        if cosine > 0.0:
            return np.asarray(vector, dtype=float).copy()
        # Half a turn: about any axis perpendicular to start.
        helper = np.array([1.0, 0.0, 0.0]) if abs(start[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        axis = np.cross(start, helper)
        sine = 0.0
    axis = axis / np.linalg.norm(axis)
    angle = math.atan2(sine, cosine)
    # Rodrigues' rotation formula.
    return (vector * math.cos(angle) + np.cross(axis, vector) * math.sin(angle)
            + axis * (axis @ vector) * (1.0 - math.cos(angle)))


# --- light handles -------------------------------------------------------------------------------

HandlePart = Literal["move", "radius", "rotate"]


@dataclass(frozen=True)
class Handle:
    """A grabbable point of a light gizmo, in viewport pixels."""

    light: int
    part: HandlePart
    pixel: tuple[float, float]
    facing: bool = True  # False: behind the eye (point light) or the trackball's back half


def radius_handle_point(view: ViewportView, light: Light) -> np.ndarray:
    """The world point of a positional light's radius handle: on its radius circle
    (the circle facing the camera), to the right of the light, or wherever round the
    circle it first falls inside the viewport, so that it can always be grabbed."""
    centre = np.asarray(light.vector, dtype=float)
    diagonal = math.sqrt(0.5)
    directions = [view.right, view.up, -view.right, -view.up,
                  (view.right + view.up) * diagonal, (view.up - view.right) * diagonal,
                  (-view.right - view.up) * diagonal, (view.right - view.up) * diagonal]
    candidates = np.array([centre + direction * light.radius for direction in directions])
    pixels, in_front = view.project(candidates)
    inside = in_front & (pixels[:, 0] >= 0) & (pixels[:, 0] < view.size[0]) \
        & (pixels[:, 1] >= 0) & (pixels[:, 1] < view.size[1])
    return candidates[int(np.argmax(inside))] if inside.any() else candidates[0]


def light_handles(lights: list[Light], view: ViewportView, selected: int | None) -> list[Handle]:
    """Every handle the gizmos show; the radius handle only for the selected light."""
    handles: list[Handle] = []
    for index, light in enumerate(lights):
        if light.kind == "point":
            pixels, in_front = view.project(np.array([light.vector]))
            if not in_front[0]:
                continue
            handles.append(Handle(index, "move", (float(pixels[0, 0]), float(pixels[0, 1]))))
            if index == selected:
                pixels, in_front = view.project(radius_handle_point(view, light)[None])
                if in_front[0]:
                    handles.append(Handle(index, "radius",
                                          (float(pixels[0, 0]), float(pixels[0, 1]))))
        else:
            pixel, facing = trackball_pixel(view, np.asarray(light.vector, dtype=float))
            handles.append(Handle(index, "rotate", (float(pixel[0]), float(pixel[1])), facing))
    return handles


def pick_handle(handles: list[Handle], pixel: tuple[float, float],
                selected: int | None = None) -> Handle | None:
    """The handle nearest to ``pixel`` within the pick radius. Radius handles and
    the selected light win ties, so a light's own handles stay reachable."""
    best: tuple[float, int, Handle] | None = None
    for handle in handles:
        distance = math.dist(handle.pixel, pixel)
        if distance > PICK_RADIUS_PIXELS:
            continue
        priority = 0 if handle.part == "radius" else (1 if handle.light == selected else 2)
        priority += 0 if handle.facing else 3
        key = (distance + priority * 0.5, priority, handle)
        if best is None or key[:2] < best[:2]:
            best = key
    return best[2] if best else None


# --- dragging ------------------------------------------------------------------------------------


class DragMode(Enum):
    ORBIT = "orbit"
    PAN = "pan"
    ZOOM = "zoom"
    MOVE_LIGHT = "move light"
    LIGHT_RADIUS = "light radius"
    ROTATE_LIGHT = "rotate light"


MouseButton = Literal["left", "middle", "right"]
#: moderngl-window's mouse button numbers (``MouseButtons``, every backend's) by name.
BUTTON_NAMES: dict[int, MouseButton] = {1: "left", 3: "middle", 2: "right"}


@dataclass
class _Drag:
    mode: DragMode
    press: tuple[float, float]
    last: tuple[float, float]
    light: int | None = None
    moved: bool = False
    # MOVE_LIGHT: where the light and the cursor were when the drag (re)started.
    depth: bool = False
    anchor_position: np.ndarray | None = None
    anchor_hit: np.ndarray | None = None
    anchor_pixel: tuple[float, float] = (0.0, 0.0)
    # LIGHT_RADIUS: grabbed radius minus the cursor's distance from the light.
    radius_offset: float = 0.0
    # ROTATE_LIGHT: trackball point and light direction at the press.
    start_point: np.ndarray | None = None
    start_direction: np.ndarray | None = None
    #: The handle was grabbed on the ball's back half: the cursor reads that half.
    back_half: bool = False


def _set_vector(light: Light, vector: np.ndarray) -> None:
    light.vector = (float(vector[0]), float(vector[1]), float(vector[2]))


def move_in_camera_plane(view: ViewportView, anchor_position: np.ndarray,
                         anchor_hit: np.ndarray, pixel: tuple[float, float]) -> np.ndarray:
    """The light position when the cursor is at ``pixel``, moving in the plane through
    ``anchor_position`` that faces the camera, the grabbed point staying under the cursor."""
    origin, direction = view.ray(pixel)
    hit = intersect_plane(origin, direction, anchor_position, view.forward)
    if hit is None:
        return anchor_position.copy()
    return anchor_position + (hit - anchor_hit)


def move_in_depth(view: ViewportView, anchor_position: np.ndarray, pixels_up: float) -> np.ndarray:
    """The light pushed away from the eye (toward it for negative values) along the
    line of sight, one pixel of vertical mouse motion per pixel-size at its depth."""
    if view.camera.projection == "orthographic":
        line = view.forward
    else:
        line = anchor_position - view.eye
        line = line / max(float(np.linalg.norm(line)), 1e-12)
    return anchor_position + line * pixels_up * view.world_per_pixel(anchor_position)


class ViewportInput:
    """The viewport's mouse state machine: press starts a drag (orbit, pan, zoom, or
    a light gizmo), motion edits the settings, release ends it. ``selected`` is the
    selected light's index."""

    def __init__(self) -> None:
        self.selected: int | None = None
        self._drag: _Drag | None = None

    @property
    def drag_mode(self) -> DragMode | None:
        return self._drag.mode if self._drag else None

    @property
    def holding_light(self) -> bool:
        return self._drag is not None and self._drag.light is not None

    def press(self, settings: Settings, view: ViewportView, pixel: tuple[float, float],
              button: MouseButton, *, shift: bool = False, ctrl: bool = False,
              gizmos: bool = True) -> None:
        self._drag = None
        if button == "middle" or (button == "left" and shift):
            self._drag = _Drag(DragMode.PAN, pixel, pixel)
            return
        if button == "right":
            self._drag = _Drag(DragMode.ZOOM, pixel, pixel)
            return
        handle = None
        if gizmos:
            handle = pick_handle(light_handles(settings.lights, view, self.selected), pixel,
                                 self.selected)
        if handle is None:
            self._drag = _Drag(DragMode.ORBIT, pixel, pixel)
            return
        self.selected = handle.light
        light = settings.lights[handle.light]
        if handle.part == "rotate":
            direction = view.to_camera(np.asarray(light.vector, dtype=float))
            back = bool(direction[2] < 0.0)
            self._drag = _Drag(DragMode.ROTATE_LIGHT, pixel, pixel, handle.light,
                               start_point=trackball_point(view, pixel, back=back),
                               start_direction=direction, back_half=back)
        elif handle.part == "radius":
            position = np.asarray(light.vector, dtype=float)
            origin, direction = view.ray(pixel)
            hit = intersect_plane(origin, direction, position, view.forward)
            reach = float(np.linalg.norm(hit - position)) if hit is not None else light.radius
            self._drag = _Drag(DragMode.LIGHT_RADIUS, pixel, pixel, handle.light,
                               radius_offset=light.radius - reach)
        else:
            self._drag = _Drag(DragMode.MOVE_LIGHT, pixel, pixel, handle.light)
            self._anchor(settings, view, pixel, ctrl)

    def _anchor(self, settings: Settings, view: ViewportView, pixel: tuple[float, float],
                depth: bool) -> None:
        """(Re)start a light move from where the light is now, so switching Ctrl on or
        off mid-drag continues smoothly."""
        drag = self._drag
        assert drag is not None and drag.light is not None
        position = np.asarray(settings.lights[drag.light].vector, dtype=float)
        origin, direction = view.ray(pixel)
        hit = intersect_plane(origin, direction, position, view.forward)
        drag.depth = depth
        drag.anchor_position = position
        drag.anchor_hit = hit if hit is not None else position
        drag.anchor_pixel = pixel

    def move(self, settings: Settings, view: ViewportView, pixel: tuple[float, float], *,
             ctrl: bool = False) -> None:
        drag = self._drag
        if drag is None:
            return
        dx, dy = pixel[0] - drag.last[0], pixel[1] - drag.last[1]
        drag.last = pixel
        if math.dist(pixel, drag.press) > CLICK_SLOP_PIXELS:
            drag.moved = True
        cam = settings.camera
        if drag.mode is DragMode.ORBIT:
            camera_math.orbit(cam, -dx * ORBIT_DEGREES_PER_PIXEL, dy * ORBIT_DEGREES_PER_PIXEL)
        elif drag.mode is DragMode.PAN:
            camera_math.pan(cam, dx, dy, view.size[1])
        elif drag.mode is DragMode.ZOOM:
            camera_math.zoom(cam, -dy * ZOOM_STEPS_PER_PIXEL)
        elif drag.light is not None and drag.light < len(settings.lights):
            light = settings.lights[drag.light]
            if drag.mode is DragMode.MOVE_LIGHT:
                if ctrl != drag.depth:
                    self._anchor(settings, view, pixel, ctrl)
                    return
                assert drag.anchor_position is not None and drag.anchor_hit is not None
                if drag.depth:
                    moved = move_in_depth(view, drag.anchor_position,
                                          drag.anchor_pixel[1] - pixel[1])
                else:
                    moved = move_in_camera_plane(view, drag.anchor_position, drag.anchor_hit,
                                                 pixel)
                _set_vector(light, moved)
            elif drag.mode is DragMode.LIGHT_RADIUS:
                position = np.asarray(light.vector, dtype=float)
                origin, direction = view.ray(pixel)
                hit = intersect_plane(origin, direction, position, view.forward)
                if hit is not None:
                    radius = float(np.linalg.norm(hit - position)) + drag.radius_offset
                    light.radius = float(np.clip(radius, MIN_LIGHT_RADIUS, MAX_LIGHT_RADIUS))
            elif drag.mode is DragMode.ROTATE_LIGHT:
                assert drag.start_point is not None and drag.start_direction is not None
                turned = rotate_between(drag.start_point,
                                        trackball_point(view, pixel, back=drag.back_half),
                                        drag.start_direction)
                _set_vector(light, view.from_camera(turned))

    def release(self) -> None:
        """End the drag; a click on empty space (no motion, no handle) deselects."""
        drag = self._drag
        self._drag = None
        if drag is not None and drag.mode is DragMode.ORBIT and not drag.moved:
            self.selected = None

    def wheel(self, settings: Settings, steps: float) -> None:
        """Zoom; while a positional light is held, scale its radius instead."""
        drag = self._drag
        if drag is not None and drag.light is not None and drag.light < len(settings.lights):
            light = settings.lights[drag.light]
            if light.kind == "point":
                radius = light.radius * RADIUS_WHEEL_FACTOR ** steps
                light.radius = float(np.clip(radius, MIN_LIGHT_RADIUS, MAX_LIGHT_RADIUS))
            return
        camera_math.zoom(settings.camera, steps)

    def forget_light(self, index: int) -> None:
        """Keep the selection valid after light ``index`` was removed."""
        if self._drag is not None and self._drag.light is not None:
            self._drag = None
        if self.selected is None:
            return
        if self.selected == index:
            self.selected = None
        elif self.selected > index:
            self.selected -= 1
