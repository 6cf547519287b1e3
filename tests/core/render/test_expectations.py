"""Fixed expectations: pictures and numbers worked out by hand, not compared with the code.

- Boundary outlines on open meshes (a plane with a hole, a hemisphere) seen head-on through
  the orthographic camera of ``test_render_spec``: where each boundary must be on screen is
  known from the geometry, so the outline's width and place are checked pixel by pixel.
- Textured cel with a texture that is not one colour: every pixel is the texel's colour
  times the ramp value at the index formula, from the closed-form normal of the sphere.
- The per-vertex lighting path at a few vertices, against values computed by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image
from test_render_spec import (
    RAMP4,
    SIZE,
    _write_sphere_obj,
    draw,
    sphere_settings,
    surface_under_pixels,
)

from celviewer.core.io import load_mesh
from celviewer.core.shading.lights import vertex_shade
from celviewer.options import Light

RED = (1.0, 0.0, 0.0, 1.0)
GREEN = (0.0, 1.0, 0.0, 1.0)


# --- boundary outlines on open meshes -------------------------------------------------------------


def pixels_per_unit(settings) -> float:
    """Screen pixels per world unit of the orthographic camera (square 200x200 target)."""
    half_height = settings.camera.distance * math.tan(math.radians(settings.camera.fov) / 2)
    return SIZE[1] / (2 * half_height)


def outline_settings(method: str, width: float, **camera):
    settings = sphere_settings()
    settings.shading.base_color = GREEN
    settings.ramp.texels = [(1.0, 1.0, 1.0)] * 4
    settings.outline.enabled = True
    settings.outline.method = method
    settings.outline.width = width
    settings.outline.color = RED
    for name, value in camera.items():
        setattr(settings.camera, name, value)
    return settings


def red_runs(row: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) pixel of each run of outline red along one image row."""
    red = (row[:, 0] > 200) & (row[:, 1] < 60) & (row[:, 2] < 60)
    runs, start = [], None
    for x, on in enumerate([*red, False]):
        if on and start is None:
            start = x
        elif not on and start is not None:
            runs.append((start, x - 1))
            start = None
    return runs


@pytest.fixture(scope="module")
def holed_plane(tmp_path_factory):
    """A 2x2 plane facing +Z, an 8x8 grid of quads with the middle 2x2 cut out: an outer
    boundary and a hole's. The loader scales it by 1/sqrt(2) (the corners land on radius 1)."""
    cells = 8
    lines = []
    for j in range(cells + 1):
        for i in range(cells + 1):
            lines.append(f"v {-1 + 2 * i / cells:.6f} {-1 + 2 * j / cells:.6f} 0")
    for j in range(cells):
        for i in range(cells):
            if 3 <= i <= 4 and 3 <= j <= 4:
                continue  # the hole: [-0.25, 0.25]^2 before scaling
            a = j * (cells + 1) + i + 1
            b, c, d = a + 1, a + cells + 2, a + cells + 1
            lines += [f"f {a} {b} {c}", f"f {a} {c} {d}"]
    path = tmp_path_factory.mktemp("holed") / "holed-plane.obj"
    path.write_text("\n".join(lines) + "\n")
    return load_mesh(path)


@pytest.fixture(scope="module")
def hemisphere(tmp_path_factory):
    """The z >= 0 half of a unit UV sphere, open along the equator; 64 segments around."""
    segments, rings = 64, 16
    lines = ["v 0 0 1"]
    for ring in range(1, rings + 1):
        polar = math.pi / 2 * ring / rings
        for k in range(segments):
            azimuth = 2 * math.pi * k / segments
            lines.append(f"v {math.sin(polar) * math.cos(azimuth):.7f} "
                         f"{math.sin(polar) * math.sin(azimuth):.7f} {math.cos(polar):.7f}")

    def vertex(ring: int, k: int) -> int:
        return 1 if ring == 0 else 2 + (ring - 1) * segments + k % segments

    for k in range(segments):
        lines.append(f"f {vertex(0, 0)} {vertex(1, k)} {vertex(1, k + 1)}")
    for ring in range(1, rings):
        for k in range(segments):
            a, b = vertex(ring, k), vertex(ring, k + 1)
            c, d = vertex(ring + 1, k + 1), vertex(ring + 1, k)
            lines += [f"f {a} {d} {c}", f"f {a} {c} {b}"]
    path = tmp_path_factory.mktemp("hemisphere") / "hemisphere.obj"
    path.write_text("\n".join(lines) + "\n")
    return load_mesh(path)


