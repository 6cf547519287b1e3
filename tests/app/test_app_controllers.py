"""The window's controllers without a window: what happens when a mesh loads (the first
view, the recent-files list, a failure keeping the mesh shown), the autosave's timing, undo
and lights, and a file dialog's answer."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest
from test_app_actions import FakeCommands, make_state

from celviewer.app.documents import files
from celviewer.app.documents.autosave import AUTOSAVE_SECONDS, Autosave
from celviewer.app.editing.controller import EditingController
from celviewer.app.loading.controller import LoadingController
from celviewer.app.loading.uploads import MeshUploads
from celviewer.app.state import UiState
from celviewer.app.viewport.input import ViewportView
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
    """A controller over a real loader (small files load on a thread), counting first views."""

    def __init__(self, tmp_path: Path, given: tuple[str, ...] | None = (),
                 state: UiState | None = None) -> None:
        self.state: UiState = state if state is not None else make_state(tmp_path)
        self.renderer = FakeRenderer()
        self.first_views = 0
        renderer: Any = self.renderer
        no_context: Any = None  # small meshes go straight through the uploads
        self.controller = LoadingController(self.state, renderer, MeshUploads(no_context),
                                            self._first_view, given)

    def _first_view(self) -> None:
        self.first_views += 1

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
