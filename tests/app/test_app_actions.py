"""The action table: what keys, menus and the help read, and how actions reach the
window (through the shared state and a stand-in for the window's commands)."""

from __future__ import annotations

from pathlib import Path

import pytest

from celviewer.app.actions import (
    ACTIONS,
    MENUS,
    Actions,
    menu_actions,
    menu_shortcut,
)
from celviewer.app.documents.config import RecentFiles
from celviewer.app.editing.undo import UndoHistory, take_snapshot
from celviewer.app.loading.loader import MeshLoader
from celviewer.app.messages import Messages
from celviewer.app.panels.ramp_editor import RampEditor
from celviewer.app.state import UiState
from celviewer.app.viewport.input import ViewportInput
from celviewer.options import Light, Settings


class FakeCommands:
    """Records what the actions ask of the window."""

    def __init__(self) -> None:
        self.calls: list[tuple] = []

    def aspect(self) -> float:
        return 4 / 3

    def __getattr__(self, name: str):
        return lambda *args, **kwargs: self.calls.append((name, *args))


def make_state(tmp_path: Path, *, native_dialogs: bool = False) -> UiState:
    settings = Settings(lights=[Light(), Light()])
    return UiState(settings, Messages(), MeshLoader(), RecentFiles(tmp_path / "recent.json"),
                   UndoHistory(take_snapshot(settings)), ViewportInput(),
                   RampEditor(lambda path: None, lambda path: None, None), native_dialogs)


def test_every_action_does_exactly_one_kind_of_thing():
    for action in ACTIONS:
        assert (action.edit is None) != (action.command is None), action.name
    assert len({action.name for action in ACTIONS}) == len(ACTIONS)


def test_menus_show_each_entry_with_its_first_key():
    assert set(MENUS) == {action.menu.menu for action in ACTIONS if action.menu}
    file_menu = [action.name for action in menu_actions("File")]
    assert file_menu[0] == "browse_mesh" and file_menu[-1] == "quit"
    redo = next(action for action in ACTIONS if action.name == "redo")
    assert menu_shortcut(redo) == "Ctrl+Shift+Z"


def test_settings_actions_confirm_with_a_toast(tmp_path):
    state = make_state(tmp_path)
    actions = Actions(state, FakeCommands())
    actions.key("BRACKETRIGHT", ctrl=False, shift=False)
    actions.key("UP", ctrl=False, shift=False)
    shown = [message.text for message in state.messages.visible()]
    assert shown == ["Outline 5 px"]  # one topic: the second toast replaced the first


def test_window_actions_go_through_the_state_and_the_commands(tmp_path):
    state = make_state(tmp_path)
    commands = FakeCommands()
    actions = Actions(state, commands)
    actions.run("help")
    assert state.show_help
    state.selected = 1
    actions.run("delete_light")
    actions.run("deselect")
    assert state.selected is None and not state.show_help
    actions.run("delete_light")  # nothing selected: nothing removed
    actions.key("Q", ctrl=True, shift=False)
    assert commands.calls == [("remove_light", 1), ("quit",)]


@pytest.mark.parametrize("native", [True, False])
def test_open_uses_the_dialog_or_the_typed_field(tmp_path, native):
    state = make_state(tmp_path, native_dialogs=native)
    state.show_panel = False
    commands = FakeCommands()
    Actions(state, commands).run("open_mesh")
    if native:
        assert commands.calls == [("browse", "mesh")]
    else:
        assert commands.calls == []
        assert state.show_panel and state.open_section == "File"
        assert state.fields.open.focus_requested


def test_save_session_writes_the_named_session(tmp_path):
    state = make_state(tmp_path)
    actions = Actions(state, FakeCommands())
    actions.run("save_session")
    assert state.fields.session.focus_requested  # no session yet: ask for a name
    state.session_path = str(tmp_path / "scene.json")
    actions.run("save_session")
    assert (tmp_path / "scene.json").is_file()
