"""Golden-image comparison in the manner of f3d's and pygfx's image tests.

A baseline lives in ``tests/baselines/NAME.png``. An image matches when at most
``MAX_BAD_FRACTION`` of its pixels differ from the baseline by more than
``CHANNEL_TOLERANCE`` in any channel: enough slack for llvmpipe versions to
rasterise a few edge pixels differently, far too little to hide a wrong band,
a missing outline or a wrong colour. A missing baseline is written and the test
fails (so a new baseline is looked at before it is trusted); a mismatch saves
the output and a diff image to ``tests/output/``.
Set ``CELVIEWER_UPDATE_BASELINES=1`` to rewrite baselines after a deliberate change.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

BASELINE_DIR = Path(__file__).parent / "baselines"
OUTPUT_DIR = Path(__file__).parent / "output"
CHANNEL_TOLERANCE = 8  # out of 255
MAX_BAD_FRACTION = 0.004


def compare_to_baseline(name: str, image: np.ndarray) -> None:
    baseline_path = BASELINE_DIR / f"{name}.png"
    if os.environ.get("CELVIEWER_UPDATE_BASELINES") == "1" or not baseline_path.exists():
        existed = baseline_path.exists()
        BASELINE_DIR.mkdir(parents=True, exist_ok=True)
        Image.fromarray(image, "RGBA").save(baseline_path)
        if not existed:
            pytest.fail(f"no baseline for {name}: wrote {baseline_path}; look at it, then re-run")
        return
    baseline = np.asarray(Image.open(baseline_path).convert("RGBA"))
    if baseline.shape != image.shape:
        _save_failure(name, image, None)
        pytest.fail(f"{name}: size {image.shape[1]}x{image.shape[0]} differs from the baseline's "
                    f"{baseline.shape[1]}x{baseline.shape[0]}")
    difference = np.abs(image.astype(np.int16) - baseline.astype(np.int16)).max(axis=2)
    bad = difference > CHANNEL_TOLERANCE
    fraction = float(bad.mean())
    if fraction > MAX_BAD_FRACTION:
        diff_path = _save_failure(name, image, bad)
        pytest.fail(f"{name}: {fraction:.2%} of pixels differ by more than {CHANNEL_TOLERANCE}/255 "
                    f"(allowed {MAX_BAD_FRACTION:.2%}); see {diff_path}")


def _save_failure(name: str, image: np.ndarray, bad: np.ndarray | None) -> Path:
    OUTPUT_DIR.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image, "RGBA").save(OUTPUT_DIR / f"{name}.png")
    diff_path = OUTPUT_DIR / f"{name}-diff.png"
    if bad is not None:
        diff = np.zeros((*bad.shape, 3), dtype=np.uint8)
        diff[..., :] = (image[..., :3] // 3)
        diff[bad] = (255, 0, 255)
        Image.fromarray(diff, "RGB").save(diff_path)
    return diff_path
