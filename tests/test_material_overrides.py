"""Per-material overrides: sessions keep them by material name, the CLI's --material sets the
same keys, and a value outside its declaration is refused with the declared sentence."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from celviewer.cli import build_render_parser, parse_material, resolve_settings
from celviewer.core.errors import CelviewerError, SessionError
from celviewer.options import (
    MaterialOverride,
    Settings,
    settings_problem,
    to_dict,
)
from celviewer.session import SESSION_FORMAT, SESSION_VERSION, load_session, save_session


def test_overrides_round_trip_through_a_session(tmp_path: Path) -> None:
    settings = Settings()
    settings.materials = [
        MaterialOverride("skin", ramp="warm-cool", ramp_texels=[(0.1, 0.2, 0.3), (1.0, 1.0, 1.0)],
                         shade_color=(0.5, 0.2, 0.3, 1.0), outline_width=5.5),
        MaterialOverride("hair", outline_color=(0.2, 0.1, 0.0, 1.0), casts_lines=False)]
    save_session(settings, tmp_path / "look.json")
    data = json.loads((tmp_path / "look.json").read_text())
    assert [m["name"] for m in data["materials"]] == ["skin", "hair"]
    loaded = load_session(tmp_path / "look.json")
    assert loaded.materials == settings.materials
    assert to_dict(loaded) == to_dict(settings)


def test_a_session_without_materials_loads_with_none(tmp_path: Path) -> None:
    data = to_dict(Settings())
    del data["materials"]
    path = tmp_path / "old.json"
    path.write_text(json.dumps({"format": SESSION_FORMAT, "version": SESSION_VERSION, **data}))
    assert load_session(path).materials == []


def test_a_session_with_a_bad_override_is_refused_by_its_field(tmp_path: Path) -> None:
    data = to_dict(Settings())
    data["materials"] = [{"name": "skin", "outline_width": 65}]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"format": SESSION_FORMAT, "version": SESSION_VERSION, **data}))
    with pytest.raises(SessionError, match=r"materials\[0\]\.outline_width must be between 0 "
                                           r"and 64 pixels"):
        load_session(path)


def test_cli_material_flag_sets_the_same_keys() -> None:
    args = build_render_parser().parse_args([
        "m.obj", "-o", "x.png",
        "--material", "left:outline_color=1,0,0,outline_width=4,casts_lines=no",
        "--material", "right side:ramp=article,shade_color=#0000ff"])
    settings = resolve_settings(args)
    left, right = settings.materials
    assert (left.name, left.outline_color, left.outline_width, left.casts_lines) == (
        "left", (1.0, 0.0, 0.0, 1.0), 4.0, False)
    assert right.name == "right side" and right.ramp == "article" and len(right.ramp_texels) == 16
    assert right.shade_color == (0.0, 0.0, 1.0, 1.0)
    assert settings_problem(settings) is None


@pytest.mark.parametrize(("text", "fragment"), [
    ("nocolon", "expected NAME:key=value"),
    ("skin:glow=1", "unknown material setting 'glow'"),
    ("skin:outline_width=65", "between 0 and 64 pixels"),
    ("skin:casts_lines=maybe", "yes or no"),
    ("skin:outline_color=2,0,0", "outline_color"),
])
def test_cli_material_flag_refuses_bad_values(text: str, fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        parse_material(text)


def test_unknown_ramp_preset_is_refused() -> None:
    args = build_render_parser().parse_args(["m.obj", "-o", "x.png",
                                             "--material", "skin:ramp=neon-nowhere"])
    with pytest.raises(CelviewerError):
        resolve_settings(args)


def test_render_with_material_overrides_and_a_name_the_mesh_lacks(tmp_path: Path,
                                                                  capsys) -> None:
    from materialfixtures import solid, write_two_material_obj

    from celviewer.cli import main

    mesh = write_two_material_obj(tmp_path, solid((255, 0, 0, 255)), solid((0, 255, 0, 255)))
    out = tmp_path / "out.png"
    code = main(["render", str(mesh), "-o", str(out), "--size", "64x48", "--mode", "textured",
                 "--material", "left:outline_color=#ff00ff,outline_width=4",
                 "--material", "nowhere:casts_lines=no"])
    assert code == 0 and out.is_file()
    err = capsys.readouterr().err
    assert "has no material 'nowhere'" in err and "'left'" in err and "'right'" in err
