"""Cast shadows from the command line (issue 24): --shadows casts a sphere's shadow on the
floor under it, a light's ``;shadow=no`` keeps that light from casting, and a bad value is
one sentence."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from shadowscenes import floor_part, sphere_part, write_scene

from celviewer.cli import main

#: From straight above, two bands (dark below N.L 0.5), no lines: the floor is white where
#: the light reaches it and the ramp's darkest grey in the ball's shadow.
BASE = ["--size", "96x96", "--msaa", "0", "--outline", "0", "--lines", "none",
        "--base-color", "#ffffff", "--background", "#0000ff", "--projection", "orthographic",
        "--view", "0,89", "--ramp-stops", "0:#202020,0.5:#ffffff", "--ramp-interp", "constant"]


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ball-floor")
    return write_scene(folder / "scene.obj", [("ball", sphere_part()), ("floor", floor_part())])


def _dark(capsys, tmp_path, scene, *flags: str) -> int:
    """How many pixels are the ramp's darkest grey."""
    out = tmp_path / "out.png"
    code = main(["render", str(scene), *BASE, *flags, "-o", str(out), "--force"])
    assert code == 0, capsys.readouterr().err
    image = np.asarray(Image.open(out).convert("RGB")).astype(int)
    return int((np.abs(image - 0x20).max(axis=2) <= 3).sum())


def test_shadows_and_a_lights_shadow_switch(capsys, tmp_path, scene) -> None:
    # a light a little aside, so that the shadow falls beside the ball, in view from above
    light = "--light=dir:0.5,1,0"
    plain = _dark(capsys, tmp_path, scene, light)
    cast = _dark(capsys, tmp_path, scene, "--shadows", light)
    assert cast - plain > 100, (plain, cast)
    assert _dark(capsys, tmp_path, scene, "--shadows", light + ";shadow=no") == plain
    assert _dark(capsys, tmp_path, scene, "--shadows", light + ";shadow=yes") == cast
    # two lights from nearly the same side: where both shadows overlap the floor is dark;
    # with the first one's shadow off, that light reaches it
    other = "--light=dir:0.6,1,0.15"
    lit = _dark(capsys, tmp_path, scene, light, other)
    assert _dark(capsys, tmp_path, scene, "--shadows", light, other) - lit > 30
    assert _dark(capsys, tmp_path, scene, "--shadows", light + ";shadow=no", other) == lit


def test_a_bad_shadow_value_is_one_sentence(capsys, tmp_path, scene) -> None:
    code = main(["render", str(scene), "--light=dir:0,1,0;shadow=maybe",
                 "-o", str(tmp_path / "x.png")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert "a light's shadow is yes or no, got 'maybe'" in err
