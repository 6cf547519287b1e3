"""The MToon terms of celviewer's own look, checked on a unit sphere seen through an
orthographic camera, where N.L, N.V and the uvs under every pixel are known in closed form:
the half-Lambert domain, the shade modes (multiply keeps the texture's detail on the dark
side, replace paints it flat), the second shade colour, the shading shift texture, the
fresnel rim (added in linear light), emission and the ambient term."""

from __future__ import annotations

import numpy as np
import pytest
from test_render_spec import SIZE, draw, sphere_settings, surface_under_pixels

from celviewer.core.io import load_mesh
from celviewer.core.shading.colour import linear_to_srgb, srgb_to_linear

TWO_TONES = [(0.0, 0.0, 0.0)] * 8 + [(1.0, 1.0, 1.0)] * 8
ARTICLE = [(0.2, 0.2, 0.2)] * 4 + [(0.5, 0.5, 0.5)] * 6 + [(1.0, 1.0, 1.0)] * 6


def _sphere_obj(path, uv_of) -> None:
    import trimesh

    ball = trimesh.creation.icosphere(subdivisions=5)
    lines = [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in ball.vertices]
    lines += [f"vt {u:.6f} {v:.6f}" for u, v in (uv_of(p) for p in ball.vertices)]
    lines += [f"f {a}/{a} {b}/{b} {c}/{c}" for a, b, c in ball.faces + 1]
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def ball(tmp_path_factory):
    """The unit sphere (its uvs play no part)."""
    path = tmp_path_factory.mktemp("ball") / "ball.obj"
    _sphere_obj(path, lambda p: (0.5, 0.5))
    return load_mesh(path)


@pytest.fixture(scope="module")
def stripes(tmp_path_factory):
    """A sphere whose uvs are its (x, y) mapped to 0..1, textured with vertical stripes of
    two colours eight texels wide, and the folder it lives in."""
    from PIL import Image

    folder = tmp_path_factory.mktemp("stripes")
    _sphere_obj(folder / "sphere.obj", lambda p: (0.5 + p[0] * 0.5, 0.5 + p[1] * 0.5))
    image = np.zeros((64, 64, 3), np.uint8)
    image[:, :] = (200, 180, 40)
    for start in range(0, 64, 16):
        image[:, start:start + 8] = (60, 160, 220)
    Image.fromarray(image).save(folder / "stripes.png")
    return load_mesh(folder / "sphere.obj", texture=folder / "stripes.png"), folder


def _lit_from(vector):
    settings = sphere_settings()
    settings.lights[0].vector = vector
    return settings


def test_half_lambert_lifts_the_unlit_half(renderer, ball):
    """Lit from +X: with the article's clamp the whole x < 0 half takes the first texel;
    half-Lambert indexes it by N.L * 0.5 + 0.5, so the unlit half has bands of its own,
    each where the formula puts it."""
    settings = _lit_from((1.0, 0.0, 0.0))
    settings.ramp.texels = list(ARTICLE)
    clamp = draw(renderer, ball, settings)[..., 0].astype(int)
    settings.shading.ramp_domain = "half-lambert"
    half = draw(renderer, ball, settings)[..., 0].astype(int)
    points, inside = surface_under_pixels(settings)
    n_dot_l = points[..., 0]
    unlit = inside & (n_dot_l < -0.05)
    assert set(np.unique(clamp[unlit])) == {51}  # 0.2: the darkest tone everywhere
    tones = np.array([round(t[0] * 255) for t in ARTICLE])
    expected = tones[np.clip(np.floor((n_dot_l * 0.5 + 0.5) * 16).astype(int), 0, 15)]
    away = inside & (np.abs(((n_dot_l * 0.5 + 0.5) * 16) - np.round((n_dot_l * 0.5 + 0.5)
                                                                    * 16)) > 0.1)
    assert np.array_equal(half[away], expected[away])
    assert (half[unlit] > clamp[unlit]).mean() > 0.4  # N.L in -0.75..0 reaches tone 0.5


