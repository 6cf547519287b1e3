"""The window's controllers without a window: what happens when a mesh loads (the first
view, the recent-files list, a failure keeping the mesh shown), the autosave's timing, undo
and lights, and a file dialog's answer."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from test_app_actions import FakeCommands, make_state

from celviewer.app.documents import files
from celviewer.app.documents.autosave import AUTOSAVE_SECONDS, Autosave
from celviewer.app.editing.controller import EditingController
from celviewer.app.loading.controller import LoadingController
from celviewer.app.loading.uploads import MeshUploads
from celviewer.app.state import UiState
from celviewer.app.viewport.controller import ViewportController
from celviewer.app.viewport.input import ViewportView
from celviewer.core.io import load_mesh
from celviewer.core.io.opening import Opening, apply_opening
from celviewer.core.render.camera import FIRST_AZIMUTH, FIRST_ELEVATION, orbit_direction
from celviewer.options import MAX_LIGHTS, Light
from celviewer.session import load_session


class FakeRenderer:
    """What the loading controller asks of the renderer."""

    def __init__(self) -> None:
        self.mesh: Any = None
        self.warnings: list[str] = []

    def set_mesh(self, mesh: Any, staged: Any = None) -> None:
        self.mesh = mesh

    def set_reduced_mesh(self, mesh: Any, level: int) -> None:
        pass


class Loading:
    """A controller over a real loader (small files load on a thread), counting first views,
    which give a mesh what its opening leaves to it as the viewport's do."""

    def __init__(self, tmp_path: Path, given: tuple[str, ...] | None = (),
                 state: UiState | None = None) -> None:
        self.state: UiState = state if state is not None else make_state(tmp_path)
        self.renderer = FakeRenderer()
        self.first_views = 0
        self.openings: list[tuple[Any, bool]] = []
        renderer: Any = self.renderer
        no_context: Any = None  # small meshes go straight through the uploads
        self.controller = LoadingController(self.state, renderer, MeshUploads(no_context),
                                            self._first_view, given)

    def _first_view(self, mesh: Any, opening: Any, from_first: bool, own: Any) -> list[str]:
        self.first_views += 1
        self.openings.append((opening, from_first))
        return apply_opening(self.state.settings, mesh, 4 / 3, opening, own=own)

    def settle(self, timeout: float = 60.0) -> None:
        deadline = time.monotonic() + timeout
        while self.state.loader.busy:
            assert time.monotonic() < deadline, "the load did not finish"
            self.controller.update()
            time.sleep(0.01)


def test_an_opened_mesh_arrives_in_the_first_view_and_is_remembered(tmp_path, data_dir):
    loading = Loading(tmp_path)
    suzanne = data_dir / "meshes" / "suzanne.obj"
    loading.controller.open_mesh(str(suzanne))
    loading.settle()
    state = loading.state
    assert state.mesh is not None and loading.renderer.mesh is state.mesh
    assert state.settings.mesh.path == str(suzanne.resolve())
    assert loading.first_views == 1
    assert state.recent.paths == [str(suzanne.resolve())]
    assert state.messages.visible()[0].text.startswith("Opened suzanne.obj")
    assert loading.controller.loaded_at > 0


def test_a_reload_keeps_the_view_and_the_recent_list(tmp_path, data_dir):
    loading = Loading(tmp_path)
    spot = data_dir / "meshes" / "spot.obj"
    loading.controller.open_mesh(str(spot), remember=False, keep_view=True)
    loading.settle()
    assert loading.state.mesh is not None
    assert loading.first_views == 0 and loading.state.recent.paths == []


def test_a_failed_load_keeps_the_mesh_shown_and_says_why(tmp_path, data_dir):
    loading = Loading(tmp_path)
    loading.controller.open_mesh(str(data_dir / "meshes" / "suzanne.obj"))
    loading.settle()
    shown = loading.state.mesh
    loading.controller.open_mesh(str(tmp_path / "missing.obj"))
    loading.settle()
    state = loading.state
    assert state.mesh is shown and loading.renderer.mesh is shown
    assert state.messages.last_error is not None and "missing.obj" in state.messages.last_error
    assert Path(state.settings.mesh.path).name == "suzanne.obj"
    assert loading.first_views == 1


