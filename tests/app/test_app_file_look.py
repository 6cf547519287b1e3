"""The window opens a file in the look it gives, by the loading path's one rule
(``core.io.opening``), as ``celviewer render`` does: a VRM's MToon materials in their MToon
look, the command line's flags and ``--material`` values over it, a session's mesh, a
reload and an attached texture in the look they have, and not as an undo step."""

from __future__ import annotations

from pathlib import Path

from test_app_actions import make_state
from test_app_controllers import Loading

from celviewer.app.editing.undo import take_snapshot
from celviewer.core.io import load_mesh
from celviewer.options import MaterialLook

SWEEP = Path(__file__).resolve().parents[1] / "data" / "vrm" / "vrmmetalkit_mtoon_conformance"
SHIFT = SWEEP / "mtoon_shadingShift_1.vrm"
TOONY = SWEEP / "mtoon_shadingToony_0.vrm"


def _file_look(path: Path) -> tuple[str, dict]:
    (material,) = load_mesh(path).source.materials
    assert material.file_look
    return material.name, dict(material.file_look)


def test_a_vrm_opens_in_its_mtoon_look_and_that_is_not_an_undo_step(tmp_path):
    name, look = _file_look(SHIFT)
    loading = Loading(tmp_path)
    loading.controller.open_mesh(str(SHIFT))
    loading.settle()
    state = loading.state
    assert state.settings.materials[name] == MaterialLook(look)
    assert state.settings.materials[name].get("shading.ramp_domain") == "half-lambert"
    texts = [message.text for message in state.messages.visible()]
    assert any(text.startswith("Opened mtoon_shadingShift_1.vrm") for text in texts)
    assert "1 of its 1 materials open in their MToon look (the Materials panel shows it)" \
        in texts
    state.history.observe(take_snapshot(state.settings))  # the window's next settled frame
    assert state.history.undo_label is None  # opening a file is not an edit


def test_the_command_lines_flags_and_material_values_win_over_the_files_look(tmp_path):
    name, look = _file_look(SHIFT)
    state = make_state(tmp_path)
    state.settings.materials[name] = MaterialLook({"rim.width": 0.3})  # --material NAME:rim=0.3
    loading = Loading(tmp_path, given=("shading.shade_color", "outline.color"), state=state)
    loading.controller.open_mesh(str(SHIFT))
    loading.settle()
    opened = loading.state.settings.materials[name]
    assert "shading.shade_color" not in opened and "outline.color" not in opened
    assert opened.get("rim.width") == 0.3
    assert opened.get("rim.fresnel_power") == look["rim.fresnel_power"]


def test_a_later_file_replaces_what_an_earlier_one_or_an_edit_left_under_its_name(tmp_path):
    name, look = _file_look(TOONY)
    loading = Loading(tmp_path)
    settings = loading.state.settings
    # an earlier avatar's material of the same name (VRoid's avatars share theirs), edited
    settings.materials[name] = MaterialLook({"rim.lift": 0.5, "shading.ramp_domain": "clamp"})
    settings.materials["other"] = MaterialLook({"rim.width": 0.2})
    loading.controller.open_mesh(str(TOONY))
    loading.settle()
    assert settings.materials[name] == MaterialLook(look)
    assert settings.materials["other"] == MaterialLook({"rim.width": 0.2})  # not this file's


def test_a_session_reload_or_texture_keeps_the_look_it_has(tmp_path):
    name, _ = _file_look(SHIFT)
    loading = Loading(tmp_path, given=None)  # the window was opened on a session
    settings = loading.state.settings
    settings.materials[name] = MaterialLook({"rim.width": 0.25})
    loading.controller.open_mesh(str(SHIFT), keep_view=True)
    loading.settle()
    assert settings.materials[name] == MaterialLook({"rim.width": 0.25})
    loading.controller.open_mesh(str(SHIFT))  # opened in the window later: its file's look
    loading.settle()
    assert settings.materials[name].get("shading.ramp_domain") == "half-lambert"
    assert "rim.width" not in settings.materials[name]
