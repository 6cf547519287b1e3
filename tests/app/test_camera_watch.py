"""The viewport tells a moving frame whether the camera moved (an orbit's frames are drawn at
half resolution, a light drag's are not) from the camera's own count of its changes
(``CameraSettings.generation``, ``scene.CameraWatch``), not from its repr. Every way the
camera is changed must be seen, and nothing else: each path below is checked against what
the repr comparison it replaced would have said."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import pytest
from test_app_actions import FakeCommands, make_state

from celviewer.app.actions import Actions
from celviewer.app.documents.files import apply_look_preset, load_session_file
from celviewer.app.editing.controller import EditingController
from celviewer.app.panels.option_widgets import apply_gui_value
from celviewer.app.state import UiState
from celviewer.app.viewport.input import ViewportView
from celviewer.app.viewport.scene import CameraWatch
from celviewer.cli import build_viewer_parser
from celviewer.cli_settings import resolve_settings
from celviewer.core.io import load_mesh
from celviewer.core.io.opening import Opening, apply_opening
from celviewer.core.render import camera as camera_math
from celviewer.core.render.camera import MAX_ELEVATION, MIN_DISTANCE
from celviewer.export.turntable import turned_settings
from celviewer.look import LOOK_PRESETS
from celviewer.options import Settings, set_checked
from celviewer.session import save_session

SIZE = (800, 600)
Change = Callable[[UiState, Path], None]


def _drag(button: str, to: tuple[float, float], **keys: bool) -> Change:
    def change(state: UiState, tmp_path: Path) -> None:
        view, drag = ViewportView.of(state.settings.camera, SIZE), state.viewport_input
        drag.press(state.settings, view, (100, 100), button, **keys)  # type: ignore[arg-type]
        drag.move(state.settings, view, to)
        drag.release()
    return change


def _action(name: str) -> Change:
    return lambda state, tmp_path: Actions(state, FakeCommands()).run(name)


def _framed(state: UiState, tmp_path: Path) -> None:
    state.mesh = load_mesh(Path(__file__).parents[1] / "data" / "meshes" / "suzanne.obj")
    Actions(state, FakeCommands()).run("frame")


def _opened(state: UiState, tmp_path: Path) -> None:
    """A file opened: its framing and the opening's zoom (``core.io.opening``)."""
    mesh = load_mesh(Path(__file__).parents[1] / "data" / "meshes" / "spot.obj")
    apply_opening(state.settings, mesh, 4 / 3, Opening(zoom=1.5))


def _session(camera_azimuth: float | None) -> Change:
    """A session opened: a camera put in the old one's place."""
    def change(state: UiState, tmp_path: Path) -> None:
        saved = state.settings.copy()
        if camera_azimuth is not None:
            saved.camera.azimuth = camera_azimuth
        save_session(saved, tmp_path / "view.json")
        load_session_file(state, FakeCommands(), str(tmp_path / "view.json"))
    return change


def _undo_and_redo(state: UiState, tmp_path: Path) -> None:
    """Undo covers the look, not the camera: an undo after an orbit leaves the camera."""
    editing = EditingController(state, lambda: ViewportView.of(state.settings.camera, SIZE))
    state.settings.outline.width += 2.0
    editing.record(settled=True)
    editing.undo()
    editing.redo()


def _command_line(state: UiState, tmp_path: Path) -> None:
    args = build_viewer_parser().parse_args(["--view", "30,10", "--zoom", "1.2", "--fov", "45"])
    state.settings = resolve_settings(args)


def _in_place(state: UiState, tmp_path: Path) -> None:
    """A bench's (and the turntable's) step: ``settings.camera.azimuth += 0.5``."""
    state.settings.camera.azimuth += 0.5


def _turntable(state: UiState, tmp_path: Path) -> None:
    state.settings = turned_settings(state.settings, 30.0)


