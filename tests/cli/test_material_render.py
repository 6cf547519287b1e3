"""One material's look on real pixels: ``--material A`` with a rim, a highlight, a shade colour
and a ``.ggr`` ramp, on a sphere whose left half is material A and right half material B, lit
symmetrically. A shows each of them; B is drawn exactly as without them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from materialfixtures import TWO_TONE_GGR, write_sphere_halves
from PIL import Image

from celviewer.cli import main
from celviewer.options import Settings

#: The gradient's two tones, and the shade colour A is given.
TONES = (0.3, 0.9)
SHADE = (0.0, 0.0, 1.0)
FLAGS = ["--size", "160x120", "--view", "0,0", "--outline", "0", "--light", "dir:-1,0.4,0.8",
         "--light", "dir:1,0.4,0.8"]
MATERIAL_A = ["--material", "A", "--material-set", "rim=0.35", "--material-set",
              "rim-color=#00ff00", "--material-set", "highlight=0.04", "--material-set",
              "highlight-color=#ff00ff", "--material-set", "shade-color=#0000ff"]


def _sphere(folder: Path) -> Path:
    """A UV sphere, x < 0 in material A and x > 0 in B, both white."""
    (folder / "two.mtl").write_text("newmtl A\nKd 1 1 1\nnewmtl B\nKd 1 1 1\n")
    return write_sphere_halves(folder / "two.obj", ("A", "B"), 24, 32, uvs=False)


@pytest.fixture(scope="module")
def halves(tmp_path_factory) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(A's half, B's half) of the picture with A's look and of the picture without it."""
    folder = tmp_path_factory.mktemp("material-render")
    mesh = _sphere(folder)
    (folder / "two tones.ggr").write_bytes(TWO_TONE_GGR)
    pictures = {}
    for name, extra in (("plain", []), ("looked", [*MATERIAL_A, "--material-set",
                                                   f"ramp={folder / 'two tones.ggr'}"])):
        out = folder / f"{name}.png"
        assert main(["render", str(mesh), "-o", str(out), *FLAGS, *extra]) == 0
        image = np.asarray(Image.open(out).convert("RGB")).astype(int)
        pictures[name] = (image[:, :78], image[:, 82:])  # the seam's columns left out
    return pictures


def _share(image: np.ndarray, colour, tolerance: int = 3) -> float:
    target = np.round(np.asarray(colour) * 255)
    return float((np.abs(image - target).max(axis=-1) <= tolerance).mean())


def _mix(tone: float) -> np.ndarray:
    """MToon's mix: the shade colour below the lit colour by the ramp's tone, the shade
    colour times the lit colour (``--shade-mode multiply``, the default)."""
    base = np.asarray(Settings().shading.base_color[:3])
    return tone * base + (1 - tone) * np.asarray(SHADE) * base


def test_the_other_material_is_drawn_as_without_the_look(halves) -> None:
    assert np.array_equal(halves["looked"][1], halves["plain"][1])
    assert not np.array_equal(halves["looked"][0], halves["plain"][0])


def test_the_material_takes_the_ggr_ramp_and_the_shade_colour(halves) -> None:
    a, b = halves["looked"]
    base = np.asarray(Settings().shading.base_color[:3])
    for tone in TONES:  # both of the gradient's tones, mixed with the shade colour
        assert _share(a, _mix(tone)) > 0.02, tone
        assert _share(b, _mix(tone)) == 0
    assert _share(a, base) < 0.001 < 0.2 < _share(b, base)  # the article's lit tone is B's


def _rim(image: np.ndarray) -> float:
    green = (image[..., 1] > image[..., 0] + 60) & (image[..., 1] > image[..., 2] + 60)
    return float(green.mean())


def _highlight(image: np.ndarray) -> float:
    magenta = (image[..., 0] > 200) & (image[..., 2] > 200) & (image[..., 1] < 80)
    return float(magenta.mean())


def test_the_material_takes_the_rim(halves) -> None:
    a, b = halves["looked"]
    assert _rim(a) > 0.01 and _rim(b) == 0


def test_the_material_takes_the_highlight(halves) -> None:
    a, b = halves["looked"]
    assert _highlight(a) > 0.001 and _highlight(b) == 0


def test_the_checks_see_a_rim_and_a_highlight_where_the_scene_has_them(tmp_path: Path) -> None:
    """What the rim and highlight tests look for is there when the scene draws them, on both
    halves (so the "not on B" half of those tests means something)."""
    mesh = _sphere(tmp_path)
    out = tmp_path / "scene.png"
    assert main(["render", str(mesh), "-o", str(out), *FLAGS, "--rim", "0.35", "--rim-color",
                 "#00ff00", "--highlight", "0.04", "--highlight-color", "#ff00ff"]) == 0
    image = np.asarray(Image.open(out).convert("RGB")).astype(int)
    a, b = image[:, :78], image[:, 82:]
    assert _rim(a) > 0.01 and _rim(b) > 0.01
    assert _highlight(a) > 0.001 and _highlight(b) > 0.001
