"""Stop ramps and GIMP gradients in real pixels, on the closed-form sphere of
``test_render_spec``: each tone sits where N.L puts it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from materialfixtures import TWO_TONE_GGR
from test_render_spec import draw, sphere_settings, surface_under_pixels
from test_render_spec import sphere as sphere

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.core.shading.ggr import load_ramp_spec
from celviewer.core.shading.ramp import ramp_index
from celviewer.core.shading.stops import apply_loaded, set_stops
from celviewer.options import Light, Settings

from imagecompare import compare_to_baseline

STOPS = [(0.0, (48 / 255,) * 3), (0.5, (144 / 255,) * 3), (0.75, (1.0, 1.0, 1.0))]


def _tones(image: np.ndarray, inside: np.ndarray) -> set[int]:
    return {int(v) for v in np.unique(image[..., 0][inside])}


def test_three_stops_give_exactly_three_tones_at_the_right_n_dot_l(renderer, sphere):
    settings = sphere_settings()
    set_stops(settings.ramp, list(STOPS), "constant", count=16)
    image = draw(renderer, sphere, settings)
    points, inside = surface_under_pixels(settings)
    assert _tones(image, inside) == {48, 144, 255}
    n_dot_l = points[..., 2]  # the light is at +Z: N.L is the normal's z
    expected = np.array([48, 144, 255])[np.digitize(n_dot_l, [0.5, 0.75])]
    # away from the band edges (the sphere is a mesh), every pixel has its band's tone
    edge = np.abs(n_dot_l[..., None] - np.array([0.5, 0.75])).min(axis=-1) < 0.02
    check = inside & ~edge
    assert np.array_equal(image[..., 0][check], expected[check])


def test_a_ggr_of_two_flat_segments_gives_two_tones(renderer, sphere, tmp_path: Path):
    path = tmp_path / "two.ggr"
    path.write_bytes(TWO_TONE_GGR)
    settings = sphere_settings()
    apply_loaded(settings.ramp, load_ramp_spec(str(path), 16), str(path))
    image = draw(renderer, sphere, settings)
    _points, inside = surface_under_pixels(settings)
    assert _tones(image, inside) == {round(0.3 * 255), round(0.9 * 255)}


def test_the_bands_stay_put_when_the_texel_count_changes(renderer, sphere):
    settings = sphere_settings()
    set_stops(settings.ramp, list(STOPS), "constant", count=16)
    at_16 = draw(renderer, sphere, settings)
    set_stops(settings.ramp, settings.ramp.stops, count=4)
    at_4 = draw(renderer, sphere, settings)
    assert np.array_equal(at_16, at_4)  # 0.5 and 0.75 are edges at 4 texels as at 16
    assert ramp_index(0.5, 4) == 2


def test_golden_stop_ramp_with_ease(renderer, data_dir):
    """A coloured three-stop ease ramp over 16 texels on Suzanne."""
    settings = Settings()
    settings.view.msaa = 0
    settings.lights = [Light()]
    set_stops(settings.ramp, [(0.0, (0.16, 0.2, 0.42)), (0.45, (0.78, 0.44, 0.31)),
                              (0.85, (1.0, 0.9, 0.72))], "ease", count=16)
    renderer.set_mesh(load_mesh(data_dir / "meshes/suzanne.obj"))
    image = render_image(settings, None, (160, 120), renderer=renderer)
    compare_to_baseline("ramp-stops-ease", image)
