"""The viewer's window-free input logic: shortcuts, the drag state machine, and the
maths of picking and dragging lights."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from celviewer.app.actions import (
    ACTION_DESCRIPTIONS,
    SHORTCUTS,
    apply_settings_action,
    find_action,
    shortcut_help,
)
from celviewer.app.documents.files import dropped_file_kind
from celviewer.app.viewport.input import (
    CLICK_SLOP_PIXELS,
    MAX_OUTLINE_WIDTH,
    ORBIT_DEGREES_PER_PIXEL,
    PICK_RADIUS_PIXELS,
    RADIUS_WHEEL_FACTOR,
    DragMode,
    Viewport,
    ViewportInput,
    ViewportView,
    light_handles,
    pick_handle,
    radius_handle_point,
    rotate_between,
    trackball_pixel,
    trackball_point,
)
from celviewer.options import CameraSettings, Light, Settings

SIZE = (800, 600)


def pyglet_key_names() -> set[str]:
    """Key symbol names pyglet defines (read from its source: importing
    ``pyglet.window`` needs a display)."""
    import pyglet

    source = (Path(pyglet.__file__).parent / "window" / "key.py").read_text()
    return set(re.findall(r"^([A-Z_0-9]+)\s*=\s*0x", source, flags=re.MULTILINE))


def settings_with(*lights: Light, projection: str = "perspective") -> Settings:
    settings = Settings(lights=list(lights))
    settings.camera = CameraSettings(projection=projection)  # type: ignore[arg-type]
    return settings


def world_per_pixel_at_target(camera: CameraSettings, height: int) -> float:
    return 2.0 * camera.distance * math.tan(math.radians(camera.fov) / 2.0) / height


# --- shortcuts -------------------------------------------------------------------------------


def test_every_shortcut_names_a_real_pyglet_key():
    names = pyglet_key_names()
    assert {s.key for s in SHORTCUTS} <= names


def test_no_key_combination_is_bound_twice():
    combos = [(s.key, s.ctrl, s.shift) for s in SHORTCUTS]
    assert len(combos) == len(set(combos))


def test_every_action_is_described_and_bound():
    bound = {s.action for s in SHORTCUTS}
    assert bound == set(ACTION_DESCRIPTIONS)


@pytest.mark.parametrize(("key", "ctrl", "shift", "action"), [
    ("Z", True, False, "undo"),
    ("Z", True, True, "redo"),
    ("Y", True, False, "redo"),
    ("O", False, False, "toggle_outline"),
    ("O", True, False, "open_mesh"),
    ("F12", False, False, "screenshot"),
    ("F1", False, False, "help"),
    ("NUM_5", False, False, "toggle_projection"),
    ("HOME", False, False, "reset_view"),
    ("BRACKETRIGHT", False, False, "outline_wider"),
    ("EQUAL", False, True, "outline_wider"),  # Shift+= is "+" on many layouts
    ("_3", False, False, "mode_textured"),
    ("NUM_1", True, False, "view_back"),
])
def test_find_action(key, ctrl, shift, action):
    assert find_action(key, ctrl=ctrl, shift=shift) == action


def test_unbound_keys_do_nothing():
    assert find_action("F", ctrl=True) is None
    assert find_action("QUOTELEFT") is None
    assert find_action("Q") is None  # quitting needs Ctrl


def test_help_lists_every_key_of_every_action():
    rows = dict(shortcut_help())
    text = " ".join(rows)
    for shortcut in SHORTCUTS:
        if shortcut.action in ("view_back", "view_left", "view_bottom"):
            continue  # folded into "View from the front (Ctrl: back)"
        assert shortcut.label in text
    assert rows["Ctrl+Z"] == "Undo"
    assert rows["Numpad 1"] == "View from the front (Ctrl: back)"


# --- actions that edit settings ---------------------------------------------------------------


def test_outline_keys_step_by_one_pixel_and_clamp():
    settings = Settings()
    settings.outline.width = 3.0
    assert apply_settings_action(settings, "outline_wider", 1.0) == "Outline 4 px"
    assert settings.outline.width == 4.0
    for _ in range(10):
        apply_settings_action(settings, "outline_thinner", 1.0)
    assert settings.outline.width == 0.0
    for _ in range(100):
        apply_settings_action(settings, "outline_wider", 1.0)
    assert settings.outline.width == MAX_OUTLINE_WIDTH


def test_toggles_and_modes():
    settings = Settings()
    apply_settings_action(settings, "toggle_outline", 1.0)
    assert settings.outline.enabled is False
    apply_settings_action(settings, "mode_flat", 1.0)
    assert settings.shading.mode == "flat"
    apply_settings_action(settings, "toggle_textured", 1.0)
    assert settings.shading.mode == "textured"
    apply_settings_action(settings, "toggle_textured", 1.0)
    assert settings.shading.mode == "cel"
    apply_settings_action(settings, "toggle_lighting_path", 1.0)
    assert settings.shading.lighting == "vertex"
    apply_settings_action(settings, "toggle_combine", 1.0)
    assert settings.shading.combine == "sum"
    apply_settings_action(settings, "toggle_projection", 1.0)
    assert settings.camera.projection == "orthographic"
    settings.outline.method = "backface"
    methods = [apply_settings_action(settings, "cycle_outline_method", 1.0) for _ in range(4)]
    assert methods == ["Outline method: silhouette", "Outline method: hull",
                       "Outline method: screen", "Outline method: backface"]


def test_frame_and_reset_fit_the_mesh_s_projected_bounds(tmp_path, data_dir):
    from test_app_actions import FakeCommands, make_state

    from celviewer.app.actions import Actions
    from celviewer.core.io import load_mesh

    state = make_state(tmp_path)
    camera = state.settings.camera
    camera.target, camera.distance, camera.azimuth = (0.5, 0.2, 0.0), 20.0, 40.0
    actions = Actions(state, FakeCommands())
    actions.run("frame")  # no mesh: the unit sphere
    assert camera.target == (0.0, 0.0, 0.0) and camera.azimuth == 40.0
    assert 2.0 < camera.distance < 5.0
    sphere = camera.distance
    state.mesh = load_mesh(data_dir / "gltf" / "fox" / "Fox.glb")
    actions.run("frame")
    assert camera.azimuth == 40.0 and camera.distance < 0.9 * sphere
    actions.run("reset_view")
    # Home returns to the first view: three-quarter front from above, framed.
    assert (camera.azimuth, camera.elevation) == (-35.0, 20.0)
    assert camera.distance < 0.9 * sphere
    assert "Camera reset" in [m.text for m in state.messages.visible()]


def test_window_actions_are_not_settings_actions():
    settings = Settings()
    before = settings.copy()
    for action in ("help", "undo", "screenshot", "quit", "open_mesh"):
        assert apply_settings_action(settings, action, 1.0) is None
    assert settings == before


# --- viewport geometry ------------------------------------------------------------------------


def test_viewport_rectangle():
    viewport = Viewport(0.0, 20.0, 500.0, 400.0)
    assert viewport.contains(10, 30) and not viewport.contains(10, 10)
    assert viewport.local(110, 120) == (110, 100)
    assert viewport.size == (500, 400)


def test_target_projects_to_the_viewport_centre():
    view = ViewportView.of(CameraSettings(azimuth=30, elevation=20), SIZE)
    pixels, in_front = view.project(np.zeros((1, 3)))
    assert in_front[0]
    np.testing.assert_allclose(pixels[0], (400, 300), atol=1e-6)


def test_points_behind_the_eye_are_flagged():
    view = ViewportView.of(CameraSettings(distance=3.0), SIZE)
    _, in_front = view.project(np.array([[0.0, 0.0, 10.0]]))
    assert not in_front[0]


# --- dragging a positional light --------------------------------------------------------------


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
def test_a_drag_of_n_pixels_moves_the_light_by_n_pixel_sizes_in_the_camera_plane(projection):
    light = Light(kind="point", vector=(0.0, 0.0, 0.0), radius=1.0)
    settings = settings_with(light, projection=projection)
    settings.camera.azimuth, settings.camera.elevation = 35.0, 20.0
    view = ViewportView.of(settings.camera, SIZE)
    drag = ViewportInput()
    drag.press(settings, view, (400, 300), "left")
    assert drag.drag_mode is DragMode.MOVE_LIGHT and drag.selected == 0
    drag.move(settings, view, (400 + 120, 300 - 45))
    step = world_per_pixel_at_target(settings.camera, SIZE[1])
    expected = view.right * 120 * step + view.up * 45 * step
    np.testing.assert_allclose(light.vector, expected, atol=1e-9)
    # The move stays in the plane that faces the camera.
    assert abs(np.dot(light.vector, view.forward)) < 1e-9


def test_a_dragged_light_stays_under_the_cursor_at_any_depth():
    light = Light(kind="point", vector=(0.4, -0.3, 0.8), radius=1.0)
    settings = settings_with(light)
    view = ViewportView.of(settings.camera, SIZE)
    start = tuple(view.project(np.array([light.vector]))[0][0])
    drag = ViewportInput()
    drag.press(settings, view, (start[0] + 3, start[1] - 2), "left")  # slightly off centre
    drag.move(settings, view, (start[0] - 97, start[1] + 58))
    pixel = view.project(np.array([light.vector]))[0][0]
    np.testing.assert_allclose(pixel, (start[0] - 100, start[1] + 60), atol=1e-6)
    depth_before = np.dot(np.array([0.4, -0.3, 0.8]) - view.eye, view.forward)
    assert np.dot(np.asarray(light.vector) - view.eye, view.forward) == pytest.approx(depth_before)


def test_ctrl_drag_moves_the_light_in_depth_and_keeps_it_on_screen():
    light = Light(kind="point", vector=(0.0, 0.0, 0.0), radius=1.0)
    settings = settings_with(light)
    view = ViewportView.of(settings.camera, SIZE)
    drag = ViewportInput()
    drag.press(settings, view, (400, 300), "left", ctrl=True)
    drag.move(settings, view, (405, 300 - 80), ctrl=True)  # up: away from the eye
    step = world_per_pixel_at_target(settings.camera, SIZE[1])
    np.testing.assert_allclose(light.vector, view.forward * 80 * step, atol=1e-9)
    np.testing.assert_allclose(view.project(np.array([light.vector]))[0][0], (400, 300),
                               atol=1e-6)


def test_switching_ctrl_mid_drag_continues_without_a_jump():
    light = Light(kind="point", vector=(0.0, 0.0, 0.0), radius=1.0)
    settings = settings_with(light)
    view = ViewportView.of(settings.camera, SIZE)
    drag = ViewportInput()
    drag.press(settings, view, (400, 300), "left")
    drag.move(settings, view, (450, 300))
    before = np.array(light.vector)
    drag.move(settings, view, (450, 300), ctrl=True)
    np.testing.assert_allclose(light.vector, before)
    on_screen = view.project(before[None])[0][0]
    drag.move(settings, view, (450, 260), ctrl=True)
    assert np.linalg.norm(np.asarray(light.vector) - before) > 0.05
    np.testing.assert_allclose(view.project(np.array([light.vector]))[0][0], on_screen,
                               atol=1e-6)


def test_dragging_the_radius_handle_sets_the_radius_under_the_cursor():
    light = Light(kind="point", vector=(0.0, 0.0, 0.0), radius=0.5)
    settings = settings_with(light)
    view = ViewportView.of(settings.camera, SIZE)
    drag = ViewportInput()
    drag.selected = 0
    handle = next(h for h in light_handles(settings.lights, view, 0) if h.part == "radius")
    drag.press(settings, view, handle.pixel, "left")
    assert drag.drag_mode is DragMode.LIGHT_RADIUS
    drag.move(settings, view, (handle.pixel[0] + 40, handle.pixel[1]))
    step = world_per_pixel_at_target(settings.camera, SIZE[1])
    assert light.radius == pytest.approx(0.5 + 40 * step)


def test_the_radius_handle_moves_round_the_circle_to_stay_inside_the_viewport():
    light = Light(kind="point", vector=(0.9, 0.0, 0.0), radius=1.5)
    view = ViewportView.of(CameraSettings(), SIZE)
    point = radius_handle_point(view, light)
    pixel = view.project(point[None])[0][0]
    assert 0 <= pixel[0] < SIZE[0] and 0 <= pixel[1] < SIZE[1]
    assert np.linalg.norm(point - np.asarray(light.vector)) == pytest.approx(1.5)


def test_the_wheel_scales_a_held_light_radius_and_zooms_otherwise():
    light = Light(kind="point", vector=(0.0, 0.0, 0.0), radius=1.0)
    settings = settings_with(light)
    view = ViewportView.of(settings.camera, SIZE)
    drag = ViewportInput()
    distance = settings.camera.distance
    drag.press(settings, view, (400, 300), "left")
    drag.wheel(settings, 2)
    assert light.radius == pytest.approx(RADIUS_WHEEL_FACTOR ** 2)
    assert settings.camera.distance == distance
    drag.release()
    drag.wheel(settings, 1)
    assert settings.camera.distance == pytest.approx(distance * 0.9)
    assert light.radius == pytest.approx(RADIUS_WHEEL_FACTOR ** 2)


# --- turning a directional light --------------------------------------------------------------


def test_trackball_maps_the_ball_onto_the_front_and_beyond_the_rim_onto_the_back():
    view = ViewportView.of(CameraSettings(), SIZE)
    radius = view.trackball_radius
    np.testing.assert_allclose(trackball_point(view, (400, 300)), (0, 0, 1), atol=1e-12)
    np.testing.assert_allclose(trackball_point(view, (400 + radius, 300)), (1, 0, 0), atol=1e-12)
    np.testing.assert_allclose(trackball_point(view, (400, 300 - radius)), (0, 1, 0), atol=1e-12)
    np.testing.assert_allclose(trackball_point(view, (400 + 2 * radius, 300)), (0, 0, -1),
                               atol=1e-12)
    for pixel in [(10, 20), (700, 500), (400 + 1.5 * radius, 300)]:
        assert np.linalg.norm(trackball_point(view, pixel)) == pytest.approx(1.0)


def test_dragging_a_sun_handle_keeps_it_under_the_cursor():
    light = Light(kind="directional", vector=(0.3, 0.5, 0.8))
    settings = settings_with(light)
    settings.camera.azimuth = 25.0
    view = ViewportView.of(settings.camera, SIZE)
    start, facing = trackball_pixel(view, np.asarray(light.vector))
    assert facing
    drag = ViewportInput()
    drag.press(settings, view, tuple(start), "left")
    assert drag.drag_mode is DragMode.ROTATE_LIGHT
    target = (start[0] - 150, start[1] + 90)
    drag.move(settings, view, target)
    pixel, facing = trackball_pixel(view, np.asarray(light.vector))
    np.testing.assert_allclose(pixel, target, atol=1e-6)
    assert facing
    assert np.linalg.norm(light.vector) == pytest.approx(np.linalg.norm((0.3, 0.5, 0.8)))


def test_dragging_past_the_rim_turns_a_sun_to_the_back():
    light = Light(kind="directional", vector=(0.0, 0.0, 1.0))
    settings = settings_with(light)
    view = ViewportView.of(settings.camera, SIZE)
    drag = ViewportInput()
    drag.press(settings, view, (400, 300), "left")
    drag.move(settings, view, (400 + 2 * view.trackball_radius, 300))
    np.testing.assert_allclose(view.to_camera(np.asarray(light.vector)), (0, 0, -1), atol=1e-9)


def test_rotate_between_handles_opposite_vectors():
    start = np.array([0.0, 0.0, 1.0])
    turned = rotate_between(start, -start, np.array([0.0, 0.0, 2.0]))
    np.testing.assert_allclose(turned, (0, 0, -2), atol=1e-12)


# --- camera drags and picking -----------------------------------------------------------------


def test_left_drag_orbits_grabbing_the_object():
    settings = settings_with()
    view = ViewportView.of(settings.camera, SIZE)
    drag = ViewportInput()
    drag.press(settings, view, (100, 100), "left")
    assert drag.drag_mode is DragMode.ORBIT
    drag.move(settings, view, (150, 120))
    assert settings.camera.azimuth == pytest.approx(-50 * ORBIT_DEGREES_PER_PIXEL)
    assert settings.camera.elevation == pytest.approx(20 * ORBIT_DEGREES_PER_PIXEL)


@pytest.mark.parametrize(("button", "shift"), [("middle", False), ("left", True)])
def test_middle_or_shift_left_drag_pans(button, shift):
    settings = settings_with()
    view = ViewportView.of(settings.camera, SIZE)
    drag = ViewportInput()
    drag.press(settings, view, (100, 100), button, shift=shift)
    assert drag.drag_mode is DragMode.PAN
    drag.move(settings, view, (160, 100))
    step = world_per_pixel_at_target(settings.camera, SIZE[1])
    np.testing.assert_allclose(settings.camera.target, -view.right * 60 * step, atol=1e-9)


def test_right_drag_zooms():
    settings = settings_with()
    view = ViewportView.of(settings.camera, SIZE)
    distance = settings.camera.distance
    drag = ViewportInput()
    drag.press(settings, view, (100, 100), "right")
    drag.move(settings, view, (100, 50))
    assert settings.camera.distance < distance


def test_a_click_on_empty_space_deselects_but_an_orbit_does_not():
    light = Light(kind="point", vector=(0.0, 0.0, 0.0))
    settings = settings_with(light)
    view = ViewportView.of(settings.camera, SIZE)
    drag = ViewportInput()
    drag.press(settings, view, (400, 300), "left")
    drag.release()
    assert drag.selected == 0
    drag.press(settings, view, (50, 50), "left")
    drag.move(settings, view, (50 + CLICK_SLOP_PIXELS + 5, 50))
    drag.release()
    assert drag.selected == 0
    drag.press(settings, view, (50, 50), "left")
    drag.release()
    assert drag.selected is None


def test_hidden_gizmos_cannot_be_grabbed():
    light = Light(kind="point", vector=(0.0, 0.0, 0.0))
    settings = settings_with(light)
    view = ViewportView.of(settings.camera, SIZE)
    drag = ViewportInput()
    drag.press(settings, view, (400, 300), "left", gizmos=False)
    assert drag.drag_mode is DragMode.ORBIT


def test_picking_takes_the_nearest_handle_within_reach():
    lights = [Light(kind="point", vector=(0.0, 0.0, 0.0)),
              Light(kind="point", vector=(0.05, 0.0, 0.0))]
    view = ViewportView.of(CameraSettings(), SIZE)
    handles = light_handles(lights, view, None)
    second = handles[1].pixel
    assert pick_handle(handles, (second[0] + 1, second[1])).light == 1
    assert pick_handle(handles, (second[0] + PICK_RADIUS_PIXELS + 30, second[1])) is None


def test_forgetting_a_light_keeps_the_selection_on_the_same_light():
    drag = ViewportInput()
    drag.selected = 2
    drag.forget_light(0)
    assert drag.selected == 1
    drag.forget_light(1)
    assert drag.selected is None


# --- dropped files -------------------------------------------------------------------------


MESHES = (".obj", ".ply", ".stl")


def test_dropped_files_are_recognised_by_type_and_content(tmp_path):
    from PIL import Image

    strip = tmp_path / "ramp.png"
    Image.new("RGB", (16, 1)).save(strip)
    picture = tmp_path / "skin.png"
    Image.new("RGB", (64, 64)).save(picture)
    session = tmp_path / "look.json"
    session.write_text('{"format": "celviewer-session", "version": 1}')
    ramp_json = tmp_path / "ramp.json"
    ramp_json.write_text('{"format": "celviewer-ramp", "version": 1, "texels": [0, 1]}')

    assert dropped_file_kind(str(tmp_path / "cow.OBJ"), MESHES) == "mesh"
    assert dropped_file_kind(str(tmp_path / "nehe.txt"), MESHES) == "ramp"
    assert dropped_file_kind(str(session), MESHES) == "session"
    assert dropped_file_kind(str(ramp_json), MESHES) == "ramp"
    assert dropped_file_kind(str(strip), MESHES) == "ramp"
    assert dropped_file_kind(str(picture), MESHES) == "texture"
    assert dropped_file_kind(str(tmp_path / "skin.jpg"), MESHES) == "texture"
    assert dropped_file_kind(str(tmp_path / "notes.docx"), MESHES) is None