#: Every way the camera is changed, and two that leave it as it was.
CHANGES: dict[str, Change] = {
    "orbit drag": _drag("left", (160, 130)),
    "pan drag": _drag("middle", (160, 130)),
    "pan drag (shift)": _drag("left", (140, 90), shift=True),
    "zoom drag": _drag("right", (100, 160)),
    "wheel": lambda state, tmp_path: state.viewport_input.wheel(state.settings, 2.0),
    "zoom in key": _action("zoom_in"),
    "zoom out key": _action("zoom_out"),
    "view from the top (look at)": _action("view_top"),
    "view from the left (look at)": _action("view_left"),
    "projection toggled": _action("toggle_projection"),
    "frame the mesh": _framed,
    "frame the unit sphere": _action("frame"),
    "reset the camera": _action("reset_view"),
    "a file opened": _opened,
    "the fov widget": lambda state, tmp_path: apply_gui_value(state.settings, "camera.fov", 50.0),
    "the target widget": lambda state, tmp_path: apply_gui_value(
        state.settings, "camera.target", (0.2, 0.1, 0.0)),
    "the distance, checked": lambda state, tmp_path: set_checked(
        state.settings, "camera.distance", 7.5),
    "a session with another view": _session(camera_azimuth=-70.0),
    "the command line": _command_line,
    "the bench's step": _in_place,
    "a turntable step": _turntable,
    # these leave the camera as it was: no motion may be seen
    "a session with the same view": _session(camera_azimuth=None),
    "a look preset (copies the tree)": lambda state, tmp_path: apply_look_preset(
        state, next(iter(LOOK_PRESETS))),
    "undo and redo of a look edit": _undo_and_redo,
    "a light moved": lambda state, tmp_path: setattr(state.settings.lights[0], "vector",
                                                     (0.3, 0.9, 0.1)),
}


@pytest.mark.parametrize("name", CHANGES)
def test_every_camera_change_is_seen_and_nothing_else(name: str, tmp_path: Path) -> None:
    state = make_state(tmp_path)
    state.settings.camera.azimuth, state.settings.camera.elevation = 20.0, 15.0
    watch = CameraWatch()
    assert watch.moved(state.settings.camera, SIZE), "the first frame has no camera before it"
    assert not watch.moved(state.settings.camera, SIZE), "an idle frame saw a motion"
    before = repr(state.settings.camera)
    CHANGES[name](state, tmp_path)
    changed = repr(state.settings.camera) != before
    assert watch.moved(state.settings.camera, SIZE) == changed, \
        f"{name}: the camera {'changed unseen' if changed else 'was seen to move unchanged'}"
    assert not watch.moved(state.settings.camera, SIZE), f"{name}: the next frame saw it again"


def test_the_paths_that_change_the_camera_do_change_it(tmp_path: Path) -> None:
    """Else the test above would hold for a path that no longer reaches the camera."""
    unchanged = set()
    for name, change in CHANGES.items():
        state = make_state(tmp_path)
        state.settings.camera.azimuth, state.settings.camera.elevation = 20.0, 15.0
        before = repr(state.settings.camera)
        change(state, tmp_path)
        if repr(state.settings.camera) == before:
            unchanged.add(name)
    assert unchanged == {"a session with the same view", "a look preset (copies the tree)",
                         "undo and redo of a look edit", "a light moved"}


def test_a_resized_viewport_is_a_new_view_and_a_replaced_camera_changed_since_is_seen() -> None:
    settings, watch = Settings(), CameraWatch()
    watch.moved(settings.camera, SIZE)
    assert watch.moved(settings.camera, (640, 480))
    seen = settings.camera
    settings.camera = replace(seen, azimuth=seen.azimuth + 10.0)
    seen.azimuth += 10.0  # the camera the last frame saw changed after it left the tree:
    assert watch.moved(settings.camera, (640, 480))  # equal to the new one, not to the frame


def test_a_zoom_or_orbit_held_at_its_limit_is_no_motion() -> None:
    """An assignment of the value the camera has is no change (a drag at the nearest
    distance or the highest elevation keeps its frames whole, as the repr said)."""
    settings, watch = Settings(), CameraWatch()
    settings.camera.distance, settings.camera.elevation = MIN_DISTANCE, MAX_ELEVATION
    watch.moved(settings.camera, SIZE)
    camera_math.zoom(settings.camera, 3.0)
    camera_math.orbit(settings.camera, 0.0, 5.0)
    assert not watch.moved(settings.camera, SIZE)
