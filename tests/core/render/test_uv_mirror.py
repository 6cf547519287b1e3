"""glTF MIRRORED_REPEAT (33648): a quad whose uvs run 0..2 shows an asymmetric texture
forwards then backwards on a mirrored axis, and twice forwards on a repeating one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_materials import BLUE_BACKGROUND, flat_settings
from test_render_spec import draw
from uvfixtures import UPRIGHT, quadrants, write_uv_quad

from celviewer.core.io import load_mesh
from celviewer.options import Settings

RED, GREEN = (255, 0, 0, 255), (0, 255, 0, 255)
WHITE, BLACK = (255, 255, 255, 255), (0, 0, 0, 255)
MIRROR, REPEAT, CLAMP = 33648, 10497, 33071
#: Texture of four quarters: red | green over white | black.
IMAGE = quadrants(RED, GREEN, WHITE, BLACK)
NAMES = {RED[:3]: "red", GREEN[:3]: "green", WHITE[:3]: "white", BLACK[:3]: "black"}


def eighths(image: np.ndarray) -> list[list[str]]:
    """The colour names at the centres of the quad's 4 x 4 cells (rows top to bottom)."""
    covered = np.any(image[..., :3] != BLUE_BACKGROUND, axis=-1)
    rows, columns = np.flatnonzero(covered.any(axis=1)), np.flatnonzero(covered.any(axis=0))
    top, height = rows[0], rows[-1] + 1 - rows[0]
    left, width = columns[0], columns[-1] + 1 - columns[0]
    at = [(k + 0.5) / 4 for k in range(4)]
    return [[NAMES.get(tuple(int(c) for c in image[int(top + fy * height),
                                                   int(left + fx * width), :3]), "other")
             for fx in at] for fy in at]


def drawn(renderer, tmp_path: Path, wrap_s: int, wrap_t: int,
          settings: Settings | None = None) -> list[list[str]]:
    path = write_uv_quad(tmp_path / "quad.glb", IMAGE, [UPRIGHT * 2],
                         sampler={"wrapS": wrap_s, "wrapT": wrap_t, "magFilter": 9728})
    mesh = load_mesh(path)
    assert mesh.source.warnings == []
    return eighths(draw(renderer, mesh, settings or flat_settings()))


def test_mirrored_u_runs_backwards_on_its_second_repeat(renderer, tmp_path: Path) -> None:
    # u 0..2 across, v 0..2 down: u mirrored (red green | green red), v repeated
    assert drawn(renderer, tmp_path, MIRROR, REPEAT) == [
        ["red", "green", "green", "red"],
        ["white", "black", "black", "white"],
        ["red", "green", "green", "red"],
        ["white", "black", "black", "white"]]


def test_mirrored_v_and_repeated_u(renderer, tmp_path: Path) -> None:
    assert drawn(renderer, tmp_path, REPEAT, MIRROR) == [
        ["red", "green", "red", "green"],
        ["white", "black", "white", "black"],
        ["white", "black", "white", "black"],
        ["red", "green", "red", "green"]]


def test_repeat_and_clamp_are_unchanged(renderer, tmp_path: Path) -> None:
    assert drawn(renderer, tmp_path, REPEAT, REPEAT) == [
        ["red", "green", "red", "green"], ["white", "black", "white", "black"]] * 2
    assert drawn(renderer, tmp_path, CLAMP, CLAMP) == [
        ["red", "green", "green", "green"], ["white", "black", "black", "black"],
        ["white", "black", "black", "black"], ["white", "black", "black", "black"]]


def extent(image: np.ndarray) -> tuple[int, int, int, int]:
    """Top, bottom, left and right pixel of what is not background."""
    covered = np.any(image[..., :3] != BLUE_BACKGROUND, axis=-1)
    rows, columns = np.flatnonzero(covered.any(axis=1)), np.flatnonzero(covered.any(axis=0))
    return rows[0], rows[-1], columns[0], columns[-1]


@pytest.mark.parametrize("method", ["backface", "silhouette", "hull"])
def test_mask_fill_and_outline_follow_the_mirrored_texture(renderer, tmp_path: Path,
                                                           method: str) -> None:
    # opaque on the texture's left half only: mirrored along u (0..2), the quad is opaque on
    # its outer quarters (u 0..0.5 and 1.5..2) and a hole in its middle half, where neither
    # the fill nor the outline draws (repeated, the hole would be u 0.5..1 and 1.5..2)
    clear = (255, 255, 255, 0)
    texture = quadrants(WHITE, clear, WHITE, clear)
    settings = flat_settings()
    settings.outline.enabled = True
    settings.outline.method = method
    settings.outline.color = (1.0, 0.0, 0.0, 1.0)
    sampler = {"wrapS": MIRROR, "wrapT": REPEAT, "magFilter": 9728}
    solid_quad = write_uv_quad(tmp_path / "solid.glb", texture, [UPRIGHT * 2], sampler=sampler)
    top, bottom, left, right = extent(draw(renderer, load_mesh(solid_quad), settings))
    masked = write_uv_quad(tmp_path / "mask.glb", texture, [UPRIGHT * 2], sampler=sampler,
                           material={"alphaMode": "MASK"})
    mesh = load_mesh(masked)
    assert mesh.source.materials[0].alpha_mode == "MASK"
    image = draw(renderer, mesh, settings)
    covered = np.any(image[..., :3] != BLUE_BACKGROUND, axis=-1)
    quarter = (right - left) / 4
    hole = covered[:, int(left + quarter) + 4: int(right - quarter) - 3]
    assert not hole.any()
    for begin, end in ((left, left + quarter), (right - quarter, right)):
        opaque = image[top + 6:bottom - 5, int(begin) + 6:int(end) - 5, :3]
        assert (opaque == 255).all()  # the fill, white
    if method == "silhouette":  # the one method that outlines a flat quad's border
        lines = np.all(image[..., :3] == (255, 0, 0), axis=-1)
        assert lines[:, : int(left + quarter) + 4].sum() > 40
        assert lines[:, int(right - quarter) - 3:].sum() > 40
