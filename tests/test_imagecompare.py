"""The golden comparison itself: what it lets through and what it writes when it fails."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import imagecompare
from imagecompare import allowed_bad_pixels, compare_images, compare_to_baseline

BASELINES = Path(__file__).parent / "baselines"


def baseline(name: str = "2.2-cel-directional-pixel") -> np.ndarray:
    return np.asarray(Image.open(BASELINES / f"{name}.png").convert("RGBA"))


def fails(reference: np.ndarray, image: np.ndarray) -> bool:
    _, bad, mesh = compare_images(reference, image)
    return bad > allowed_bad_pixels(mesh)


def test_a_three_percent_darker_mesh_fails():
    reference = baseline()
    mesh = (reference[..., :3] != reference[0, 0, :3]).any(axis=2)
    darker = reference.copy()
    darker[mesh, :3] = np.rint(reference[mesh, :3] * 0.97).astype(np.uint8)
    assert fails(reference, darker)


def test_a_missing_two_pixel_arc_fails():
    """Twelve pixels of a 2 px line painted over with the fill beside them."""
    reference = baseline("2.4-outline-thick-suzanne")
    image = reference.copy()
    outline = np.argwhere(reference[..., :3].astype(int).sum(axis=2) < 200)
    rows = outline[:6]
    for y, x in rows:
        image[y, x:x + 2] = reference[0, 0]
    assert fails(reference, image)


def test_rounding_noise_passes():
    reference = baseline()
    noisy = reference.copy()
    noisy[..., :3] = np.clip(noisy[..., :3].astype(int) + 1, 0, 255).astype(np.uint8)  # 1/255
    noisy[60, 80, :3] = 0  # and one pixel rasterised otherwise
    assert not fails(reference, noisy)


@pytest.fixture
def baseline_dir(tmp_path, monkeypatch) -> Path:
    monkeypatch.setattr(imagecompare, "BASELINE_DIR", tmp_path)
    monkeypatch.delenv(imagecompare.UPDATE_VARIABLE, raising=False)
    return tmp_path


def test_a_missing_baseline_writes_the_image_and_fails_every_time(baseline_dir):
    image = baseline()
    for _ in range(2):
        with pytest.raises(pytest.fail.Exception, match="no baseline"):
            compare_to_baseline("new-case", image)
        assert (baseline_dir / "new-case.actual.png").exists()
        assert not (baseline_dir / "new-case.png").exists()


def test_a_mismatch_writes_the_image_and_a_diff_beside_the_baseline(baseline_dir):
    reference = baseline()
    Image.fromarray(reference, "RGBA").save(baseline_dir / "case.png")
    changed = reference.copy()
    changed[40:60, 60:100, :3] = (255, 0, 0)
    for _ in range(2):
        with pytest.raises(pytest.fail.Exception, match="mesh pixels differ"):
            compare_to_baseline("case", changed)
    assert np.array_equal(np.asarray(Image.open(baseline_dir / "case.actual.png")), changed)
    diff = np.asarray(Image.open(baseline_dir / "case.diff.png"))
    assert (diff[50, 80] == (255, 0, 255)).all()
    compare_to_baseline("case", reference)  # a match clears the leftovers
    assert not (baseline_dir / "case.actual.png").exists()
    assert not (baseline_dir / "case.diff.png").exists()


def test_regenerating_writes_the_baseline(baseline_dir, monkeypatch):
    monkeypatch.setenv(imagecompare.UPDATE_VARIABLE, "1")
    compare_to_baseline("case", baseline())
    assert (baseline_dir / "case.png").exists()


def test_an_uncommitted_baseline_fails(baseline_dir):
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    subprocess.run(["git", "init", "-q", str(baseline_dir)], check=True)
    image = baseline()
    Image.fromarray(image, "RGBA").save(baseline_dir / "case.png")
    with pytest.raises(pytest.fail.Exception, match="not committed"):
        compare_to_baseline("case", image)
    subprocess.run(["git", "-C", str(baseline_dir), "add", "case.png"], check=True)
    compare_to_baseline("case", image)
