"""The settings tree: session round trips, precedence, bad session files."""

from __future__ import annotations

import json

import pytest

from celviewer.cli_values import parse_light
from celviewer.core.errors import SessionError
from celviewer.options import (
    Light,
    Settings,
    cli_options,
    from_dict,
    parse_color,
    parse_size,
    to_dict,
)
from celviewer.session import SESSION_VERSION, load_session, save_session


def test_session_round_trip_keeps_every_field(tmp_path):
    settings = Settings()
    settings.mesh.path = str(tmp_path / "cow.obj")
    settings.mesh.texture = str(tmp_path / "cow.png")
    settings.shading.mode = "textured"
    settings.shading.lighting = "vertex"
    settings.shading.combine = "sum"
    settings.lights = [Light("point", (0.1, 0.2, 0.3), 1.5), Light("directional", (0, 1, 0))]
    settings.ramp.texels = [(0.1, 0.2, 0.3), (0.9, 0.8, 0.7)]
    settings.outline.width = 7.0
    settings.outline.method = "hull"
    settings.camera.azimuth = 42.0
    settings.view.background = (0.1, 0.2, 0.3, 1.0)
    path = tmp_path / "session.json"
    save_session(settings, path)
    assert to_dict(load_session(path)) == to_dict(settings)


def test_session_paths_are_relative_to_the_session_file(tmp_path):
    settings = Settings()
    settings.mesh.path = str(tmp_path / "meshes" / "cow.obj")
    save_session(settings, tmp_path / "s.json")
    assert json.loads((tmp_path / "s.json").read_text())["mesh"]["path"] == "meshes/cow.obj"
    moved = tmp_path / "moved"
    moved.mkdir()
    (tmp_path / "s.json").rename(moved / "s.json")
    assert load_session(moved / "s.json").mesh.path == str(moved / "meshes" / "cow.obj")


def test_missing_keys_take_defaults():
    settings = from_dict({"shading": {"mode": "flat"}})
    assert settings.shading.mode == "flat"
    assert settings.outline.width == Settings().outline.width


@pytest.mark.parametrize(("content", "message"), [
    ("", "empty"),
    ("{not json", "not valid JSON"),
    ('{"format": "something-else", "version": 1}', "not a celviewer session"),
    ('{"format": "celviewer-session"}', "no session version"),
    (f'{{"format": "celviewer-session", "version": {SESSION_VERSION + 1}}}', "newer celviewer"),
    ('{"format": "celviewer-session", "version": 1, "shading": {"mode": "neon"}}',
     "shading.mode must be one of"),
    ('{"format": "celviewer-session", "version": 1, "outline": {"width": "wide"}}',
     "outline.width must be a finite number"),
    ('{"format": "celviewer-session", "version": 1, "lights": [{"radius": true}]}',
     "lights[0].radius must be a finite number"),
    ('{"format": "celviewer-session", "version": 1, "bogus": 1}', "unknown key 'bogus'"),
])
def test_bad_session_files_name_the_file_and_the_problem(tmp_path, content, message):
    path = tmp_path / "broken-session.json"
    path.write_text(content)
    with pytest.raises(SessionError) as error:
        load_session(path)
    assert str(error.value).startswith("broken-session.json: ")
    assert message in str(error.value)


def test_missing_session_file():
    with pytest.raises(SessionError, match=r"nowhere\.json: no such session file"):
        load_session("nowhere.json")


def test_save_is_atomic_and_keeps_the_old_file_on_failure(tmp_path, monkeypatch):
    path = tmp_path / "s.json"
    save_session(Settings(), path)
    before = path.read_text()

    def explode(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr("os.replace", explode)
    changed = Settings()
    changed.outline.width = 9.0
    with pytest.raises(OSError):
        save_session(changed, path)
    assert path.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ["s.json"]


def test_every_cli_flag_maps_to_a_settings_field():
    flags = {option.flag: option.path for option in cli_options()}
    assert flags["--mode"] == ("shading", "mode")
    assert flags["--outline"] == ("outline", "width")
    assert flags["--ramp"] == ("ramp", "source")
    assert len(flags) == len(set(flags))


@pytest.mark.parametrize(("text", "expected"), [
    ("dir:0,0,1", Light("directional", (0.0, 0.0, 1.0))),
    ("point:1,2,3,0.5", Light("point", (1.0, 2.0, 3.0), 0.5)),
])
def test_parse_light(text, expected):
    assert parse_light(text) == expected


@pytest.mark.parametrize("text", ["dir:0,0,0", "point:1,2,3,-1", "spot:1,2,3", "dir:a,b,c",
                                  "dir:1,2", "point:nan,0,0,1"])
def test_parse_light_rejects(text):
    with pytest.raises(ValueError):
        parse_light(text)


def test_parse_size_and_color():
    assert parse_size("640x480") == (640, 480)
    assert parse_color("#ff0000") == (1.0, 0.0, 0.0, 1.0)
    assert parse_color("0,0.5,1,0") == (0.0, 0.5, 1.0, 0.0)
    for bad in ("640", "0x10", "axb"):
        with pytest.raises(ValueError):
            parse_size(bad)
    for bad in ("#ff00", "2,0,0", "red"):
        with pytest.raises(ValueError):
            parse_color(bad)
