"""glTF ``KHR_texture_transform`` on the base-colour texture: offset, rotation, scale and the
extension's own ``texCoord``, on quads whose expected pictures are worked out by hand, and
on Khronos's TextureTransformTest (tests/data/gltf/texturetransform, CC0), whose arrows
point at a green marker when the transform is read right, at a yellow one when it is
ignored and at a red one when the rotation turns the wrong way."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage
from test_materials import GREEN, RED, colour_share, flat_settings
from test_render_spec import draw
from uvfixtures import UPRIGHT, quadrants, write_uv_quad

from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.options import Settings

from paths import DATA

BLUE, YELLOW = (0, 0, 255, 255), (255, 255, 0, 255)
#: The image's quarters: red top left, green top right, blue bottom left, yellow bottom right.
IMAGE = quadrants(RED, GREEN, BLUE, YELLOW)
CLAMP = {"wrapS": 33071, "wrapT": 33071, "magFilter": 9728, "minFilter": 9728}
#: The image upright on the quad, then the transform (uv as glTF has it: v runs down) and the
#: colours expected in the quad's quarters as seen (top left, top right, bottom left,
#: bottom right), worked out from u' = cos u + sin v + offset_u, v' = -sin u + cos v + offset_v
#: (after the scale).
CASES = {
    "none": ({}, ("red", "green", "blue", "yellow")),
    # u' = u + 0.5: the left half of the quad shows the image's right half, then the edge
    "offset": ({"offset": [0.5, 0.0]}, ("green", "green", "yellow", "yellow")),
    # a quarter turn and an offset of one in v: (u, v) -> (v, 1 - u), the image turned a
    # quarter clockwise as seen
    "rotation": ({"rotation": math.pi / 2, "offset": [0.0, 1.0]},
                 ("blue", "red", "yellow", "green")),
    # u' = u / 2, v' = v / 2: the whole quad shows the image's top-left quarter
    "scale": ({"scale": [0.5, 0.5]}, ("red", "red", "red", "red")),
}
COLOURS = {"red": RED, "green": GREEN, "blue": BLUE, "yellow": YELLOW}


def quarters(image: np.ndarray) -> tuple[str, ...]:
    """The colour of each quarter of the quad as drawn (it spans the middle of the image)."""
    height, width = image.shape[:2]
    top, left = height // 2, width // 2
    rows, columns = (slice(top - 40, top - 10), slice(top + 10, top + 40)), \
        (slice(left - 40, left - 10), slice(left + 10, left + 40))
    boxes = [image[row, column] for row in rows for column in columns]
    names = []
    for box in boxes:
        shares = {name: colour_share(box, colour) for name, colour in COLOURS.items()}
        best = max(shares, key=lambda name: shares[name])
        assert shares[best] > 0.9, shares
        names.append(best)
    return tuple(names)


def _front_settings():
    settings = flat_settings()
    settings.camera.azimuth = settings.camera.elevation = 0.0
    settings.outline.enabled = False
    settings.lines.boundary = False
    return settings


@pytest.mark.parametrize("suffix", [".gltf", ".glb"])
@pytest.mark.parametrize("case", list(CASES))
def test_the_transform_moves_the_texture(renderer, tmp_path: Path, case: str,
                                         suffix: str) -> None:
    transform, expected = CASES[case]
    info_extensions = {"KHR_texture_transform": transform} if transform else None
    path = write_uv_quad(tmp_path / f"quad{suffix}", IMAGE, [UPRIGHT], sampler=CLAMP,
                         info_extensions=info_extensions)
    mesh = load_mesh(path)
    assert mesh.source.warnings == []
    assert quarters(draw(renderer, mesh, _front_settings())) == expected


def test_the_extension_s_texcoord_picks_the_uv_set(renderer, tmp_path: Path) -> None:
    """The extension's texCoord overrides the textureInfo's: set 1 here holds the image
    turned upside down (v runs the other way)."""
    flipped = np.column_stack([UPRIGHT[:, 0], 1 - UPRIGHT[:, 1]]).astype(np.float32)
    path = write_uv_quad(tmp_path / "sets.gltf", IMAGE, [UPRIGHT, flipped], tex_coord=0,
                         sampler=CLAMP, info_extensions={"KHR_texture_transform": {
                             "texCoord": 1}})
    assert quarters(draw(renderer, load_mesh(path), _front_settings())) == \
        ("blue", "yellow", "red", "green")


def _markers(image: np.ndarray, test) -> list[tuple[int, int, int, int]]:
    """Bounding boxes (top, bottom, left, right) of the small patches of one colour: the
    markers (the panels are far larger)."""
    labels, count = ndimage.label(test(image[..., 0], image[..., 1], image[..., 2]))
    boxes = []
    for label in range(1, count + 1):
        ys, xs = np.nonzero(labels == label)
        if 15 < len(ys) < 500:
            boxes.append((ys.min(), ys.max(), xs.min(), xs.max()))
    return boxes


def _arrow_pixels_beside(image: np.ndarray, box: tuple[int, int, int, int]) -> int:
    """Black (arrow) pixels in a ring 3 to 10 pixels outside a marker's box."""
    black = image.max(axis=-1) < 60
    top, bottom, left, right = box
    ring = np.zeros_like(black)
    ring[max(top - 10, 0):bottom + 11, max(left - 10, 0):right + 11] = True
    ring[max(top - 3, 0):bottom + 4, max(left - 3, 0):right + 4] = False
    return int((black & ring).sum())


def test_khronos_texture_transform_test_points_at_the_green_markers(renderer) -> None:
    mesh = load_mesh(DATA / "gltf" / "texturetransform" / "TextureTransformTest.gltf")
    assert mesh.source.warnings == []
    settings = Settings()
    settings.shading.mode = "textured"
    settings.camera.azimuth = settings.camera.elevation = 0.0
    settings.ramp.texels = [(1.0, 1.0, 1.0)] * 4  # the texture's own colours
    settings.outline.enabled = False
    settings.lines.boundary = False
    settings.view.msaa = 0
    renderer.set_mesh(mesh)
    image = render_image(settings, None, (480, 320), renderer=renderer)[..., :3].astype(int)
    green = _markers(image, lambda r, g, b: (g > 150) & (r < 80) & (b < 80))
    yellow = _markers(image, lambda r, g, b: (g > 150) & (r > 150) & (b < 80))
    red = _markers(image, lambda r, g, b: (r > 150) & (g < 60) & (b < 60))
    assert (len(green), len(yellow), len(red)) == (3, 2, 1), (green, yellow, red)
    # each of the three arrows (rotation, scale, all three) touches its green marker
    assert all(_arrow_pixels_beside(image, box) > 10 for box in green)
    assert [_arrow_pixels_beside(image, box) for box in yellow + red] == [0, 0, 0]
    # the offset panels show their check marks' colours, not yellow (offset not applied)
    top_row = image[: image.shape[0] // 2]
    assert colour_share(top_row, (230, 230, 0), tolerance=40) < 0.005
