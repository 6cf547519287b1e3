"""The Output tab's Export: the look written for another program from the window, as
``celviewer export --to TARGET`` writes it, into the screenshot folder without overwriting."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import trimesh
from test_app_actions import FakeCommands, make_state

from celviewer.app.actions import Actions
from celviewer.app.documents.files import answer_dialog
from celviewer.app.output.look_export import can_save, export_look, save_model
from celviewer.app.panels import layout as panels
from celviewer.cli import main
from celviewer.core.io import load_mesh
from celviewer.export.gltf_write import read_glb

from paths import DATA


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


# --- Save as VRM / GLB --------------------------------------------------------------------------

CONFORMANCE = DATA / "vrm" / "vrmmetalkit_mtoon_conformance" / "mtoon_default.vrm"
GODETTE = DATA / "vrm" / "godot_vrm_godette" / "Godette_vrm_v4.vrm"


def _opened_state(tmp_path: Path, source: Path):
    """The window's state with ``source`` shown in the look it opens in."""
    from celviewer.core.io.opening import opening_look
    from celviewer.options import Settings

    state = _window_state(tmp_path, source)
    state.settings = opening_look(Settings(), state.mesh.source)
    state.settings.mesh.path = str(source)
    state.settings.export.folder = str(tmp_path / "out")
    return state


def _material_json(path: Path) -> dict:
    return read_glb(path).document


@pytest.mark.parametrize("source, kind", [(CONFORMANCE, "vrm1"), (GODETTE, "vrm0")])
def test_save_as_vrm_writes_the_edited_value_and_nothing_else(tmp_path: Path, source: Path,
                                                              kind: str) -> None:
    state = _opened_state(tmp_path, source)
    assert state.mesh.source.kind == kind
    name = next(m.name for m in state.mesh.source.materials if m.file_look)
    state.settings.materials[name].set("outline.lighting_mix", 0.25)
    saved = save_model(state, "vrm", str(tmp_path / "edited"))
    assert saved == tmp_path / "edited.vrm" and saved.is_file()
    assert any(f"Saved {saved}" in m.text for m in state.messages.visible())
    assert state.last_export == str(saved)
    before, after = read_glb(source), read_glb(saved)
    assert after.rest == before.rest  # the binary chunk byte for byte
    edited = load_mesh(saved).source.materials
    look = next(m.file_look for m in edited if m.name == name)
    assert look["outline.lighting_mix"] == pytest.approx(0.25)
    # the JSON equal but the edited value
    index = next(m.index for m in state.mesh.source.materials if m.name == name)
    if kind == "vrm1":
        changed = after.document["materials"][index]["extensions"]["VRMC_materials_mtoon"]
        assert changed.pop("outlineLightingMixFactor") == pytest.approx(0.25)
        before.document["materials"][index]["extensions"]["VRMC_materials_mtoon"].pop(
            "outlineLightingMixFactor", None)
    else:
        floats = after.document["extensions"]["VRM"]["materialProperties"][index][
            "floatProperties"]
        assert floats.pop("_OutlineLightingMix") == pytest.approx(0.25)
        floats.pop("_OutlineColorMode")
        old = before.document["extensions"]["VRM"]["materialProperties"][index][
            "floatProperties"]
        old.pop("_OutlineLightingMix", None)
        old.pop("_OutlineColorMode", None)
    assert after.document == before.document


def test_save_as_never_overwrites_and_says_so_in_one_sentence(tmp_path: Path) -> None:
    state = _opened_state(tmp_path, CONFORMANCE)
    there = tmp_path / "there.vrm"
    there.write_bytes(b"mine")
    assert save_model(state, "vrm", str(there)) is None
    assert there.read_bytes() == b"mine"
    assert state.messages.last_error == \
        "there.vrm already exists, so it was not overwritten: choose another name."
    # an output the OS refuses: one sentence naming it, nothing left behind
    (tmp_path / "afile").write_text("")
    files = sorted(tmp_path.rglob("*"))
    assert save_model(state, "vrm", str(tmp_path / "afile" / "x.vrm")) is None
    assert "x.vrm" in state.messages.last_error and "\n" not in state.messages.last_error
    assert sorted(tmp_path.rglob("*")) == files


def test_save_as_glb_writes_mtoon_onto_a_glb_and_refuses_other_files(tmp_path: Path) -> None:
    cube = DATA / "vrm" / "three_vrm_mtoon_cube_gltf" / "khr_emissive_strength_mtoon_packed.glb"
    state = _opened_state(tmp_path, cube)
    assert not can_save(state, "vrm") and can_save(state, "gltf")
    saved = save_model(state, "gltf", str(tmp_path / "cube"))
    assert saved == tmp_path / "cube.glb" and read_glb(saved).rest == read_glb(cube).rest
    assert save_model(state, "vrm", str(tmp_path / "cube")) is None
    assert "Save as VRM saves a VRM avatar" in state.messages.last_error


@pytest.mark.parametrize("native", [True, False])
def test_the_save_as_vrm_action_asks_where(tmp_path: Path, native: bool) -> None:
    state = _opened_state(tmp_path, CONFORMANCE)
    state.native_dialogs = native
    commands = FakeCommands()
    Actions(state, commands).run("save_vrm")
    if native:
        assert commands.calls == [("browse", "vrm_save")]
    else:  # the Export section's field, offering a free name in the screenshot folder
        assert commands.calls == [] and state.open_section == "Export"
        assert state.fields.model.focus_requested
        assert state.fields.model.path == str(tmp_path / "out" / "mtoon_default-edited-0001.vrm")
    answer_dialog(state, commands, "vrm_save", "x.vrm")
    assert commands.calls[-1] == ("save_model", "vrm", "x.vrm")


def test_the_save_as_entries_are_enabled_for_the_files_they_save(tmp_path: Path) -> None:
    from celviewer.app.actions import ACTIONS_BY_NAME

    state = make_state(tmp_path)
    vrm, glb = (ACTIONS_BY_NAME[name].menu for name in ("save_vrm", "save_glb"))
    assert not vrm.enabled(state) and not glb.enabled(state)
    Actions(state, FakeCommands()).run("save_vrm")
    assert "open one first" in state.messages.last_error
    state = _opened_state(tmp_path, CONFORMANCE)
    assert vrm.enabled(state) and glb.enabled(state)