def test_multiply_keeps_the_textures_detail_on_the_dark_side(renderer, stripes):
    """A two-tone ramp and a shade colour: on the dark side replace paints the shade colour
    flat (no stripes left), multiply draws shade colour x texture (the stripes stay)."""
    mesh, _folder = stripes
    settings = _lit_from((1.0, 0.0, 0.0))
    settings.shading.mode = "textured"
    settings.ramp.texels = list(TWO_TONES)
    shade = (0.5, 0.4, 0.8, 1.0)
    settings.shading.shade_color = shade
    points, inside = surface_under_pixels(settings)
    dark = inside & (points[..., 0] < -0.1)
    settings.shading.shade_mode = "replace"
    flat = draw(renderer, mesh, settings)[..., :3].astype(int)
    assert np.ptp(flat[dark], axis=0).max() <= 1
    assert np.abs(flat[dark][0] - np.round(np.array(shade[:3]) * 255)).max() <= 1
    settings.shading.shade_mode = "multiply"
    kept = draw(renderer, mesh, settings)[..., :3].astype(int)
    colours = {tuple(c) for c in kept[dark] // 4}
    assert len(colours) >= 2  # both stripes' colours, darkened
    for texel in ((60, 160, 220), (200, 180, 40)):
        expected = np.round(np.array(texel) * np.array(shade[:3]))
        assert (np.abs(kept[dark] - expected).max(axis=1) <= 2).mean() > 0.2


def test_a_shade_texture_replaces_the_lit_colour_as_what_the_shade_multiplies(renderer,
                                                                               stripes):
    """--shade-texture: the dark side is shade colour x the shade texture, whatever the
    mode (MToon's shadeMultiplyTexture)."""
    from PIL import Image

    mesh, folder = stripes
    Image.new("RGB", (4, 4), (255, 128, 0)).save(folder / "orange.png")
    settings = _lit_from((1.0, 0.0, 0.0))
    settings.shading.mode = "textured"
    settings.ramp.texels = list(TWO_TONES)
    settings.shading.shade_color = (0.5, 0.5, 1.0, 1.0)
    settings.shading.shade_texture = str(folder / "orange.png")
    image = draw(renderer, mesh, settings)[..., :3].astype(int)
    points, inside = surface_under_pixels(settings)
    dark = inside & (points[..., 0] < -0.1)
    assert np.abs(image[dark] - np.array([128, 64, 0])).max() <= 2


def test_second_shade_colour_takes_the_ramp_below_its_position(renderer, ball):
    settings = _lit_from((1.0, 0.0, 0.0))
    settings.shading.ramp_domain = "half-lambert"
    settings.ramp.texels = [(0.0, 0.0, 0.0)] * 12 + [(1.0, 1.0, 1.0)] * 4
    settings.shading.shade_color = (0.0, 0.0, 1.0, 1.0)
    settings.shading.second_shade_color = (1.0, 0.0, 0.0, 1.0)
    settings.shading.second_shade_position = 0.25
    image = draw(renderer, ball, settings)[..., :3].astype(int)
    points, inside = surface_under_pixels(settings)
    along = points[..., 0] * 0.5 + 0.5
    assert (image[inside & (along < 0.23)] == (255, 0, 0)).all()
    assert (image[inside & (along > 0.27) & (along < 0.73)] == (0, 0, 255)).all()
    assert (image[inside & (along > 0.77)] == (255, 255, 255)).all()


def test_shading_shift_texture_moves_the_band_edge_by_its_red_times_the_scale(renderer,
                                                                              stripes):
    """A shift texture of red 128/255 at scale -0.8 adds -0.4 to N.L: the two-tone edge at
    N.L = 0 (half-Lambert 0.5) moves to N.L = 0.4."""
    from PIL import Image

    mesh, folder = stripes
    Image.new("RGB", (4, 4), (128, 0, 0)).save(folder / "shift.png")
    settings = _lit_from((1.0, 0.0, 0.0))
    settings.shading.ramp_domain = "half-lambert"
    settings.ramp.texels = list(TWO_TONES)
    settings.shading.shift_texture = str(folder / "shift.png")
    settings.shading.shift_scale = -0.8
    image = draw(renderer, mesh, settings)[..., 0].astype(int)
    points, inside = surface_under_pixels(settings)
    shift = -0.8 * 128 / 255
    n_dot_l = points[..., 0]
    assert (image[inside & (n_dot_l + shift > 0.02)] == 255).all()
    assert (image[inside & (n_dot_l + shift < -0.02)] == 0).all()
    assert (image[inside & (n_dot_l > 0.05) & (n_dot_l < 0.35)] == 0).all()


def test_fresnel_rim_is_added_in_linear_light_by_the_formula(renderer, ball):
    """rim = colour x saturate(1 - N.V + lift) ^ power, added to the lit colour in linear
    light: at N.V = 0.5 with power 2 and lift 0, a quarter of the rim colour."""
    settings = _lit_from((0.0, 0.0, 1.0))
    settings.ramp.texels = [(0.5, 0.5, 0.5)] * 16
    settings.rim.style = "fresnel"
    settings.rim.color = (1.0, 0.5, 0.0, 1.0)
    settings.rim.fresnel_power = 2.0
    image = draw(renderer, ball, settings)[..., :3].astype(float)
    points, inside = surface_under_pixels(settings)
    n_dot_v = points[..., 2]
    base = srgb_to_linear([0.5])[0]
    rim = srgb_to_linear([1.0, 0.5, 0.0])[None, :] * ((1 - n_dot_v[inside]) ** 2)[:, None]
    expected = linear_to_srgb(base + rim) * 255
    assert np.abs(image[inside] - expected).max() <= 3
    settings.rim.lift = 0.3
    lifted = draw(renderer, ball, settings)[..., :3].astype(float)
    centre = inside & (n_dot_v > 0.95)
    assert (lifted[centre][:, 0] > image[centre][:, 0] + 10).all()


def test_emission_and_ambient_add_light(renderer, ball):
    settings = _lit_from((1.0, 0.0, 0.0))
    settings.ramp.texels = list(TWO_TONES)
    points, inside = surface_under_pixels(settings)
    dark = inside & (points[..., 0] < -0.1)
    settings.shading.emissive_color = (0.5, 0.0, 0.0, 1.0)
    glowing = draw(renderer, ball, settings)[..., :3].astype(int)
    assert (np.abs(glowing[dark] - (128, 0, 0)) <= 1).all()
    settings.shading.emissive_color = None
    settings.shading.ambient = 0.25
    ambient = draw(renderer, ball, settings)[..., :3].astype(float)
    expected = linear_to_srgb(np.array([0.25])) * 255  # a quarter of the white lit colour
    assert np.abs(ambient[dark] - expected).max() <= 2


@pytest.mark.parametrize(("mode", "factor", "expected"), [
    # a share of the picture's height: 0.02 x 200 px
    ("screen", 0.02, 4.0),
    # metres of the model (the unit sphere is its own normalisation: scale 1): 0.05 units at
    # the orthographic camera's 100 px per 1.2392 units
    ("world", 0.05, 0.05 * 100 / (3.6 * np.tan(np.radians(19.0)))),
])
def test_mtoon_outline_width_is_its_factor_in_screen_or_world_terms(renderer, ball, mode,
                                                                    factor, expected):
    """MToon's outline: a hull pushed out by the width factor, a share of the picture's
    height or metres of the model, in its colour."""
    settings = _lit_from((0.0, 0.0, 1.0))
    settings.outline.enabled = True
    settings.outline.width_mode = mode
    settings.outline.width_factor = factor
    settings.outline.color = (1.0, 0.0, 0.0, 1.0)
    settings.ramp.texels = [(1.0, 1.0, 1.0)] * 16
    image = draw(renderer, ball, settings)[..., :3].astype(int)
    row = image[SIZE[1] // 2]
    red = (row[:, 0] > 200) & (row[:, 1] < 60)
    left = np.flatnonzero(red[: SIZE[0] // 2])
    assert abs(len(left) - expected) <= 1.0, (len(left), expected)
