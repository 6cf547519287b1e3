"""Every declared option keeps its value wherever its roles say it goes: each option with the
``look`` role through a look file and Compare's Swap, with ``undo`` through an undo step and
back, with ``session`` through a session file, and each per-material option through
``--material``, a session and a look file. The options are read from ``SPECS``, so an option
declared later with a role is covered without editing this file; and what has no role stays
out (a look file refuses it, Swap and undo leave it alone)."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
from rolevalues import as_text, other_value

from celviewer.app.editing.undo import UndoHistory, describe_change, restore_snapshot, take_snapshot
from celviewer.app.viewport.compare import swap_looks
from celviewer.cli_materials import key_problem, material_keys
from celviewer.cli_render import build_render_parser
from celviewer.cli_settings import resolve_settings
from celviewer.look import LookError, apply_look, load_look, save_look
from celviewer.options import (
    SPECS,
    MaterialLook,
    OptionError,
    Settings,
    cli_options,
    get_path,
    material_options,
    material_settings,
    options_with,
    roles_of,
    section_label,
    set_path,
    spec,
    split_name,
    to_dict,
)
from celviewer.session import load_session, save_session


def _get(settings: Settings, name: str) -> Any:
    section, key = split_name(name)
    if section == "lights":
        return getattr(settings.lights[0], key)
    return get_path(settings, (section, key))


def _set(settings: Settings, name: str, value: Any) -> None:
    section, key = split_name(name)
    if section == "lights":
        settings.lights[0] = dataclasses.replace(settings.lights[0], **{key: value})
    else:
        set_path(settings, (section, key), value)


def _changed(name: str, folder: Path | None = None) -> tuple[Settings, Any]:
    settings = Settings()
    value = other_value(spec(name))
    if spec(name).file and folder is not None:
        value = str(folder / value)
    _set(settings, name, value)
    return settings, value


def test_every_option_has_its_roles_resolved_and_visible() -> None:
    for name, declared in SPECS.items():
        assert declared.roles is not None and declared.roles <= {"look", "material", "undo",
                                                                  "session"}, name
        assert roles_of(name) == declared.roles
    assert spec("rim.width").roles == {"look", "material", "undo", "session"}
    assert spec("view.msaa").roles == {"undo", "session"}
    assert "material" not in spec("lights.color").roles and "look" in spec("lights.color").roles
    assert roles_of("materials") == {"look", "undo", "session"}


@pytest.mark.parametrize("name", options_with("look"))
def test_a_look_file_keeps_every_look_option(tmp_path: Path, name: str) -> None:
    settings, value = _changed(name)
    save_look(settings, tmp_path / "look.json")
    assert _get(apply_look(Settings(), load_look(tmp_path / "look.json")), name) == value


@pytest.mark.parametrize("name", [n for n in SPECS if "look" not in roles_of(n)])
def test_a_look_file_carries_nothing_else(tmp_path: Path, name: str) -> None:
    settings, value = _changed(name, tmp_path)
    save_look(settings, tmp_path / "look.json")
    assert _get(apply_look(Settings(), load_look(tmp_path / "look.json")), name) != value
    section, key = split_name(name)
    with pytest.raises(LookError, match="unknown key"):
        entry = {key: to_dict(value)}
        apply_look(Settings(), {section: [entry] if section == "lights" else entry})


def _swapped(saved: Settings) -> SimpleNamespace:
    state = SimpleNamespace(settings=Settings(), compare_saved=saved, ramp_replaced=lambda: None)
    swap_looks(state)
    return state


@pytest.mark.parametrize("name", options_with("look"))
def test_compare_swap_exchanges_every_look_option(name: str) -> None:
    saved, value = _changed(name)
    state = _swapped(saved)
    assert _get(state.settings, name) == value
    assert _get(state.compare_saved, name) == _get(Settings(), name)


@pytest.mark.parametrize("name", [n for n in SPECS if "look" not in roles_of(n)])
def test_compare_swap_leaves_the_scene_alone(name: str) -> None:
    saved, value = _changed(name)
    assert _get(_swapped(saved).settings, name) == _get(Settings(), name) != value


@pytest.mark.parametrize("name", options_with("undo"))
def test_every_undoable_option_is_one_undo_step(name: str) -> None:
    settings = Settings()
    default = _get(settings, name)
    history = UndoHistory(take_snapshot(settings))
    _, value = _changed(name)
    _set(settings, name, value)
    assert history.observe(take_snapshot(settings))
    assert history.undo_label == section_label(split_name(name)[0])
    restore_snapshot(settings, history.undo(take_snapshot(settings)))
    assert _get(settings, name) == default
    restore_snapshot(settings, history.redo(take_snapshot(settings)))
    assert _get(settings, name) == value


@pytest.mark.parametrize("name", [n for n in SPECS if "undo" not in roles_of(n)])
def test_no_other_option_is_an_undo_step(name: str) -> None:
    settings = Settings()
    before = take_snapshot(settings)
    _set(settings, name, _changed(name)[1])
    assert take_snapshot(settings) == before


@pytest.mark.parametrize("name", options_with("session"))
def test_a_session_keeps_every_session_option(tmp_path: Path, name: str) -> None:
    settings, value = _changed(name, tmp_path)
    save_session(settings, tmp_path / "s.json")
    assert _get(load_session(tmp_path / "s.json"), name) == value


# --- per material --------------------------------------------------------------------------


def _material(name: str) -> tuple[Settings, Any]:
    settings = Settings()
    value = other_value(spec(name))
    settings.materials["skin"] = MaterialLook({name: value})
    return settings, value


@pytest.mark.parametrize("name", material_options())
def test_a_material_look_keeps_every_per_material_option_in_a_session(tmp_path: Path,
                                                                       name: str) -> None:
    settings, value = _material(name)
    save_session(settings, tmp_path / "s.json")
    loaded = load_session(tmp_path / "s.json")
    assert loaded.materials == settings.materials
    assert _get(material_settings(loaded, "skin"), name) == value
    assert _get(material_settings(loaded, "other"), name) == _get(Settings(), name)


@pytest.mark.parametrize("name", material_options())
def test_a_material_look_keeps_every_per_material_option_in_a_look_file(tmp_path: Path,
                                                                         name: str) -> None:
    settings, value = _material(name)
    save_look(settings, tmp_path / "look.json")
    looked = apply_look(Settings(), load_look(tmp_path / "look.json"))
    assert _get(material_settings(looked, "skin"), name) == value
    state = _swapped(settings)  # and Compare's Swap carries it
    assert _get(material_settings(state.settings, "skin"), name) == value


#: Per-material options the command line sets only through another key.
_NO_KEY = {"ramp.texels": "ramp= and ramp-stops= bake it"}


@pytest.mark.parametrize("name", material_options())
def test_every_per_material_option_is_set_by_material_set(name: str) -> None:
    if name in _NO_KEY:
        assert name not in material_keys()
        return
    value = other_value(spec(name))
    flag = next((o.flag[2:] for o in cli_options() if o.spec.name == name), name)
    args = build_render_parser().parse_args(
        ["m.obj", "-o", "x.png", "--material", "skin", "--material-set",
         f"{flag}={as_text(spec(name), value)}"])
    settings = resolve_settings(args)
    assert _get(material_settings(settings, "skin"), name) == value
    assert _get(settings, name) == _get(Settings(), name)  # the scene's stays


@pytest.mark.parametrize("option", [o for o in cli_options() if "material" not in o.spec.roles],
                         ids=lambda o: o.flag)
def test_scene_flags_are_refused_per_material_with_a_sentence(option) -> None:
    assert key_problem(option.flag[2:]) == \
        f"{option.flag[2:]} cannot be set per material: it belongs to the scene"


@pytest.mark.parametrize("name", [n for n in SPECS if "material" not in roles_of(n)])
def test_a_material_look_refuses_scene_options(name: str) -> None:
    look = MaterialLook()
    with pytest.raises(OptionError, match=r"cannot be set per material: (it|they) belong"):
        look.set(name, other_value(spec(name)))
    assert not look


def test_undo_labels_name_the_material_looks() -> None:
    before = take_snapshot(Settings())
    settings, _ = _material("rim.width")
    assert describe_change(before, take_snapshot(settings)) == "material looks"
