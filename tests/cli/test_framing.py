"""A freshly opened mesh is framed by what the camera sees of it: its vertices' projected
bounds fill 80-97 % of the frame's limiting dimension (the unit sphere round the mesh left a
fox at 45 %), centred; a turntable is framed once for the whole turn, so the object does not
breathe. Real figures: Khronos's Fox and Flight Helmet, and Godette (a VRM, read as the GLB
it is). The Khronos Duck, CesiumMan and Avocado were not among the shared assets."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageSequence

from celviewer.cli import main

from paths import DATA

FOX = DATA / "gltf" / "fox" / "Fox.glb"
HELMET = DATA / "gltf" / "flighthelmet" / "FlightHelmet.gltf"
GODETTE = DATA / "vrm" / "godette" / "Godette_vrm_v4.vrm"
COMMON = ["--transparent", "--msaa", "0"]


def render(tmp_path: Path, mesh: Path, *flags: str, name: str = "out.png") -> Path:
    out = tmp_path / name
    assert main(["render", str(mesh), "-o", str(out), "--force", *COMMON, *flags]) == 0
    return out


def coverage(mask: np.ndarray) -> tuple[float, float, tuple[int, int, int, int]]:
    """The mesh's width and height as shares of the frame's, and its margins (left, right,
    top, bottom) in pixels."""
    rows, columns = np.nonzero(mask)
    height, width = mask.shape
    margins = (int(columns.min()), int(width - 1 - columns.max()),
               int(rows.min()), int(height - 1 - rows.max()))
    return ((columns.max() - columns.min() + 1) / width, (rows.max() - rows.min() + 1) / height,
            margins)


def mask_of(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path))[..., 3] > 0


@pytest.fixture(scope="module")
def godette(tmp_path_factory) -> Path:
    copy = tmp_path_factory.mktemp("godette") / "Godette.glb"
    shutil.copy(GODETTE, copy)
    return copy


@pytest.mark.parametrize("size", ["320x240", "240x320", "256x256"])
@pytest.mark.parametrize("figure", ["fox", "helmet", "godette"])
def test_a_figure_fills_80_to_97_percent_of_the_limiting_dimension(tmp_path, godette, figure,
                                                                    size):
    mesh = {"fox": FOX, "helmet": HELMET, "godette": godette}[figure]
    across, down, margins = coverage(mask_of(render(tmp_path, mesh, "--size", size)))
    assert 0.80 <= max(across, down) <= 0.97, (across, down)
    # centred: the margins either side match within a few pixels (the outline's width)
    left, right, top, bottom = margins
    assert abs(left - right) <= 4 and abs(top - bottom) <= 4, margins


def test_an_orthographic_view_is_framed_the_same_way(tmp_path):
    across, down, _ = coverage(mask_of(render(tmp_path, FOX, "--size", "320x240",
                                              "--projection", "orthographic")))
    assert 0.80 <= max(across, down) <= 0.97, (across, down)


def test_a_back_view_and_zoom_are_framed_from_the_view_given(tmp_path):
    across, down, _ = coverage(mask_of(render(tmp_path, FOX, "--size", "320x240",
                                              "--view", "150,10")))
    assert 0.80 <= max(across, down) <= 0.97, (across, down)
    across, down, _ = coverage(mask_of(render(tmp_path, FOX, "--size", "320x240",
                                              "--zoom", "0.5", name="half.png")))
    assert 0.40 <= max(across, down) <= 0.49, (across, down)


def _turntable(tmp_path: Path, *flags: str) -> list[tuple[float, float, tuple[int, ...]]]:
    out = render(tmp_path, FOX, "--size", "160x120", "--turntable", "8", *flags,
                 name="turn.webp")
    frames = [np.asarray(frame.convert("RGBA"))[..., 3] > 0
              for frame in ImageSequence.Iterator(Image.open(out))]
    assert len(frames) == 8
    return [coverage(frame) for frame in frames]


def test_a_turntable_is_framed_once_for_the_whole_turn(tmp_path):
    """The fox is long: framed frame by frame, its side view (as wide as the frame) would be
    drawn far smaller than its end-on view (as tall as the frame). Framed once and seen level
    through an orthographic camera, its height stays the same all round."""
    shares = _turntable(tmp_path, "--view", "0,0", "--projection", "orthographic")
    heights = [down for _across, down, _margins in shares]
    assert max(heights) - min(heights) <= 2 / 120, heights
    assert max(max(across, down) for across, down, _m in shares) >= 0.80


def test_no_frame_of_a_perspective_turntable_cuts_the_figure(tmp_path):
    shares = _turntable(tmp_path)
    assert all(min(margins) >= 1 for _a, _d, margins in shares), shares
    assert max(max(across, down) for across, down, _m in shares) >= 0.80
