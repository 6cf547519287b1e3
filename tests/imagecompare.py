"""Golden-image comparison on the mesh's own pixels.

A baseline lives in ``tests/baselines/NAME.png``. The pixels compared are the mesh's: those
that differ from the background (the baseline's corner pixel) in the baseline or in the new
image, so a mesh that covers 13-24 % of a 160x120 picture is not diluted by the background.
A mesh pixel is bad when any channel differs by more than ``CHANNEL_TOLERANCE``; the image
matches when at most ``MAX_BAD_FRACTION`` of the mesh pixels are bad.

How the numbers were chosen (tools/mutate.py plants the bugs; docs/mutations.md has a run):

- llvmpipe noise: every golden rendered with ``LP_NATIVE_VECTOR_WIDTH=128`` (SSE instead of
  AVX), ``LP_NUM_THREADS=1`` and ``LP_NUM_THREADS=0`` is bit-identical to the default render
  (0 pixels differ). Across the project's own history the largest drift of an unchanged look
  was 1 pixel of 2448 mesh pixels (0.04 %, a positional-light rounding change) and 1 pixel
  off by 1/255 (MSAA resolve).
- the smallest planted bugs: every tone 3 % darker changes 1080-3078 mesh pixels by 3-8/255
  (0 by more than 8/255, which is why the old 8/255 tolerance passed it); a one-texel band
  error (``floor(d*(N-1))``) 14-244 pixels (0.45-8 %); the missing boundary arcs under
  suzanne's eyes at 6 px 72 pixels (1.6 %). A missing 2 px boundary arc is a few pixels in
  a golden; ``test_expectations.py`` measures it on open meshes at a known width.

So 2/255 per channel sits between rounding (1/255) and a 3 % tone shift (3/255 and up), and
0.1 % of the mesh (2-5 pixels here) sits 2.5x above the noise and 4.5x below the smallest bug.

A missing or mismatching baseline writes ``NAME.actual.png`` and ``NAME.diff.png`` next to
it and fails, every run, until a baseline is written and committed: in a git checkout a
baseline that git does not track fails too. After a deliberate change of look, regenerate
with ``CELVIEWER_UPDATE_BASELINES=1 .venv/bin/python -m pytest tests/test_golden.py`` (``-k``
to pick cases), look at the new images, and commit them with a message that says why.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

BASELINE_DIR = Path(__file__).parent / "baselines"
CHANNEL_TOLERANCE = 2  # out of 255: above the 1/255 of rounding, below a 3 % tone shift
MAX_BAD_FRACTION = 0.001  # of the mesh pixels: noise 0-0.04 %, the smallest bug 0.45 %
UPDATE_VARIABLE = "CELVIEWER_UPDATE_BASELINES"


def mesh_mask(baseline: np.ndarray, image: np.ndarray) -> np.ndarray:
    """Pixels that are not the background in either image (background: the baseline's
    top-left pixel, which no golden scene covers)."""
    background = baseline[0, 0].astype(np.int16)
    return ((baseline.astype(np.int16) != background).any(axis=2)
            | (image.astype(np.int16) != background).any(axis=2))


def compare_images(baseline: np.ndarray, image: np.ndarray) -> tuple[np.ndarray, int, int]:
    """(bad pixel mask, bad count, mesh pixel count) of ``image`` against ``baseline``."""
    mask = mesh_mask(baseline, image)
    difference = np.abs(image.astype(np.int16) - baseline.astype(np.int16)).max(axis=2)
    bad = mask & (difference > CHANNEL_TOLERANCE)
    return bad, int(bad.sum()), int(mask.sum())


def allowed_bad_pixels(mesh_pixels: int) -> int:
    return math.floor(MAX_BAD_FRACTION * mesh_pixels)


def compare_to_baseline(name: str, image: np.ndarray) -> None:
    baseline_path = BASELINE_DIR / f"{name}.png"
    actual_path = BASELINE_DIR / f"{name}.actual.png"
    diff_path = BASELINE_DIR / f"{name}.diff.png"
    if os.environ.get(UPDATE_VARIABLE) == "1":
        BASELINE_DIR.mkdir(parents=True, exist_ok=True)
        Image.fromarray(image, "RGBA").save(baseline_path)
        actual_path.unlink(missing_ok=True)
        diff_path.unlink(missing_ok=True)
        return
    if not baseline_path.exists():
        Image.fromarray(image, "RGBA").save(actual_path)
        pytest.fail(f"no baseline for {name}: wrote {actual_path}; look at it, then regenerate "
                    f"with {UPDATE_VARIABLE}=1 and commit the baseline")
    baseline = np.asarray(Image.open(baseline_path).convert("RGBA"))
    if baseline.shape != image.shape:
        Image.fromarray(image, "RGBA").save(actual_path)
        pytest.fail(f"{name}: size {image.shape[1]}x{image.shape[0]} differs from the baseline's "
                    f"{baseline.shape[1]}x{baseline.shape[0]}; wrote {actual_path}")
    bad, count, mesh_pixels = compare_images(baseline, image)
    if count > allowed_bad_pixels(mesh_pixels):
        Image.fromarray(image, "RGBA").save(actual_path)
        _save_diff(diff_path, image, bad)
        pytest.fail(f"{name}: {count} of {mesh_pixels} mesh pixels differ by more than "
                    f"{CHANNEL_TOLERANCE}/255 (allowed {allowed_bad_pixels(mesh_pixels)}, "
                    f"{MAX_BAD_FRACTION:.1%}); see {actual_path} and {diff_path}")
    actual_path.unlink(missing_ok=True)
    diff_path.unlink(missing_ok=True)
    untracked = _untracked(baseline_path)
    if untracked:
        pytest.fail(f"{name}: the baseline {baseline_path} is not committed ({untracked})")


def _save_diff(path: Path, image: np.ndarray, bad: np.ndarray) -> None:
    """The new image dimmed to a third, the bad pixels in magenta."""
    diff = (image[..., :3] // 3).astype(np.uint8)
    diff[bad] = (255, 0, 255)
    Image.fromarray(diff, "RGB").save(path)


def _untracked(path: Path) -> str | None:
    """Why git does not hold ``path`` as committed, or None (also outside a git checkout)."""
    git = shutil.which("git")
    if git is None:
        return None
    inside = subprocess.run([git, "rev-parse", "--is-inside-work-tree"], cwd=path.parent,
                            capture_output=True, text=True, check=False)
    if inside.stdout.strip() != "true":
        return None
    tracked = subprocess.run([git, "ls-files", "--error-unmatch", path.name], cwd=path.parent,
                             capture_output=True, text=True, check=False)
    return None if tracked.returncode == 0 else "git does not track it: git add it and commit"
