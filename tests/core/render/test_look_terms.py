"""The look terms on the closed-form sphere (see test_render_spec): shade colour, highlight,
rim, light colour and intensity, in both lighting paths; and the look presets."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from test_render_spec import SIZE, _write_sphere_obj, draw, sphere_settings, surface_under_pixels

from celviewer.core.io import load_mesh
from celviewer.core.render.look_terms import LookTerms
from celviewer.core.shading.lights import pack_lights, vertex_shade, vertex_shade_rgb
from celviewer.core.shading.ramp import PRESETS
from celviewer.look import LOOK_PRESETS, apply_look
from celviewer.options import Light
from celviewer.session import load_session

from paths import REPO

GREEN = (0.0, 1.0, 0.0, 1.0)
RED = (1.0, 0.0, 0.0, 1.0)
PATHS = ("pixel", "vertex")


@pytest.fixture(scope="module")
def sphere(tmp_path_factory):
    path = tmp_path_factory.mktemp("look-sphere") / "sphere.obj"
    _write_sphere_obj(path, with_uvs=False)
    return load_mesh(path)


def _is(image: np.ndarray, colour) -> np.ndarray:
    target = np.round(np.asarray(colour[:3]) * 255).astype(int)
    return np.all(np.abs(image[..., :3].astype(int) - target) <= 1, axis=-1)


@pytest.mark.parametrize("lighting", PATHS)
def test_shade_colour_takes_the_dark_side_only(renderer, sphere, lighting):
    settings = sphere_settings()
    settings.shading.lighting = lighting
    settings.lights = [Light(vector=(1.0, 0.0, 0.0))]
    settings.ramp.texels = [(0.0, 0.0, 0.0), (0.5, 0.5, 0.5), (1.0, 1.0, 1.0), (1.0, 1.0, 1.0)]
    settings.shading.shade_color = RED
    image = draw(renderer, sphere, settings)
    points, inside = surface_under_pixels(settings)
    n_dot_l = points[..., 0]
    dark, lit = inside & (n_dot_l < -0.02), inside & (n_dot_l > 0.52)
    assert dark.sum() > 5000 and lit.sum() > 2000
    assert _is(image, RED)[dark].all()
    assert _is(image, (1.0, 1.0, 1.0))[lit].all()
    assert not _is(image, RED)[lit].any()


def test_a_black_shade_colour_draws_ramp_times_colour(renderer, sphere):
    """mix(black, lit, v) is lit x v: the article's picture, pixel for pixel."""
    plain = sphere_settings()
    plain.shading.base_color = (0.9, 0.6, 0.3, 1.0)
    black = sphere_settings()
    black.shading.base_color = plain.shading.base_color
    black.shading.shade_color = (0.0, 0.0, 0.0, 1.0)
    assert np.array_equal(draw(renderer, sphere, plain), draw(renderer, sphere, black))


@pytest.mark.parametrize("lighting", PATHS)
def test_highlight_is_a_patch_centred_under_a_light_facing_the_camera(renderer, sphere,
                                                                     lighting):
    settings = sphere_settings()
    settings.shading.lighting = lighting
    settings.highlight.size = 0.05
    settings.highlight.color = GREEN
    image = draw(renderer, sphere, settings)
    points, inside = surface_under_pixels(settings)
    n_dot_h = points[..., 2]  # L = V = +Z, so H = +Z
    green = _is(image, GREEN)
    assert green[inside & (n_dot_h > 0.96)].all()
    assert not green[inside & (n_dot_h < 0.94)].any()
    ys, xs = np.nonzero(green)
    assert abs(xs.mean() - (SIZE[0] - 1) / 2) < 1.0 and abs(ys.mean() - (SIZE[1] - 1) / 2) < 1.0
    settings.highlight.size = 0.0
    assert not _is(draw(renderer, sphere, settings), GREEN).any()


@pytest.mark.parametrize("lighting", PATHS)
def test_rim_is_a_ring_with_nothing_in_the_middle(renderer, sphere, lighting):
    settings = sphere_settings()
    settings.shading.lighting = lighting
    settings.rim.width = 0.3
    settings.rim.color = GREEN
    image = draw(renderer, sphere, settings)
    points, inside = surface_under_pixels(settings)
    n_dot_v = points[..., 2]
    green = _is(image, GREEN)
    assert green[inside & (n_dot_v < 0.28)].all()
    assert not green[inside & (n_dot_v > 0.32)].any()
    # Light mix 1: only where a light reaches (the light from +X leaves x < 0 dark).
    settings.lights = [Light(vector=(1.0, 0.0, 0.0))]
    settings.rim.light_mix = 1.0
    green = _is(draw(renderer, sphere, settings), GREEN)
    ring = inside & (n_dot_v < 0.28)
    assert green[ring & (points[..., 0] > 0.05)].all()
    assert not green[ring & (points[..., 0] < -0.05)].any()


