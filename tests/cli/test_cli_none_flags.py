"""``--flag none`` for an option whose default is None: the session's or the look's value
gives way to that default, as any flag wins over a session."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from celviewer.cli import main
from celviewer.cli_render import build_render_parser
from celviewer.cli_settings import resolve_settings
from celviewer.options import Settings
from celviewer.session import save_session

BASE = ["--size", "64x64", "--msaa", "0", "--outline", "0", "--base-color", "#ffffff",
        "--projection", "orthographic", "--view", "0,0", "--light=dir:1,0,0"]


@pytest.fixture
def sphere(tmp_path):
    import trimesh

    path = tmp_path / "sphere.obj"
    trimesh.creation.icosphere(subdivisions=3).export(path)
    return path


def picture(capsys, tmp_path, *args: str) -> np.ndarray:
    out = tmp_path / "out.png"
    code = main(["render", *args, *BASE, "-o", str(out), "--force"])
    assert code == 0, capsys.readouterr().err
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


def test_none_clears_a_sessions_shade_colour(capsys, tmp_path, sphere):
    settings = Settings()
    settings.mesh.path = str(sphere)
    plain_session = tmp_path / "plain.json"
    save_session(settings, plain_session)
    settings.shading.shade_color = (1.0, 0.0, 0.0, 1.0)
    session = tmp_path / "red-shade.json"
    save_session(settings, session)
    plain = picture(capsys, tmp_path, "--session", str(plain_session))
    shaded = picture(capsys, tmp_path, "--session", str(session))
    cleared = picture(capsys, tmp_path, "--session", str(session), "--shade-color", "none")
    assert shaded[32, 20].tolist() == [255, 51, 51]  # the dark side takes the red shade
    assert (cleared == plain).all()


def test_none_clears_a_looks_shade_colour(capsys, tmp_path, sphere):
    looked = picture(capsys, tmp_path, str(sphere), "--look", "mtoon")
    cleared = picture(capsys, tmp_path, str(sphere), "--look", "mtoon", "--shade-color", "NONE")
    assert not (looked == cleared).all()
    args = build_render_parser().parse_args([str(sphere), "--look", "mtoon",
                                             "--shade-color", "none", "-o", "x.png"])
    assert resolve_settings(args).shading.shade_color is None


def test_none_works_for_every_optional_flag(tmp_path, sphere):
    settings = Settings()
    settings.mesh.path = str(sphere)
    settings.lines.crease_width = 9.0
    settings.lines.crease_color = (1.0, 0.0, 0.0, 1.0)
    session = tmp_path / "lines.json"
    save_session(settings, session)
    parser = build_render_parser()
    kept = resolve_settings(parser.parse_args([str(sphere), "--session", str(session),
                                               "-o", "x.png"]))
    assert kept.lines.crease_width == 9.0
    cleared = resolve_settings(parser.parse_args(
        [str(sphere), "--session", str(session), "--crease-line-width", "none",
         "--crease-line-color", "none", "-o", "x.png"]))
    assert cleared.lines.crease_width is None and cleared.lines.crease_color is None


def test_a_bad_value_for_an_optional_flag_is_still_refused(capsys, sphere):
    with pytest.raises(SystemExit):
        build_render_parser().parse_args([str(sphere), "--crease-line-width", "wide"])
    assert "invalid float value: 'wide'" in capsys.readouterr().err
