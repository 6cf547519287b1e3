"""Stop ramps and GIMP gradients in real pixels, on the closed-form sphere of
``test_render_spec``: each tone sits where N.L puts it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from materialfixtures import TWO_TONE_GGR
from test_render_spec import draw, sphere_settings, surface_under_pixels
from test_render_spec import sphere as sphere

from celviewer.core.io import load_mesh
from celviewer.core.render.camera import camera_matrices, project
from celviewer.core.render.offscreen import render_image
from celviewer.core.shading.ggr import load_ramp_spec
from celviewer.core.shading.ramp import ramp_index
from celviewer.core.shading.stops import apply_loaded, set_stops
from celviewer.options import CameraSettings, Light, Settings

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


# --- stops at full precision ---------------------------------------------------------------------

#: The shades of the facets of ``facets``: N.L from 0.45 to 0.56 in steps of 1/1000.
FACET_SHADES = np.round(np.arange(0.45, 0.5605, 0.001), 4)
DARK, BRIGHT = 0.2, 1.0


@pytest.fixture(scope="module")
def facets(tmp_path_factory):
    """Separate flat squares facing the camera, in a grid, each with its own file normal
    ``(sqrt(1 - d^2), 0, d)``: lit from +Z, every pixel of square ``k`` has N.L exactly
    ``FACET_SHADES[k]``. Returns the mesh and each square's centre."""
    columns = 11
    lines, faces, centres = [], [], []
    for k, shade in enumerate(FACET_SHADES):
        x, y = (k % columns) * 2.0, -(k // columns) * 2.0
        centres.append((x + 0.6, y + 0.6, 0.0))
        lines += [f"v {x + dx} {y + dy} 0" for dx, dy in ((0, 0), (1.2, 0), (1.2, 1.2), (0, 1.2))]
        lines.append(f"vn {math.sqrt(1 - shade * shade):.9f} 0 {shade:.9f}")
        a = 4 * k + 1
        faces += [f"f {a}//{k + 1} {a + 1}//{k + 1} {a + 2}//{k + 1}",
                  f"f {a}//{k + 1} {a + 2}//{k + 1} {a + 3}//{k + 1}"]
    path = tmp_path_factory.mktemp("facets") / "facets.obj"
    path.write_text("\n".join(lines + faces) + "\n")
    mesh = load_mesh(path)
    source = mesh.source
    normalised = (np.array(centres) - source.center) * source.scale
    return mesh, normalised


def _facet_tones(renderer, facets, settings: Settings) -> np.ndarray:
    """The grey of each facet's centre pixel, 0..1."""
    mesh, centres = facets
    size = (330, 330)
    image = draw(renderer, mesh, settings, size=size)
    matrices = camera_matrices(settings.camera, 1.0)
    pixels = project(centres, matrices.view_projection, size).astype(int)
    return image[pixels[:, 1], pixels[:, 0], 0] / 255.0


def _facet_settings(lighting: str = "pixel") -> Settings:
    settings = sphere_settings()
    settings.camera = CameraSettings(projection="orthographic", distance=2.5, fov=38.0)
    settings.shading.lighting = lighting
    set_stops(settings.ramp, [(0.0, (DARK,) * 3), (0.53, (BRIGHT,) * 3)], "constant", count=16)
    return settings


@pytest.mark.parametrize("lighting", ["pixel", "vertex"])
def test_a_stop_at_0_53_puts_its_edge_within_1_256_of_0_53(renderer, facets, lighting):
    """16 texels put band edges in 1/16 steps: a stop at 0.53 drew its edge at N.L = 0.5
    (the first texel centre past it), 0.03 away. Drawn from its stops, the edge is where
    the stop is."""
    tones = _facet_tones(renderer, facets, _facet_settings(lighting))
    assert set(np.round(tones, 2)) <= {DARK, BRIGHT}
    dark, bright = FACET_SHADES[tones < 0.5], FACET_SHADES[tones > 0.5]
    assert dark.max() < bright.min()  # one edge
    assert abs(dark.max() - 0.53) <= 1 / 256 and abs(bright.min() - 0.53) <= 1 / 256, \
        (dark.max(), bright.min())


def test_quantize_puts_the_edge_back_on_the_texel_grid(renderer, facets):
    settings = _facet_settings()
    settings.ramp.quantize = True
    tones = _facet_tones(renderer, facets, settings)
    assert (tones[FACET_SHADES >= 0.5] > 0.5).all()  # texel 8 of 16 starts at 0.5
    assert (tones[FACET_SHADES < 0.5] < 0.5).all()


def test_texels_edited_by_hand_are_drawn_as_they_are(renderer, facets):
    """Texels that are not the stops' bake (a texel list the stops do not describe) win."""
    settings = _facet_settings()
    settings.ramp.texels = [(DARK,) * 3] * 9 + [(BRIGHT,) * 3] * 7  # the edge at 9/16
    tones = _facet_tones(renderer, facets, settings)
    assert (tones < 0.5).all()  # every facet is below 9/16 = 0.5625
