"""Per-material looks: a ``MaterialLook`` holds only what it sets and the rest inherits the
scene's (``material_settings``); sessions store them by material name, nested like the tree;
the command line sets them in three forms whose values may hold colons and commas, with the
global flags' names and parsers, today's override keys as aliases, and each refusal one
sentence."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from materialfixtures import TWO_TONE_GGR

from celviewer.cli import main
from celviewer.cli_materials import parse_material
from celviewer.cli_render import build_render_parser
from celviewer.cli_settings import resolve_settings
from celviewer.core.errors import CelviewerError, SessionError
from celviewer.core.shading.ggr import load_ramp_spec
from celviewer.options import (
    MaterialLook,
    OptionError,
    Settings,
    material_settings,
    settings_problem,
    to_dict,
)
from celviewer.session import SESSION_FORMAT, SESSION_VERSION, load_session, save_session


def _resolve(*flags: str, warnings: list[str] | None = None) -> Settings:
    args = build_render_parser().parse_args(["m.obj", "-o", "x.png", *flags])
    return resolve_settings(args, warnings=warnings)


def _refused(capsys, *flags: str) -> str:
    with pytest.raises(SystemExit) as stop:
        build_render_parser().parse_args(["m.obj", "-o", "x.png", *flags])
    assert stop.value.code == 2
    return capsys.readouterr().err.strip()


# --- the object ----------------------------------------------------------------------------


def test_a_material_look_holds_what_it_sets_and_inherits_the_rest() -> None:
    settings = Settings()
    settings.rim.width = 0.1
    settings.materials["skin"] = MaterialLook({"rim.color": [1, 0, 0, 1], "highlight.size": 0.05})
    skin = material_settings(settings, "skin")
    assert skin.rim.color == (1.0, 0.0, 0.0, 1.0) and skin.highlight.size == 0.05
    assert skin.rim.width == 0.1 and skin.materials == {}
    assert material_settings(settings, "hair").rim.color == settings.rim.color
    assert settings.rim.color == Settings().rim.color  # the scene's is untouched
    assert to_dict(settings.materials) == {"skin": {"rim": {"color": [1.0, 0.0, 0.0, 1.0]},
                                                    "highlight": {"size": 0.05}}}
    settings.materials["skin"].unset("rim.color")
    assert "rim.color" not in settings.materials["skin"]


@pytest.mark.parametrize(("name", "value", "sentence"), [
    ("lights.color", (1.0, 0.0, 0.0), "lights cannot be set per material: they belong to the "
                                      "scene"),
    ("view.msaa", 2, "view.msaa cannot be set per material: it belongs to the scene"),
    ("outline.method", "hull", "outline.method cannot be set per material: it belongs to the "
                               "scene"),
    ("rim.width", 2.0, "rim.width must be between 0 and 1, got 2.0"),
    ("rim.width", "wide", "rim.width must be a finite number, got 'wide'"),
    ("glow", 1, "there is no option 'glow'"),
])
def test_a_material_look_refuses_with_one_sentence(name: str, value, sentence: str) -> None:
    look = MaterialLook({"rim.color": (1.0, 1.0, 1.0, 1.0)})
    with pytest.raises(OptionError) as refused:
        look.set(name, value)
    assert str(refused.value) == sentence
    assert look == MaterialLook({"rim.color": (1.0, 1.0, 1.0, 1.0)})


# --- sessions ------------------------------------------------------------------------------


def test_material_looks_round_trip_through_a_session_by_name(tmp_path: Path) -> None:
    settings = Settings()
    settings.materials = {"skin": MaterialLook({"ramp.texels": [(0.1, 0.2, 0.3)] * 2,
                                                "ramp.stops": [], "shading.mode": "flat"}),
                          "right side": MaterialLook({"outline.enabled": False})}
    save_session(settings, tmp_path / "s.json")
    data = json.loads((tmp_path / "s.json").read_text())
    assert data["version"] == SESSION_VERSION
    assert data["materials"]["right side"] == {"outline": {"enabled": False}}
    assert data["materials"]["skin"]["shading"] == {"mode": "flat"}
    loaded = load_session(tmp_path / "s.json")
    assert loaded.materials == settings.materials and to_dict(loaded) == to_dict(settings)


def _session(tmp_path: Path, version: int, materials) -> Path:
    data = {**to_dict(Settings()), "materials": materials}
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"format": SESSION_FORMAT, "version": version, **data}))
    return path


@pytest.mark.parametrize(("version", "materials", "sentence"), [
    (3, {"skin": {"outline": {"width": 65}}},
     'bad.json: materials["skin"].outline.width must be between 0 and 64 pixels, got 65.0'),
    (3, {"skin": {"view": {"msaa": 2}}},
     'bad.json: materials["skin"]: view.msaa cannot be set per material: it belongs to the '
     'scene'),
    (3, {"skin": {"rim": {"glow": 1}}}, "bad.json: materials[\"skin\"] has unknown key "
                                        "'rim.glow'"),
    (3, {"skin": 3}, 'bad.json: materials["skin"] must be an object, got int'),
    (2, [{"name": "skin", "outline_width": 65}],
     'bad.json: materials["skin"].outline.width must be between 0 and 64 pixels, got 65.0'),
    (2, [{"name": "skin", "glow": 1}], "bad.json: materials[0] has unknown key 'glow'"),
    (2, [{"name": "skin", "casts_lines": "no"}],
     'bad.json: materials["skin"].outline.enabled must be true or false, got \'no\''),
])
def test_a_bad_material_look_in_a_session_is_refused_by_its_path(tmp_path: Path, version: int,
                                                                  materials, sentence) -> None:
    with pytest.raises(SessionError) as refused:
        load_session(_session(tmp_path, version, materials))
    assert str(refused.value).rstrip(".") == sentence


def test_a_version_2_session_without_materials_loads_with_none(tmp_path: Path) -> None:
    data = to_dict(Settings())
    del data["materials"]
    path = tmp_path / "old.json"
    path.write_text(json.dumps({"format": SESSION_FORMAT, "version": 2, **data}))
    assert load_session(path).materials == {}


def test_a_session_loads_the_path_that_exists(tmp_path: Path) -> None:
    (tmp_path / "meshes").mkdir()
    mesh = tmp_path / "meshes" / "cow.obj"
    mesh.write_text("v 0 0 0\n")
    settings = Settings()
    settings.mesh.path = str(mesh)
    (tmp_path / "sessions").mkdir()
    save_session(settings, tmp_path / "sessions" / "s.json")
    data = json.loads((tmp_path / "sessions" / "s.json").read_text())
    assert data["mesh"]["path"] == "../meshes/cow.obj"
    assert data["absolute_paths"]["mesh"]["path"] == str(mesh)
    moved = tmp_path / "elsewhere"
    moved.mkdir()
    (tmp_path / "sessions" / "s.json").rename(moved / "s.json")  # the relative path breaks
    assert load_session(moved / "s.json").mesh.path == str(mesh)
    copy = tmp_path / "copy"  # the session moved with a copy of its mesh: the copy
    (copy / "meshes").mkdir(parents=True)
    (copy / "sessions").mkdir()
    (copy / "meshes" / "cow.obj").write_text("v 0 0 0\n")
    (moved / "s.json").rename(copy / "sessions" / "s.json")
    assert load_session(copy / "sessions" / "s.json").mesh.path == str(copy / "meshes" /
                                                                       "cow.obj")


# --- the command line ----------------------------------------------------------------------


def test_todays_form_and_keys_still_work() -> None:
    settings = _resolve("--material", "left:outline_color=1,0,0,outline_width=4,casts_lines=no",
                        "--material", "right side:ramp=article,shade_color=#0000ff")
    left, right = (material_settings(settings, name) for name in ("left", "right side"))
    assert (left.outline.color, left.outline.width, left.outline.enabled) == (
        (1.0, 0.0, 0.0, 1.0), 4.0, False)
    assert not any((left.lines.crease, left.lines.boundary))  # it casts no lines either
    assert right.ramp.source == "article" and len(right.ramp.texels) == 16
    assert right.shading.shade_color == (0.0, 0.0, 1.0, 1.0)
    assert settings_problem(settings) is None


def test_values_with_commas_and_colons_in_both_forms() -> None:
    stops = "0:#303030,0.5:#ffffff"
    set_form = _resolve("--material", "skin", "--material-set", f"ramp-stops={stops}",
                        "--material-set", "rim-color=1,0.5,0,1")
    colon_form = _resolve("--material", f"skin:ramp-stops={stops},rim_color=1,0.5,0,1")
    for settings in (set_form, colon_form):
        skin = material_settings(settings, "skin")
        assert [p for p, _ in skin.ramp.stops] == [0.0, 0.5]
        assert skin.ramp.source == "stops" and skin.ramp.texels[-1] == (1.0, 1.0, 1.0)
        assert skin.rim.color == (1.0, 0.5, 0.0, 1.0)
        assert settings.ramp == Settings().ramp  # the scene's ramp is untouched
    assert set_form.materials == colon_form.materials


def test_a_ggr_ramp_per_material(tmp_path: Path) -> None:
    gradient = tmp_path / "two tones, warm.ggr"  # a comma in the name: --material-set takes it
    gradient.write_bytes(TWO_TONE_GGR)
    settings = _resolve("--material", "skin", "--material-set", f"ramp={gradient}")
    skin = material_settings(settings, "skin").ramp
    loaded = load_ramp_spec(str(gradient), 16)
    assert skin.texels == loaded.ramp.to_settings() and skin.stops == loaded.stops
    assert skin.source == str(gradient)


@pytest.mark.parametrize("flags", [
    ["--material", r"skin:ramp=C:\ramps\warm.ggr"],
    ["--material", "skin", "--material-set", r"ramp=C:\ramps\warm.ggr"],
])
def test_a_windows_path_that_is_not_there_is_refused_naming_it(flags) -> None:
    with pytest.raises(CelviewerError) as refused:
        _resolve(*flags)
    assert str(refused.value) == r"--material skin: C:\ramps\warm.ggr: no such gradient file."


def test_a_look_file_per_material_warns_of_its_scene_options(tmp_path: Path) -> None:
    from celviewer.look import save_look

    looked = Settings()
    looked.rim.width = 0.3
    looked.lights[0].color = (1.0, 0.5, 0.5)
    save_look(looked, tmp_path / "rim.json")
    warnings: list[str] = []
    settings = _resolve("--material", f"skin={tmp_path / 'rim.json'}", warnings=warnings)
    assert material_settings(settings, "skin").rim.width == 0.3
    assert settings.rim.width == 0.0 and settings.lights[0].color == (1.0, 1.0, 1.0)
    assert len(warnings) == 1
    assert warnings[0].startswith("rim.json: shading.combine, shading.ambient, lights")
    assert warnings[0].endswith("cannot be set per material; left out for 'skin'.")
    assert "rim.width" not in warnings[0]


def test_inherit_and_none() -> None:
    settings = _resolve("--shade-color", "#ff0000", "--material", "skin:shade-color=none",
                        "--material", "hair:rim=0.2", "--material", "hair:rim=inherit")
    assert material_settings(settings, "skin").shading.shade_color is None
    assert "hair" not in settings.materials  # nothing of its own left


def test_width_zero_turns_a_materials_outline_off() -> None:
    skin = material_settings(_resolve("--material", "skin:outline=0"), "skin").outline
    assert not skin.enabled and skin.width == Settings().outline.width


@pytest.mark.parametrize(("flags", "fragment"), [
    (["--material", "nocolon:"], "expected NAME:key=value"),
    (["--material", "skin:glow=1"], "skin: unknown material setting 'glow'"),
    (["--material", "skin:outline_width=65"], "skin: outline_width must be between 0 and 64 "
                                              "pixels, got 65.0"),
    (["--material", "skin:casts_lines=maybe"], "casts_lines: must be yes or no"),
    (["--material", "skin:outline_color=2,0,0"], "outline_color: colour must have components "
                                                 "in 0..1"),
    (["--material", "skin:msaa=2"], "msaa cannot be set per material: it belongs to the "
                                    "scene"),
    (["--material", "skin:light=dir:0,0,1"], "lights cannot be set per material: they "
                                             "belong to the scene"),
    (["--material-set", "rim=0.2"], "'rim=0.2' needs a --material NAME before it"),
    (["--material", "skin", "--material-set", "rim"], "expected KEY=VALUE"),
    (["--material", "skin", "--material-set", "fov=30"], "skin: fov cannot be set per "
                                                         "material"),
])
def test_bad_material_flags_are_one_sentence(capsys, flags, fragment) -> None:
    message = _refused(capsys, *flags)
    assert fragment in message and "\n" not in message and message.startswith("celviewer: ")


def test_the_colon_form_splits_where_a_key_starts() -> None:
    steps = parse_material("Mat:01:rim=0.2,rim-color=1,0,0")
    assert [(s.material, s.key, s.value) for s in steps] == [
        ("Mat:01", "rim", 0.2), ("Mat:01", "rim-color", (1.0, 0.0, 0.0, 1.0))]
    assert parse_material("skin") == "skin"


def test_an_unknown_ramp_preset_is_refused() -> None:
    with pytest.raises(CelviewerError, match="neon-nowhere"):
        _resolve("--material", "skin:ramp=neon-nowhere")


def test_render_with_material_looks_and_a_name_the_mesh_lacks(tmp_path: Path, capsys) -> None:
    from materialfixtures import solid, write_two_material_obj

    mesh = write_two_material_obj(tmp_path, solid((255, 0, 0, 255)), solid((0, 255, 0, 255)))
    out = tmp_path / "out.png"
    code = main(["render", str(mesh), "-o", str(out), "--size", "64x48", "--mode", "textured",
                 "--material", "left:outline_color=#ff00ff,outline_width=4",
                 "--material", "nowhere:casts_lines=no"])
    assert code == 0 and out.is_file()
    err = capsys.readouterr().err
    assert "has no material 'nowhere'" in err and "'left'" in err and "'right'" in err
