"""Older files load and render exactly as the releases that wrote them did: version-1 and
version-2 sessions and version-1 looks, committed as those releases wrote them, with the
settings and the pictures those releases made of them (tests/data/legacy/make_fixtures.py).
"""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest
from PIL import Image

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.options import LINE_TYPES, Light, Settings, material_settings, to_dict

from paths import DATA

LEGACY = DATA / "legacy"
sys.path.insert(0, str(LEGACY))
import make_fixtures  # noqa: E402

CASES = list(make_fixtures.CASES)

#: Options the releases did not have, where the value their files read as is not the
#: option's default (every other newer option reads as its default, which draws the same):
#: shade modes came later (a shade colour replaced the lit colour), and so did ramps drawn
#: from their stops at full precision (an older file's ramps keep the texel grid).
NEWER_OPTIONS: dict[tuple[str, str], object] = {("shading", "shade_mode"): "replace",
                                                ("ramp", "quantize"): True}


def _expected(name: str) -> dict:
    return json.loads((LEGACY / "expected" / f"{name}.settings.json").read_text())


def _with_new_defaults(release: dict, today: dict) -> dict:
    """The release's settings with today's defaults for the options it did not have yet
    (a file from before an option existed loads with that option's default)."""
    filled = dict(release)
    for key, default in today.items():
        if key not in filled:
            filled[key] = default
        elif isinstance(default, dict) and isinstance(filled[key], dict):
            filled[key] = _with_new_defaults(filled[key], default)
    return filled


@pytest.mark.parametrize("name", CASES)
def test_loads_to_the_settings_the_release_loaded(name: str) -> None:
    loaded = make_fixtures.relative_paths(to_dict(make_fixtures.load_case(name)))
    release = _expected(name)
    expected = _with_new_defaults(release, to_dict(Settings()))
    for (section, key), value in NEWER_OPTIONS.items():
        if key not in release.get(section, {}):
            expected[section][key] = value  # the value that draws what the release drew
    light = to_dict(Light())
    expected["lights"] = [_with_new_defaults(each, light) for each in expected["lights"]]
    loaded.pop("materials")
    expected.pop("materials")
    assert loaded == expected


@pytest.mark.parametrize("name", [name for name in CASES if "v2-" in name])
def test_overrides_become_material_looks_that_mean_the_same(name: str) -> None:
    """What each of the release's overrides drew with, as it read them (None or [] kept the
    scene's; an outline width of 0 or "casts lines: no" drew no outline; "casts lines: no"
    drew no line along the material either), is what the material's look resolves to."""
    expected = _expected(name)
    loaded = make_fixtures.load_case(name)
    assert expected["materials"] and len(loaded.materials) == len(expected["materials"])
    for override in expected["materials"]:
        look = material_settings(loaded, override["name"])
        scene = expected
        assert to_dict(look.ramp.texels) == (override["ramp_texels"] or scene["ramp"]["texels"])
        shade = override["shade_color"]
        assert to_dict(look.shading.shade_color) == (scene["shading"]["shade_color"]
                                                     if shade is None else shade)
        assert to_dict(look.outline.color) == (override["outline_color"]
                                               or scene["outline"]["color"])
        width = override["outline_width"]
        assert look.outline.enabled == (override["casts_lines"] and width != 0)
        if look.outline.enabled and width is not None:
            assert look.outline.width == width
        draws_lines = any(getattr(look.lines, kind) for kind in LINE_TYPES)
        assert draws_lines == (override["casts_lines"] and any(
            scene["lines"][kind] for kind in LINE_TYPES))


@pytest.mark.parametrize("name", CASES)
def test_renders_the_pictures_the_release_rendered(renderer, name: str) -> None:
    renderer.set_mesh(load_mesh(LEGACY / "sphere.obj"))
    picture = render_image(make_fixtures.load_case(name), None, make_fixtures.SIZE,
                           renderer=renderer)
    expected = np.asarray(Image.open(LEGACY / "expected" / f"{name}.png").convert("RGBA"))
    assert np.array_equal(picture, expected), \
        f"{np.count_nonzero((picture != expected).any(axis=2))} pixels differ"