def test_a_crease_rebuild_keeps_the_mesh_file_and_the_view(tmp_path, data_dir):
    loading = Loading(tmp_path)
    loading.controller.open_mesh(str(data_dir / "meshes" / "fandisk.obj"))
    loading.settle()
    loading.controller.set_crease_angle(10.0)
    loading.settle()
    state = loading.state
    assert state.settings.mesh.crease_angle == 10.0 and loading.first_views == 1
    assert state.messages.visible()[0].text == "Normals rebuilt at a 10 degree crease angle"


def test_what_an_opened_mesh_gets_depends_on_how_it_was_opened(tmp_path, data_dir):
    """A file opened in the window: the first view and everything a fresh file gets; a mesh
    named on the command line: the opening the command line left it, from its camera; a
    texture attached: its mode, the view kept; the command line's options win throughout."""
    loading = Loading(tmp_path, given=("rim.width",))
    spot, texture = data_dir / "meshes" / "spot.obj", data_dir / "meshes" / "spot_texture.png"
    loading.controller.open_mesh(str(spot))
    loading.settle()
    given = Opening(given=("shading.mode",), zoom=2.0)
    loading.controller.open_mesh(str(spot), keep_view=True, opening=given)
    loading.settle()
    loading.controller.attach_texture(str(texture))
    loading.settle()
    assert loading.openings == [
        (Opening(given=("rim.width",)), True), (given, False),
        (Opening(given=("rim.width",), file_looks=False, zoom=None, key_light=False), False)]


