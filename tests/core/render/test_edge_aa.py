"""The analytic anti-aliasing of the outline and lines (core/render/edge_aa.py): only pixels
beside the lines change, partly covered pixels take a share of the line colour, the picture
comes closer to MSAA 4 than no AA does, and a transparent picture keeps its lines as before."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from celviewer.bench.meshes import render_mesh, uv_sphere
from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.options import Settings

from imagecompare import compare_to_baseline

pytestmark = pytest.mark.gl

SIZE = (320, 240)
GOLDEN_SIZE = (160, 120)


def draw(renderer, settings: Settings, size=SIZE, **kwargs) -> np.ndarray:
    return render_image(settings, None, size, renderer=renderer, **kwargs).astype(int)


def no_msaa(settings: Settings, msaa: int = 0) -> Settings:
    return replace(settings, view=replace(settings.view, msaa=msaa))


def near(mask: np.ndarray, steps: int) -> np.ndarray:
    grown = mask.copy()
    for _ in range(steps):
        grown[1:] |= grown[:-1].copy()
        grown[:-1] |= grown[1:].copy()
        grown[:, 1:] |= grown[:, :-1].copy()
        grown[:, :-1] |= grown[:, 1:].copy()
    return grown


def bunny(data_dir, renderer) -> Settings:
    renderer.set_mesh(load_mesh(data_dir / "golden" / "bunny.ply"))
    settings = Settings()
    settings.camera.azimuth = 20.0
    return settings


def fandisk_with_creases(data_dir, renderer) -> Settings:
    renderer.set_mesh(load_mesh(data_dir / "meshes" / "fandisk.obj"))
    settings = Settings()
    settings.camera.azimuth, settings.camera.elevation = -50.0, 30.0
    settings.lines.crease = True
    settings.lines.crease_color = (0.8, 0.1, 0.1, 1.0)
    return settings


@pytest.mark.parametrize("scene", [bunny, fandisk_with_creases])
def test_only_pixels_beside_the_lines_change(renderer, data_dir, scene):
    settings = no_msaa(scene(data_dir, renderer))
    plain = draw(renderer, settings)
    smooth = draw(renderer, settings, analytic=True)
    changed = np.any(plain != smooth, axis=-1)
    line = np.all(plain[..., :3] == (0, 0, 0), axis=-1)
    if settings.lines.crease:
        line |= np.all(plain[..., :3] == (204, 26, 26), axis=-1)
    assert changed.sum() > 150, "nothing was anti-aliased"
    # A line covers -0.5 .. width beside its edge, its quad reaches half a pixel further.
    # Away from the lines, a contour hidden beyond its edge but not on its own fill leaves
    # a trace of its inner half pixel (edge_aa.py): measured 33 pixels of the bunny's 76,800
    # (at most 74/255 darker), 3 of the fandisk's.
    away = changed & ~near(line, 2)
    assert away.sum() < 0.001 * away.size, away.sum()
    assert np.abs(plain - smooth)[away].max(initial=0) <= 96
    assert np.all(smooth[..., 3] == 255), "the picture stays opaque"


def test_a_vertical_silhouette_edge_shares_its_pixels_by_coverage(renderer):
    """On a white sphere on white, flat shaded, the row through the centre crosses the left
    silhouette where it runs vertically: the line's 3 px are spread over its pixels by the
    share each covers (their darkness adds up to the width), with partly covered pixels at
    both of its sides, where no AA has only black and white."""
    renderer.set_mesh(render_mesh(uv_sphere(20000)))
    settings = Settings()
    settings.view.msaa = 0
    settings.shading.mode = "flat"
    settings.shading.base_color = (1.0, 1.0, 1.0, 1.0)
    settings.view.background = (1.0, 1.0, 1.0, 1.0)
    row = SIZE[1] // 2
    for analytic in (False, True):
        image = draw(renderer, settings, analytic=analytic)[row, : SIZE[0] // 2, 0]
        darkness = 1.0 - image / 255.0
        assert abs(darkness.sum() - 3.0) < 0.15
        partial = (image > 0) & (image < 255)
        if analytic:
            first, last = np.flatnonzero(darkness > 0)[[0, -1]]
            assert partial[first] and partial[last], image[first - 1:last + 2]
        else:
            assert not partial.any()


@pytest.mark.parametrize("mesh, edits", [
    ("golden/bunny.ply", {"camera.azimuth": 20.0}),
    ("meshes/suzanne.obj", {"outline.width": 6.0}),
    ("meshes/fandisk.obj", {"outline.method": "backface", "camera.azimuth": -50.0,
                            "camera.elevation": 30.0}),
])
def test_closer_to_msaa_4_than_no_aa(renderer, data_dir, mesh, edits):
    renderer.set_mesh(load_mesh(data_dir / mesh))
    settings = Settings()
    for path, value in edits.items():
        section, name = path.split(".")
        setattr(getattr(settings, section), name, value)
    reference = draw(renderer, no_msaa(settings, 4))[..., :3]
    plain = draw(renderer, no_msaa(settings))[..., :3]
    smooth = draw(renderer, no_msaa(settings), analytic=True)[..., :3]
    plain_off = np.abs(plain - reference).mean()
    smooth_off = np.abs(smooth - reference).mean()
    # measured: 0.44 / 0.71 (bunny), 0.48 / 0.83 (suzanne), 0.37 / 0.58 (fandisk)
    assert smooth_off < 0.8 * plain_off, (smooth_off, plain_off)


def test_a_transparent_picture_draws_its_lines_without_it(renderer, data_dir):
    settings = no_msaa(bunny(data_dir, renderer))
    settings.view.transparent = True
    assert np.array_equal(draw(renderer, settings), draw(renderer, settings, analytic=True))


GOLDEN = {
    "aa-analytic-bunny-silhouette": ("golden/bunny.ply", {"camera.azimuth": 20.0}),
    "aa-analytic-fandisk-backface-creases": (
        "meshes/fandisk.obj", {"outline.method": "backface", "camera.azimuth": -50.0,
                               "camera.elevation": 30.0, "lines.crease": True}),
}


@pytest.mark.parametrize("name", GOLDEN)
def test_golden_analytic(renderer, data_dir, name):
    mesh, edits = GOLDEN[name]
    renderer.set_mesh(load_mesh(data_dir / mesh))
    settings = Settings()
    settings.view.msaa = 0
    for path, value in edits.items():
        section, field = path.split(".")
        setattr(getattr(settings, section), field, value)
    image = draw(renderer, settings, GOLDEN_SIZE, analytic=True)
    compare_to_baseline(name, image.astype(np.uint8))


def test_a_cut_out_material_keeps_its_lines_out_of_the_holes(renderer, tmp_path):
    """The masked outline programs (ALPHA_MASK) anti-alias too, and still stop at holes."""
    from materialfixtures import Quad, checker, write_glb

    texture = checker(8, 2, on=(255, 0, 0, 255), off=(255, 0, 0, 0))
    path = write_glb(tmp_path / "mask.glb", [Quad((0, 0, 0), texture=texture, alpha_mode="MASK",
                                                  double_sided=True,
                                                  sampler={"wrapS": 33071, "wrapT": 33071})])
    renderer.set_mesh(load_mesh(path))
    settings = Settings()
    settings.view.msaa = 0
    settings.shading.mode = "flat"
    for method in ("silhouette", "backface"):
        settings.outline.method = method
        plain = draw(renderer, settings, (200, 200))
        smooth = draw(renderer, settings, (200, 200), analytic=True)
        dark = (smooth[60:140, 60:140, :3] < 100).all(axis=-1)
        assert not dark.any(), method  # no line inside the quad, where holes show through
        if method == "silhouette":  # the back-face method has no back face to draw here
            assert np.any(plain != smooth)
