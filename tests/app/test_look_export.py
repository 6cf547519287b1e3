"""The Output tab's Export: the look written for another program from the window, as
``celviewer export --to TARGET`` writes it, into the screenshot folder without overwriting."""

from __future__ import annotations

import json
import re
from pathlib import Path

import trimesh
from test_app_actions import FakeCommands, make_state

from celviewer.app.actions import Actions
from celviewer.app.output.look_export import export_look
from celviewer.app.panels import layout as panels
from celviewer.cli import main
from celviewer.core.io import load_mesh


def _scene(script: Path) -> dict:
    text = script.read_text()
    return json.loads(json.loads(re.search(r"json\.loads\((\".*\")\)\n", text).group(1)))


def _window_state(tmp_path: Path, mesh: Path, up: str = "+y"):
    state = make_state(tmp_path)
    state.settings.export.folder = str(tmp_path / "out")
    state.settings.mesh.path = str(mesh)
    state.settings.mesh.up = up
    state.mesh = load_mesh(mesh, up=up)
    return state


def test_the_window_writes_what_the_command_writes(tmp_path: Path) -> None:
    mesh = tmp_path / "box.obj"
    trimesh.creation.box(extents=(1.0, 2.0, 3.0)).export(mesh)
    state = _window_state(tmp_path, mesh, up="+z")  # a turned mesh is turned once
    first = export_look(state, "blender")
    second = export_look(state, "blender")
    assert first is not None and second is not None and first != second  # no overwrite
    assert first.parent == tmp_path / "out" and first.suffix == ".py"
    assert state.last_export == str(second)
    assert any("Exported the look for blender" in m.text for m in state.messages.visible())
    cli = tmp_path / "cli.py"
    assert main(["export", "--to", "blender", str(mesh), "-o", str(cli), "--up", "+z"]) == 0
    ours, theirs = _scene(first)["mesh"], _scene(cli)["mesh"]
    assert ours["positions"] == theirs["positions"] and ours["faces"] == theirs["faces"]


def test_a_target_that_refuses_the_mesh_says_so(tmp_path: Path) -> None:
    mesh = tmp_path / "ball.obj"
    trimesh.creation.icosphere(subdivisions=1).export(mesh)
    state = _window_state(tmp_path, mesh)
    assert export_look(state, "vrm") is None
    assert any("is not a VRM avatar" in m.text for m in state.messages.visible())
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_the_export_action_takes_the_chosen_program(tmp_path: Path) -> None:
    state = make_state(tmp_path)
    commands = FakeCommands()
    state.export_target = "gltf"
    Actions(state, commands).run("export_look")
    assert ("export_look", "gltf") in commands.calls


def test_the_output_tab_shows_the_export_section() -> None:
    tabs = dict(panels.panel_tabs())
    assert "Export" in [name for name, _, _ in tabs["Output"]]