@pytest.mark.parametrize("lighting", PATHS)
def test_a_red_light_tints_the_lit_side(renderer, sphere, lighting):
    settings = sphere_settings()
    settings.shading.lighting = lighting
    settings.lights = [Light(vector=(0.0, 0.0, 1.0), color=(1.0, 0.0, 0.0))]
    image = draw(renderer, sphere, settings).astype(int)
    points, inside = surface_under_pixels(settings)
    centre = inside & (points[..., 2] > 0.8)
    assert (image[..., 0][centre] == 255).all()
    # Green and blue see no light: the ramp's darkest texel.
    assert (image[..., 1][centre] == 64).all() and (image[..., 2][centre] == 64).all()


@pytest.mark.parametrize("lighting", PATHS)
def test_intensity_half_halves_the_centres_tone(renderer, sphere, lighting):
    settings = sphere_settings()
    settings.shading.lighting = lighting
    settings.ramp.texels = PRESETS["article"].to_settings()
    full = draw(renderer, sphere, settings)
    settings.lights = [Light(vector=(0.0, 0.0, 1.0), intensity=0.5)]
    half = draw(renderer, sphere, settings)
    centre = (SIZE[1] // 2, SIZE[0] // 2)
    assert full[centre][0] == 255
    assert half[centre][0] == 128


def test_white_lights_of_intensity_one_compile_no_light_colours() -> None:
    assert not pack_lights([Light(), Light(kind="point")]).tinted
    assert pack_lights([Light(intensity=0.5)]).tinted
    assert pack_lights([Light(color=(1.0, 0.9, 1.0))]).tinted


def test_per_channel_shade_of_white_lights_is_the_article_shade() -> None:
    rng = np.random.default_rng(3)
    normals = rng.normal(size=(500, 3)).astype(np.float32)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    positions = normals * 0.9
    lights = [Light(vector=(1.0, 0.2, 0.3)), Light(kind="point", vector=(0.5, 0.5, 1.2),
                                                   radius=1.5)]
    for combine in ("max", "sum"):
        packed = pack_lights(lights)
        rgb = vertex_shade_rgb(positions, normals, packed, combine)
        grey = vertex_shade(positions, normals, packed, combine)
        np.testing.assert_allclose(rgb, np.repeat(grey[:, None], 3, axis=1), atol=1e-6)


def test_every_preset_renders_and_no_two_look_the_same(renderer, sphere):
    images = {}
    for name, look in LOOK_PRESETS.items():
        settings = apply_look(sphere_settings(), look, name)
        settings.lights = [Light(vector=(0.4, 0.5, 0.8))]
        images[name] = draw(renderer, sphere, settings)
    for (a, first), (b, second) in itertools.combinations(images.items(), 2):
        assert not np.array_equal(first, second), (a, b)


def test_the_article_look_is_the_default_settings() -> None:
    from celviewer.options import Settings, to_dict

    assert to_dict(apply_look(Settings(), LOOK_PRESETS["article"])) == to_dict(Settings())


def test_sessions_of_version_1_draw_with_no_look_terms() -> None:
    """The release's own sessions (version 1): every new term off, so the same program and
    uniforms as before; the default scene's picture is the README's, pixel for pixel."""
    sessions = [REPO / "assets" / "default-scene.json"]
    for path in sessions:
        assert json.loads(path.read_text())["version"] == 1
        settings = load_session(path)
        assert LookTerms.of(settings, pack_lights(settings.lights)) == LookTerms()


def test_a_version_1_session_file_loads_with_the_new_fields_at_their_defaults(tmp_path: Path):
    data = json.loads((REPO / "assets" / "default-scene.json").read_text())
    data["lights"] = [{"kind": "directional", "vector": [0, 0, 1], "radius": 2.0,
                       "enabled": True}]
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data))
    settings = load_session(path)
    assert settings.shading.shade_color is None
    assert settings.lights[0].color == (1.0, 1.0, 1.0) and settings.lights[0].intensity == 1.0
    assert settings.highlight.size == 0.0 and settings.rim.width == 0.0
