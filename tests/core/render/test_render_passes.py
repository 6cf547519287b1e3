"""Render passes for compositing (``render --passes``): the colour pass is the picture, lines
over fills recombine into it, the material, depth and normal passes hold what the formula of
each says (core/render/render_passes.py, docs/passes.md)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from materialfixtures import write_sphere_halves
from test_render_spec import sphere_settings

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.core.render.render_passes import (
    DEPTH_BACKGROUND,
    DEPTH_FAR,
    material_colour,
    render_passes,
)
from celviewer.options import RENDER_PASSES

SIZE = (160, 160)
#: Recombining rounds through 8-bit straight alpha twice: at most this far from the picture.
RECOMBINE_TOLERANCE = 2


@pytest.fixture(scope="module")
def halves(tmp_path_factory):
    folder = tmp_path_factory.mktemp("halves")
    (folder / "halves.mtl").write_text("newmtl left\nKd 0.9 0.5 0.2\n"
                                       "newmtl right\nKd 0.3 0.6 0.9\n")
    return load_mesh(write_sphere_halves(folder / "halves.obj", ("left", "right"), 48, 64,
                                         uvs=False))


def looked(msaa=None, method="silhouette"):
    settings = sphere_settings()
    settings.view.msaa = msaa  # None: analytic lines and band edges, as the CLI's default
    settings.outline.enabled = True
    settings.outline.width = 4.0
    settings.outline.method = method
    settings.lines.material = True  # the line between the halves, over the fills
    return settings


def recombined(lines: np.ndarray, fills: np.ndarray) -> np.ndarray:
    """docs/passes.md: color = lines.rgb * lines.a + fills.rgb * (1 - lines.a)."""
    alpha = lines[..., 3:4] / 255.0
    return lines[..., :3] * alpha + fills[..., :3] * (1.0 - alpha)


@pytest.mark.parametrize("msaa, method", [(None, "silhouette"), (4, "hull"),
                                          (None, "screen")])
def test_lines_over_fills_recombine_into_the_colour_pass(renderer, halves, msaa, method):
    settings = looked(msaa, method)
    renderer.set_mesh(halves)
    passes = render_passes(renderer, settings, SIZE, ["color", "lines", "fills"])
    picture = render_image(settings, None, SIZE, renderer=renderer)
    assert np.array_equal(passes["color"].pixels, picture)  # the colour pass is the picture
    lines, fills = passes["lines"].pixels, passes["fills"].pixels
    assert (lines[..., 3] == 255).sum() > 200  # the outline and the material line
    assert lines[SIZE[1] // 4, SIZE[0] // 4, 3] == 0  # nothing over the lit fill
    assert (lines[..., 3] == 0).mean() > 0.5  # transparent where no line is
    error = np.abs(recombined(lines, fills) - picture[..., :3].astype(float)).max(axis=-1)
    wrong = error > RECOMBINE_TOLERANCE + 0.5
    if msaa is None:
        assert not wrong.any(), error.max()
    else:
        # multisampled: a pixel where the fill's edge meets its line resolves the fill over
        # the background the line covers, so only the silhouette's ring of pixels may differ
        half = settings.camera.distance * np.tan(np.radians(settings.camera.fov) / 2)
        rows, columns = np.nonzero(wrong)
        radius = np.hypot(columns + 0.5 - SIZE[0] / 2, rows + 0.5 - SIZE[1] / 2)
        assert np.abs(radius - SIZE[0] / 2 / half).max() < 1.5
    # and the fills have no line: where the picture has a full line, the fills differ
    full = lines[..., 3] == 255
    assert np.abs(fills[full][:, :3].astype(int) - picture[full][:, :3]).max() > 100


def test_material_id_is_flat_per_material_and_never_a_blend(renderer, halves):
    renderer.set_mesh(halves)
    image = render_passes(renderer, looked(4), SIZE, ["material-id"])["material-id"]
    pixels = image.pixels
    colours = {tuple(int(v) for v in c) for c in pixels.reshape(-1, 4)}
    first, second = (*material_colour(0), 255), (*material_colour(1), 255)
    assert colours == {(0, 0, 0, 0), first, second}  # no edge pixel mixes two of them
    legend = json.loads(image.text["celviewer:materials"])
    picture = render_image(looked(4), None, SIZE, renderer=renderer)
    row = SIZE[1] // 2
    for column in (SIZE[0] // 2 - 20, SIZE[0] // 2 + 20):  # orange is the left material
        name = "left" if picture[row, column, 0] > picture[row, column, 2] else "right"
        assert "#{:02x}{:02x}{:02x}".format(*pixels[row, column, :3]) == legend[name]


def test_depth_is_16_bit_and_linear_between_the_mesh_planes(renderer, halves):
    settings = looked()
    renderer.set_mesh(halves)
    depth = render_passes(renderer, settings, SIZE, ["depth"])["depth"]
    assert depth.pixels.dtype == np.uint16
    near = float(depth.text["celviewer:depth-near"])
    far = float(depth.text["celviewer:depth-far"])
    distance = settings.camera.distance
    assert near == pytest.approx(distance - 1.0, abs=2e-3)
    assert far == pytest.approx(distance + 1.0, abs=2e-3)
    # orthographic camera on the unit sphere: the front surface at radius r is 1 - sqrt(1 - r^2)
    # behind the near plane
    half = distance * np.tan(np.radians(settings.camera.fov) / 2)
    xs = ((np.arange(SIZE[0]) + 0.5) / SIZE[0] * 2 - 1) * half
    x, y = np.meshgrid(xs, -xs)
    radius2 = x**2 + y**2
    inside = radius2 < 0.9**2
    expected = (1.0 - np.sqrt(1.0 - radius2[inside])) / (far - near) * DEPTH_FAR
    assert np.abs(depth.pixels[inside] - expected).max() < 0.005 * DEPTH_FAR
    assert (depth.pixels[radius2 > 1.05**2] == DEPTH_BACKGROUND).all()


def test_normal_pass_is_the_view_space_normal(renderer, halves):
    settings = looked()
    renderer.set_mesh(halves)
    normal = render_passes(renderer, settings, SIZE, ["normal"])["normal"].pixels
    half = settings.camera.distance * np.tan(np.radians(settings.camera.fov) / 2)
    xs = ((np.arange(SIZE[0]) + 0.5) / SIZE[0] * 2 - 1) * half
    x, y = np.meshgrid(xs, -xs)
    inside = x**2 + y**2 < 0.9**2
    expected = np.stack([x, y, np.sqrt(np.clip(1 - x**2 - y**2, 0, None))], axis=-1)
    seen = normal[..., :3] / 255.0 * 2.0 - 1.0
    cosine = (seen[inside] * expected[inside]).sum(axis=-1)
    assert cosine.min() > 0.99  # the faces' planes of a 48 x 64 sphere
    assert (normal[x**2 + y**2 > 1.05**2][:, 3] == 0).all()


def test_every_pass_is_written_in_the_order_asked(renderer, halves):
    renderer.set_mesh(halves)
    asked = list(reversed(RENDER_PASSES))
    assert list(render_passes(renderer, looked(), (40, 30), asked)) == asked


def test_the_cli_writes_each_pass_by_its_name(tmp_path, data_dir):
    from PIL import Image

    from celviewer.cli import main

    out = tmp_path / "shot-{pass}.png"
    mesh = str(data_dir / "meshes" / "suzanne.obj")
    assert main(["render", mesh, "--passes", "color,depth,material-id", "--size", "64x48",
                 "-o", str(out)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "shot-color.png", "shot-depth.png", "shot-material-id.png"]
    depth = Image.open(tmp_path / "shot-depth.png")
    assert depth.mode.startswith("I") and "celviewer:depth-near" in depth.info
    assert Image.open(tmp_path / "shot-material-id.png").mode == "RGBA"
    # two passes into one name are refused before anything is written
    assert main(["render", mesh, "--passes", "color,lines", "-o",
                 str(tmp_path / "one.png")]) == 2
    assert not (tmp_path / "one.png").exists()