def test_the_first_view_frames_the_mesh_and_lights_it_from_the_camera(tmp_path, data_dir):
    state = make_state(tmp_path)
    window: Any = type("Window", (), {"size": (900, 600), "buffer_size": (900, 600)})()
    viewport = ViewportController(state, window, None)  # type: ignore[arg-type]
    fox = load_mesh(data_dir / "gltf" / "fox" / "Fox.glb")
    state.settings.camera.azimuth = 150.0
    viewport.first_view(fox, Opening(), from_first=True)
    camera = state.settings.camera
    assert (camera.azimuth, camera.elevation) == (FIRST_AZIMUTH, FIRST_ELEVATION)
    assert camera.distance < 3.0  # the fox's bounds, not the unit sphere (3.3 here)
    assert state.settings.shading.mode == "textured"
    (light,) = state.settings.lights
    assert np.dot(light.vector, orbit_direction(camera.azimuth, camera.elevation)) > 0.7
    state.settings.camera.azimuth = 150.0  # the command line's --view 150,10
    viewport.first_view(fox, Opening(), from_first=False)
    (light,) = state.settings.lights
    assert np.dot(light.vector, orbit_direction(150.0, camera.elevation)) > 0.7


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_the_autosave_waits_for_a_settled_change(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    written = tmp_path / "config" / "celviewer" / "last-session.json"
    state, clock = make_state(tmp_path), Clock()
    autosave = Autosave(state, clock)
    autosave.update(settled=True)
    assert not written.exists()  # too soon after the start
    clock.now += AUTOSAVE_SECONDS
    autosave.update(settled=False)  # a drag holds the edit
    assert not written.exists()
    autosave.update(settled=True)
    assert load_session(written).outline.width == state.settings.outline.width
    state.settings.outline.width = 7.0
    autosave.update(settled=True)  # within the delay of the last write
    assert load_session(written).outline.width != 7.0
    autosave.save_now()  # the window closes
    assert load_session(written).outline.width == 7.0


def test_closing_says_when_the_last_session_cannot_be_written(tmp_path, monkeypatch, capsys):
    (tmp_path / "config").write_text("a file where the folder goes")
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    Autosave(make_state(tmp_path), Clock()).save_now()
    out = capsys.readouterr().out
    assert out.startswith("celviewer: ") and "last-session.json" in out


def _editing(tmp_path: Path) -> tuple[UiState, EditingController]:
    state = make_state(tmp_path)
    return state, EditingController(state, lambda: ViewportView.of(state.settings.camera,
                                                                    (400, 300)))


def test_undo_drops_a_selection_of_a_light_it_removed(tmp_path):
    state, editing = _editing(tmp_path)
    lights = len(state.settings.lights)
    editing.add_light("point")
    editing.record(settled=True)
    assert state.selected == lights and state.settings.lights[-1].kind == "point"
    editing.undo()
    assert len(state.settings.lights) == lights and state.selected is None
    assert state.messages.visible()[0].text == "Undid light edit"
    editing.redo()
    assert len(state.settings.lights) == lights + 1
    editing.redo()
    assert state.messages.visible()[0].text == "Nothing to redo"


def test_lights_stop_at_the_most_a_scene_holds(tmp_path):
    state, editing = _editing(tmp_path)
    state.settings.lights = [Light() for _ in range(MAX_LIGHTS)]
    editing.add_light("directional")
    assert len(state.settings.lights) == MAX_LIGHTS
    assert state.messages.last_error == f"A scene holds at most {MAX_LIGHTS} lights."
    state.selected = 2
    editing.remove_light(1)
    assert len(state.settings.lights) == MAX_LIGHTS - 1 and state.selected == 1


@pytest.mark.parametrize(("purpose", "call"), [("mesh", "open_mesh"),
                                               ("texture", "attach_texture")])
def test_a_dialog_answer_goes_where_its_purpose_says(tmp_path, purpose, call):
    state, commands = make_state(tmp_path), FakeCommands()
    files.answer_dialog(state, commands, purpose, "/some/file")
    assert commands.calls == [(call, "/some/file")]


def test_a_screenshot_folder_picked_in_a_dialog_is_shown_in_its_field(tmp_path):
    state = make_state(tmp_path)
    files.answer_dialog(state, FakeCommands(), "screenshot_folder", str(tmp_path / "shots"))
    assert state.settings.export.folder == str(tmp_path / "shots")
    assert state.fields.screenshot_folder.text == str(tmp_path / "shots")


def test_alt_click_finds_the_material_under_the_pointer(tmp_path):
    """The material drawn where the pointer is (each quad's centre as the camera sees it),
    shown in the Materials section; nothing there: one sentence, nothing picked."""
    from materialfixtures import Quad, solid, write_glb

    state = make_state(tmp_path)
    window: Any = type("Window", (), {"size": (900, 600), "buffer_size": (900, 600),
                                      "modifiers": type("Mods", (), {"alt": True})()})()
    platform: Any = type("Platform", (), {"wants_mouse": False})()
    viewport = ViewportController(state, window, platform)
    state.mesh = load_mesh(write_glb(tmp_path / "two.glb", [
        Quad((-0.6, 0, 0), texture=solid((255, 0, 0, 255)), name="skin"),
        Quad((0.6, 0, 0), texture=solid((0, 0, 255, 255)), name="lace")]))
    state.settings.camera.azimuth, state.settings.camera.elevation = 20.0, 10.0
    positions, faces = state.mesh.positions, state.mesh.faces
    for material, first, count in state.mesh.source.spans():
        centre = positions[faces[first:first + count].ravel()].mean(axis=0)
        (pixel,), _ = viewport.view().project(centre[None, :])
        viewport.press(float(pixel[0]), float(pixel[1]), 1)  # Alt+left click
        assert state.picked_material == material.name
        assert state.open_section == "Materials" and not state.picked_shown
        assert viewport.highlight_in() is not None
        assert not viewport.dragging  # no orbit began
    state.picked_material = None
    assert viewport.pick_material(5.0, 5.0) is None  # the corner: background
    assert state.picked_material is None
    assert state.messages.visible()[-1].text == "No material there: Alt+click on the model"
