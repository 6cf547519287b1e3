"""glTF ``texCoord``: a base-colour texture placed by TEXCOORD_1 samples with that set (trimesh
reads TEXCOORD_0 only; the document is rewritten before it reads it)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_materials import GREEN, RED, colour_share, flat_settings, halves
from test_render_spec import draw
from uvfixtures import POSITIONS, UPRIGHT, quadrants, write_uv_quad

from celviewer.core.io import load_mesh

#: Red on the left half of the image, green on the right.
IMAGE = quadrants(RED, GREEN, RED, GREEN)
#: The image mirrored left to right: u runs 1..0 across the quad.
MIRRORED = np.column_stack([1 - UPRIGHT[:, 0], UPRIGHT[:, 1]]).astype(np.float32)


def sides(renderer, path: Path) -> tuple[str, str]:
    """The colour of the quad's left and right halves, and no warning on the way."""
    mesh = load_mesh(path)
    assert mesh.source.warnings == []
    left, right = halves(draw(renderer, mesh, flat_settings()))

    def name(half: np.ndarray) -> str:
        red, green = colour_share(half, RED), colour_share(half, GREEN)
        assert max(red, green) > 0.15 and min(red, green) == 0
        return "red" if red > green else "green"

    return name(left), name(right)


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_a_texture_on_the_second_uv_set_samples_with_it(renderer, tmp_path: Path,
                                                        suffix: str) -> None:
    first = write_uv_quad(tmp_path / f"first{suffix}", IMAGE, [UPRIGHT, MIRRORED])
    assert sides(renderer, first) == ("red", "green")
    explicit = write_uv_quad(tmp_path / f"zero{suffix}", IMAGE, [UPRIGHT, MIRRORED], tex_coord=0)
    assert sides(renderer, explicit) == ("red", "green")
    second = write_uv_quad(tmp_path / f"second{suffix}", IMAGE, [UPRIGHT, MIRRORED],
                           tex_coord=1)
    assert sides(renderer, second) == ("green", "red")


def test_the_second_set_reaches_the_mesh_s_uvs(tmp_path: Path) -> None:
    path = write_uv_quad(tmp_path / "second.glb", IMAGE, [UPRIGHT, MIRRORED], tex_coord=1)
    mesh = load_mesh(path)
    source = mesh.source
    assert len(source.positions) == 4
    for position, uv in zip(source.positions, source.uvs, strict=True):
        # the corner of the fixture at this (centred, scaled) position
        corner = next(k for k in range(4)
                      if np.array_equal(np.sign(POSITIONS[k, :2]), np.sign(position[:2])))
        # glTF v runs down, OpenGL's up
        assert np.allclose(uv, (MIRRORED[corner, 0], 1 - MIRRORED[corner, 1]))


def test_a_set_the_mesh_lacks_warns_and_uses_the_first(renderer, tmp_path: Path) -> None:
    path = write_uv_quad(tmp_path / "lacking.glb", IMAGE, [UPRIGHT], tex_coord=1, name="skin")
    mesh = load_mesh(path)
    assert len(mesh.source.warnings) == 1
    warning = mesh.source.warnings[0]
    assert "material skin" in warning and "TEXCOORD_1" in warning and "TEXCOORD_0" in warning
    left, right = halves(draw(renderer, mesh, flat_settings()))
    assert colour_share(left, RED) > 0.15 and colour_share(right, GREEN) > 0.15
