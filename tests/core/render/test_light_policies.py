"""The light policies toon artists choose between (``--combine merged`` and ``key``, issue 24)
on two lights crossing on a sphere: neither adds band edges that one light would not draw.

- merged: the two lights draw exactly one light in their brightness-weighted direction with
  their weighted brightness; coloured, its band edges are that one light's;
- key: the band edges are those of the brightest light at each point (what white lights of
  the same brightness draw under max); the colours only tint between them. Under max the
  coloured lights' channels band apart, and those extra edges are what key removes.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from shadowscenes import load_scene, sphere_part, write_scene

from celviewer.core.render.offscreen import render_image
from celviewer.options import CameraSettings, Light, Settings

SIZE = (160, 160)
BACKGROUND = (0.0, 0.0, 1.0, 1.0)
#: Four tones, each a grey its band can be told by.
RAMP4 = [(0.25, 0.25, 0.25), (0.5, 0.5, 0.5), (0.75, 0.75, 0.75), (1.0, 1.0, 1.0)]
LEFT, RIGHT = (-1.0, 0.3, 0.9), (1.0, 0.3, 0.9)


@pytest.fixture(scope="module")
def ball(tmp_path_factory):
    folder = tmp_path_factory.mktemp("policies")
    return load_scene(write_scene(folder / "ball.obj", [("ball", sphere_part(5))])).mesh


def settings_of(lights: list[Light], combine: str, lighting: str = "pixel") -> Settings:
    settings = Settings()
    settings.camera = CameraSettings(projection="orthographic", distance=3.6, fov=38.0)
    settings.view.msaa = 0
    settings.view.background = BACKGROUND
    settings.outline.enabled = False
    settings.lines.boundary = False
    settings.shading.base_color = (1.0, 1.0, 1.0, 1.0)
    settings.shading.combine = combine
    settings.shading.lighting = lighting
    settings.ramp.texels = list(RAMP4)
    settings.ramp.stops = []
    settings.lights = lights
    return settings


def draw(renderer, mesh, settings: Settings) -> np.ndarray:
    renderer.set_mesh(mesh)
    return render_image(settings, None, SIZE, renderer=renderer)[..., :3].astype(int)


def edges(image: np.ndarray) -> np.ndarray:
    """Pixels whose colour steps (by more than 6/255 in a channel) to the next one right or
    below: band edges; a tint's gradual change is not one."""
    step = np.zeros(image.shape[:2], dtype=bool)
    step[:, :-1] |= (np.abs(np.diff(image, axis=1)) > 6).any(axis=-1)
    step[:-1, :] |= (np.abs(np.diff(image, axis=0)) > 6).any(axis=-1)
    return step


def extra_edges(image: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Band edges of ``image`` inside the sphere that ``reference`` has not within a pixel."""
    inside = ndimage.binary_erosion((image != (0, 0, 255)).any(axis=-1), iterations=3)
    return edges(image) & ~ndimage.binary_dilation(edges(reference), iterations=1) & inside


@pytest.mark.parametrize("lighting", ["pixel", "vertex"])
def test_merged_lights_draw_one_light(renderer, ball, lighting) -> None:
    lights = [Light(vector=LEFT), Light(vector=RIGHT, intensity=0.6)]
    weighted = np.asarray(LEFT) / np.linalg.norm(LEFT) + 0.6 * np.asarray(RIGHT) \
        / np.linalg.norm(RIGHT)
    one = Light(vector=tuple(weighted / np.linalg.norm(weighted)), intensity=1.36 / 1.6)
    merged = draw(renderer, ball, settings_of(lights, "merged", lighting))
    single = draw(renderer, ball, settings_of([one], "max", lighting))
    differ = (merged != single).any(axis=-1)
    assert differ.sum() <= 3, f"{differ.sum()} pixels differ from the one light's"
    # the brightest of the two draws edges one light does not: a dip between their lobes
    assert extra_edges(draw(renderer, ball, settings_of(lights, "max", lighting)),
                       single).sum() > 50


@pytest.mark.parametrize("lighting", ["pixel", "vertex"])
def test_coloured_merged_lights_band_as_one_light(renderer, ball, lighting) -> None:
    red, blue = (1.0, 0.45, 0.3), (0.3, 0.45, 1.0)
    lights = [Light(vector=LEFT, color=red), Light(vector=RIGHT, color=blue)]
    weighted = np.asarray(LEFT) / np.linalg.norm(LEFT) + np.asarray(RIGHT) \
        / np.linalg.norm(RIGHT)
    white = Light(vector=tuple(weighted / np.linalg.norm(weighted)), intensity=0.65)
    merged = draw(renderer, ball, settings_of(lights, "merged", lighting))
    reference = draw(renderer, ball, settings_of([white], "max", lighting))
    extra = extra_edges(merged, reference)
    assert extra.sum() == 0, f"{extra.sum()} band edge pixels one light does not draw"
    # tinted by the lights' mean colour, (0.65, 0.45, 0.65) at brightness 0.65
    middle = merged[SIZE[1] // 2, SIZE[0] // 2]
    assert middle[0] == middle[2] > middle[1] + 30


@pytest.mark.parametrize("lighting", ["pixel", "vertex"])
def test_the_key_light_decides_the_band_and_the_others_tint(renderer, ball, lighting) -> None:
    red, blue = (1.0, 0.2, 0.2), (0.2, 0.3, 1.0)
    coloured = [Light(vector=LEFT, color=red), Light(vector=RIGHT, color=blue, intensity=0.8)]
    white = [Light(vector=LEFT), Light(vector=RIGHT, intensity=0.8)]
    reference = draw(renderer, ball, settings_of(white, "max", lighting))
    key = draw(renderer, ball, settings_of(coloured, "key", lighting))
    extra = extra_edges(key, reference)
    assert extra.sum() == 0, f"{extra.sum()} band edge pixels the key light does not draw"
    # max bands each channel by its own light: the edges key leaves out
    assert extra_edges(draw(renderer, ball, settings_of(coloured, "max", lighting)),
                       reference).sum() > 100
    # the key light's side is its colour; the tint mixes where both reach
    row = key[SIZE[1] // 2]
    assert row[30, 0] > 1.5 * row[30, 2] and row[130, 2] > 1.5 * row[130, 0]
