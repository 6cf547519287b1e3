"""The exports' default anti-aliasing (``view.msaa`` None): the outline's and lines' own
coverage and band edges blended over a pixel, no multisampling; nearer a 16-sample picture
than MSAA 4 is, and MSAA 4 itself where the lines' coverage cannot be drawn (a transparent
background). ``--msaa 4`` still draws MSAA 4."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import OffscreenTarget, render_image
from celviewer.options import Settings

from imagecompare import compare_to_baseline

pytestmark = pytest.mark.gl

SIZE = (160, 120)
SUPERSAMPLE = 4


def with_msaa(settings: Settings, msaa: int | None) -> Settings:
    return replace(settings, view=replace(settings.view, msaa=msaa))


def picture(renderer, settings: Settings, size=SIZE) -> np.ndarray:
    return render_image(settings, None, size, renderer=renderer).astype(np.float64)


def sixteen_samples(ctx, renderer, settings: Settings) -> np.ndarray:
    """Drawn at 4x4 the size without anti-aliasing (lines as wide for that height), averaged."""
    width, height = SIZE
    fine = (width * SUPERSAMPLE, height * SUPERSAMPLE)
    target = OffscreenTarget(ctx, fine)
    try:
        renderer.render(target.framebuffer, with_msaa(settings, 0), fine)
        image = target.read().astype(np.float64)
    finally:
        target.release()
    return image.reshape(height, SUPERSAMPLE, width, SUPERSAMPLE, -1).mean(axis=(1, 3))


def scene(data_dir, renderer, name: str) -> Settings:
    settings = Settings()
    settings.lines.reference_height = float(SIZE[1])  # the same widths at 4x the size
    if name == "bunny":
        renderer.set_mesh(load_mesh(data_dir / "golden" / "bunny.ply"))
        settings.camera.azimuth = 20.0
    elif name == "suzanne":
        renderer.set_mesh(load_mesh(data_dir / "meshes" / "suzanne.obj"))
        settings.outline.width = 6.0
    else:
        renderer.set_mesh(load_mesh(data_dir / "meshes" / "spot.obj",
                                    texture=data_dir / "meshes" / "spot_texture.png"))
        settings.shading.mode = "textured"
        settings.camera.azimuth = 35.0
    return settings


def test_the_default_is_no_multisampling() -> None:
    assert Settings().view.msaa is None


@pytest.mark.parametrize("name", ["bunny", "suzanne", "spot"])
def test_the_default_is_nearer_a_16_sample_picture_than_msaa_4(ctx, renderer, data_dir,
                                                               name) -> None:
    settings = scene(data_dir, renderer, name)
    reference = sixteen_samples(ctx, renderer, settings)[..., :3]
    default = picture(renderer, settings)[..., :3]
    msaa = picture(renderer, with_msaa(settings, 4))[..., :3]
    none = picture(renderer, with_msaa(settings, 0))[..., :3]
    distance = {label: float(np.abs(image - reference).mean())
                for label, image in (("default", default), ("msaa 4", msaa), ("none", none))}
    assert distance["default"] <= distance["msaa 4"] < distance["none"], distance


def test_band_edges_blend_over_a_pixel(renderer, data_dir) -> None:
    """Without an outline the default differs from no anti-aliasing only at band edges, where
    the pixels take tones between the two bands'."""
    settings = scene(data_dir, renderer, "suzanne")
    settings.outline.enabled = False
    settings.lines.boundary = False
    default = picture(renderer, settings)
    hard = picture(renderer, with_msaa(settings, 0))
    changed = np.abs(default - hard).max(axis=-1) > 0
    assert 50 < changed.sum() < 0.1 * changed.size
    tones = {tuple(c) for c in hard[..., :3].reshape(-1, 3).astype(int)}
    blended = {tuple(c) for c in default[changed][:, :3].astype(int)} - tones
    assert blended, "no pixel took a tone between two bands"


def test_a_transparent_default_multisamples(renderer, data_dir) -> None:
    settings = scene(data_dir, renderer, "bunny")
    settings.view.transparent = True
    assert np.array_equal(picture(renderer, settings),
                          picture(renderer, with_msaa(settings, 4)))


def test_msaa_4_when_asked_is_msaa_4(renderer, data_dir) -> None:
    settings = scene(data_dir, renderer, "bunny")
    asked = picture(renderer, with_msaa(settings, 4))
    assert not np.array_equal(asked, picture(renderer, settings))
    assert not np.array_equal(asked, picture(renderer, with_msaa(settings, 0)))


@pytest.mark.parametrize("name", ["bunny", "spot"])
def test_golden_export_default(renderer, data_dir, name) -> None:
    settings = scene(data_dir, renderer, name)
    compare_to_baseline(f"export-default-{name}", render_image(settings, None, SIZE,
                                                                renderer=renderer))
