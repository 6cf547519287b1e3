"""The look flags from the command line: each term reaches the picture, --look takes a
preset or a file, and flags given with a look win; look and session files round-trip."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from celviewer.cli import main
from celviewer.cli_values import parse_light
from celviewer.look import LOOK_PRESETS, apply_look, load_look, look_of, save_look
from celviewer.options import Light, Settings, to_dict
from celviewer.session import SESSION_VERSION, load_session, save_session

BASE = ["--size", "64x64", "--msaa", "0", "--outline", "0", "--base-color", "#ffffff",
        "--background", "#0000ff", "--projection", "orthographic",
        "--view", "0,0"]  # from the front (a mesh is otherwise first seen three-quarter)


@pytest.fixture
def sphere(tmp_path):
    import trimesh

    mesh = trimesh.creation.icosphere(subdivisions=4)
    path = tmp_path / "sphere.obj"
    mesh.export(path)
    return path


def render(capsys, tmp_path, sphere, *flags: str) -> np.ndarray:
    out = tmp_path / "out.png"
    code = main(["render", str(sphere), *BASE, *flags, "-o", str(out), "--force"])
    assert code == 0, capsys.readouterr().err
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


def test_each_look_flag_reaches_the_picture(capsys, tmp_path, sphere):
    front = "--light=dir:0,0,1"
    plain = render(capsys, tmp_path, sphere, front)
    red = render(capsys, tmp_path, sphere, "--light=dir:0,0,1;color=#ff0000;intensity=1")
    assert red[32, 32].tolist()[0] == 255 and red[32, 32, 1] < plain[32, 32, 1]
    half = render(capsys, tmp_path, sphere, "--light=dir:0,0,1;intensity=0.5")
    assert half[32, 32, 0] == 128 and plain[32, 32, 0] == 255
    shaded = render(capsys, tmp_path, sphere, "--light=dir:1,0,0", "--shade-color", "#ff0000")
    # The dark side: the article's darkest texel v = 0.2 gives mix(red, white, 0.2).
    assert shaded[32, 20].tolist() == [255, 51, 51]
    highlight = render(capsys, tmp_path, sphere, front, "--highlight", "0.05",
                       "--highlight-color", "#00ff00")
    assert highlight[32, 32].tolist() == [0, 255, 0]
    rim = render(capsys, tmp_path, sphere, front, "--rim", "0.3", "--rim-color", "#00ff00")
    assert rim[32, 32].tolist() == plain[32, 32].tolist()
    assert (rim == [0, 255, 0]).all(axis=2).sum() > 50


def test_look_presets_and_files_from_the_command_line(capsys, tmp_path, sphere):
    anime = render(capsys, tmp_path, sphere, "--look", "anime")
    article = render(capsys, tmp_path, sphere, "--look", "article")
    assert not np.array_equal(anime, article)
    path = tmp_path / "mine.json"
    save_look(apply_look(Settings(), LOOK_PRESETS["anime"]), path)
    assert np.array_equal(render(capsys, tmp_path, sphere, "--look", str(path)), anime)
    # A flag given with the look wins over it.
    no_rim = render(capsys, tmp_path, sphere, "--look", "anime", "--rim", "0")
    assert not np.array_equal(no_rim, anime)


def test_a_bad_look_is_one_sentence(capsys, tmp_path, sphere):
    code = main(["render", str(sphere), "--look", "neon", "-o", str(tmp_path / "x.png")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "neither a look preset" in err and len(err.splitlines()) == 1


def test_a_light_spec_with_keys_parses():
    light = parse_light("point:0.1,0.2,0.3,2;color=#ff8000;intensity=2")
    assert light.kind == "point" and light.radius == 2.0 and light.intensity == 2.0
    assert light.color == (1.0, 128 / 255, 0.0)
    with pytest.raises(ValueError, match="intensity"):
        parse_light("dir:0,0,1;intensity=17")


def test_every_preset_round_trips_through_a_look_file(tmp_path):
    for name, look in LOOK_PRESETS.items():
        settings = apply_look(Settings(), look, name)
        path = tmp_path / f"{name}.json"
        save_look(settings, path)
        assert json.loads(path.read_text())["format"] == "celviewer-look"
        again = apply_look(Settings(), load_look(path), path.name)
        assert to_dict(again) == to_dict(settings)
        assert look_of(again)["ramp"] == look_of(settings)["ramp"]


def test_a_session_keeps_every_look_term(tmp_path):
    settings = apply_look(Settings(), LOOK_PRESETS["anime"])
    settings.lights = [Light(color=(1.0, 0.5, 0.25), intensity=0.75)]
    settings.rim.light_mix = 0.5
    save_session(settings, tmp_path / "s.json")
    assert json.loads((tmp_path / "s.json").read_text())["version"] == SESSION_VERSION
    assert to_dict(load_session(tmp_path / "s.json")) == to_dict(settings)


def test_a_looks_ramp_names_a_ramp_preset_only_when_it_has_its_texels():
    from celviewer.core.shading.ramp import PRESETS

    for name, look in LOOK_PRESETS.items():
        source = look["ramp"]["source"]
        if source in PRESETS:
            assert [list(t) for t in PRESETS[source].to_settings()] == look["ramp"]["texels"]
        else:
            assert source == f"look:{name}"