@pytest.mark.parametrize("width", [2, 3])
def test_the_outline_follows_both_boundaries_of_a_plane_with_a_hole(renderer, holed_plane, width):
    """Seen head-on, the plane spans +-1/sqrt(2) and the hole +-0.25/sqrt(2): on the middle
    rows the silhouette outline is a run of ``width`` red pixels (``width + 1`` where it
    takes the fill's last half pixel) outside the plane's edge and inside the hole's."""
    settings = outline_settings("silhouette", float(width))
    image = draw(renderer, holed_plane, settings)
    scale = pixels_per_unit(settings)
    centre = SIZE[0] / 2
    outer = centre + scale / math.sqrt(2)  # the plane's right edge, in pixels
    hole = centre + 0.25 * scale / math.sqrt(2)  # the hole's right edge
    for y in (SIZE[1] // 2 - 1, SIZE[1] // 2):
        runs = red_runs(image[y])
        right = [run for run in runs if run[0] >= centre]
        assert len(right) == 2, f"row {y}: red runs {runs}"
        (hole_first, hole_last), (outer_first, outer_last) = right
        # Inside the hole: the line ends at the hole's edge and reaches `width` into the hole.
        assert width <= hole_last - hole_first + 1 <= width + 1, right
        assert abs(hole_last + 1 - hole) <= 1.0 and abs(hole_first - (hole - width)) <= 1.0
        # Outside the plane: it starts at the plane's edge and reaches `width` beyond it.
        assert width <= outer_last - outer_first + 1 <= width + 1, right
        assert abs(outer_first - outer) <= 1.0 and abs(outer_last + 1 - (outer + width)) <= 1.0
        # The middle of the hole shows the background, the plane between is the fill.
        assert tuple(image[y, SIZE[0] // 2, :3]) == (0, 0, 255)
        fill = image[y, hole_last + 2:outer_first - 1, :3]
        assert len(fill) > 20 and np.all(fill == (0, 255, 0))


@pytest.mark.parametrize("width", [2, 3])
@pytest.mark.parametrize("method, azimuth", [("silhouette", 0.0), ("backface", 180.0)])
def test_the_outline_is_drawn_along_a_hemispheres_open_rim(renderer, hemisphere, method, azimuth,
                                                         width):
    """The dome seen from outside (silhouette method) and the bowl seen from inside, all back
    faces (back-face method: the rim's back faces are beside the boundary): the open rim is a
    circle; outside it, on the middle rows, a run of ``width`` red pixels."""
    settings = outline_settings(method, float(width), azimuth=azimuth)
    image = draw(renderer, hemisphere, settings)
    scale = pixels_per_unit(settings)
    # The bounding box is centred (z in [0, 1] -> [-0.5, 0.5]) and the farthest vertex, on the
    # rim, lands on radius 1: the rim's radius is 1 / sqrt(1 + 0.25).
    rim = SIZE[0] / 2 + scale / math.sqrt(1.25)
    for y in (SIZE[1] // 2 - 1, SIZE[1] // 2):
        outside = [x for x in range(SIZE[0] // 2, SIZE[0])
                   if x + 0.5 > rim and image[y, x, 0] > 200 and image[y, x, 1] < 60]
        assert outside, f"row {y}: no outline outside the rim at x {rim:.1f}"
        assert width <= len(outside) <= width + 1, (outside, rim)
        assert outside == list(range(outside[0], outside[0] + len(outside))), outside
        assert abs(outside[-1] + 1 - (rim + width)) <= 1.0, (outside, rim)


# --- textured cel shading with a texture of two colours ---------------------------------------

LEFT_COLOUR = (255, 160, 64)
RIGHT_COLOUR = (60, 200, 250)


@pytest.fixture(scope="module")
def two_colour_sphere(tmp_path_factory):
    """The unit sphere with u = 0.5 + x / 2: the texture's left half (one colour) covers
    x < 0 and its right half (another colour) x > 0."""
    folder = tmp_path_factory.mktemp("two-colour")
    _write_sphere_obj(folder / "sphere.obj", with_uvs=True)
    texels = np.zeros((16, 16, 3), dtype=np.uint8)
    texels[:, :8] = LEFT_COLOUR
    texels[:, 8:] = RIGHT_COLOUR
    Image.fromarray(texels, "RGB").save(folder / "halves.png")
    return load_mesh(folder / "sphere.obj", texture=folder / "halves.png")


def test_textured_cel_is_the_texel_times_the_ramp_at_the_formula_index(renderer,
                                                                       two_colour_sphere):
    """Each pixel is texel colour x ramp[min(floor(N.L * 4), 3)], N.L = z under the pixel;
    the plain cel picture has the same ramp values at the same pixels."""
    from celviewer.core.shading.ramp import ramp_index

    textured = sphere_settings()
    textured.shading.mode = "textured"
    plain = sphere_settings()
    image = draw(renderer, two_colour_sphere, textured)
    plain_image = draw(renderer, two_colour_sphere, plain)
    points, inside = surface_under_pixels(textured)
    shade = points[..., 2]
    tone = np.array([t[0] for t in RAMP4])[ramp_index(shade, 4)]
    x = points[..., 0]
    colour = np.where((x < 0)[..., None], np.array(LEFT_COLOUR), np.array(RIGHT_COLOUR))
    expected = np.rint(colour * tone[..., None]).astype(int)
    near_edge = np.min(np.abs(shade[..., None] - np.array([0.25, 0.5, 0.75])), axis=-1) < 0.02
    # Away from the band edges, from the texture's seam (x = 0) and from its wrap at u = 0 and
    # u = 1 (x = -1, 1), where filtering blends the two colours.
    checked = inside & ~near_edge & (np.abs(x) > 0.15) & (np.abs(x) < 0.9)
    assert checked.sum() > 8000
    error = np.abs(image[..., :3].astype(int) - expected).max(axis=-1)
    assert error[checked].max() <= 2, f"{(error[checked] > 2).sum()} pixels off"
    # Both halves show, each at the three brightest ramp values (the darkest, N.L < 1/4, lies
    # beyond |x| = 0.968).
    for half in (x < 0, x > 0):
        assert len(np.unique(expected[checked & half], axis=0)) == 3
    plain_expected = np.rint(tone * 255).astype(int)
    assert np.array_equal(plain_image[..., 0].astype(int)[checked], plain_expected[checked])


# --- the per-vertex path, by hand -------------------------------------------------------------

#: Vertices (position, unit normal) whose shades are worked out below.
VERTICES = np.array([
    [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]],
    [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
    [[0.0, 1.0, 0.0], [0.0, 0.6, 0.8]],
    [[0.0, 0.0, -1.0], [0.36, 0.48, 0.8]],
], dtype="f4")
POSITIONS, NORMALS = VERTICES[:, 0], VERTICES[:, 1]

HAND_CASES = {
    # L = (0, 0, 1): d = n_z.
    "directional +z": ([Light(vector=(0.0, 0.0, 1.0))], "max", [1.0, 0.0, 0.8, 0.8]),
    # L = (1, 0, 1) / sqrt(2): d = (n_x + n_z) / sqrt(2).
    "directional unnormalised": ([Light(vector=(1.0, 0.0, 1.0))], "max",
                                 [0.70710678, 0.70710678, 0.56568542, 0.82024387]),
    # L = (0, 0, -1): facing away everywhere but nothing is negative.
    "directional from behind": ([Light(vector=(0.0, 0.0, -1.0))], "max", [0.0, 0.0, 0.0, 0.0]),
    # Point at (0, 0, 3), radius 5: to_light = (0, 0, 2), (-1, 0, 3), (0, -1, 3), (0, 0, 4);
    # d = n . to_light / |to_light| = 1, max(-1/sqrt(10), 0), 1.8/sqrt(10), 3.2/4.
    "point inside radius": ([Light(kind="point", vector=(0.0, 0.0, 3.0), radius=5.0)], "max",
                            [1.0, 0.0, 0.56920998, 0.8]),
    # Radius 3: distances 2, sqrt(10) = 3.162, sqrt(10), 4: only the first is inside.
    "point radius 3": ([Light(kind="point", vector=(0.0, 0.0, 3.0), radius=3.0)], "max",
                       [1.0, 0.0, 0.0, 0.0]),
    # L1 = +x, L2 = +y: d1 = n_x, d2 = n_y; the brightest wins, or the sum clamped to 1.
    "two lights max": ([Light(vector=(1.0, 0.0, 0.0)), Light(vector=(0.0, 1.0, 0.0))], "max",
                       [0.0, 1.0, 0.6, 0.48]),
    "two lights sum": ([Light(vector=(1.0, 0.0, 0.0)), Light(vector=(0.0, 1.0, 0.0))], "sum",
                       [0.0, 1.0, 0.6, 0.84]),
}


@pytest.mark.parametrize("case", list(HAND_CASES), ids=list(HAND_CASES))
def test_per_vertex_shades_match_values_worked_out_by_hand(case):
    lights, combine, expected = HAND_CASES[case]
    shade = vertex_shade(POSITIONS, NORMALS, lights, combine)
    assert shade == pytest.approx(expected, abs=1e-6)
