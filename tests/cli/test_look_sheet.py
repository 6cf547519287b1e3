"""``celviewer render --look`` repeated: a comparison sheet with a cell per look, each the
picture that look renders alone; a single ``--look`` keeps rendering one picture."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from celviewer.cli import main

SMALL = ["--size", "64x48", "--msaa", "0"]


def pixels(path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGBA"))


@pytest.fixture
def suzanne(meshes_dir) -> str:
    return str(meshes_dir / "suzanne.obj")


def test_three_looks_make_a_sheet_of_three_cells(capsys, tmp_path, suzanne):
    looks = ["article", "mtoon", "anime"]
    argv = [arg for look in looks for arg in ("--look", look)]
    code = main(["render", suzanne, *argv, "-o", str(tmp_path / "sheet.png"), *SMALL])
    assert code == 0 and "3 cells" in capsys.readouterr().out
    sheet = pixels(tmp_path / "sheet.png")
    assert sheet.shape[1] == 3 * 64 and sheet.shape[0] > 48
    cells = [sheet[:48, k * 64:(k + 1) * 64] for k in range(3)]
    for cell, look in zip(cells, looks, strict=True):
        assert main(["render", suzanne, "--look", look, "-o", str(tmp_path / f"{look}.png"),
                     *SMALL]) == 0
        assert np.array_equal(cell, pixels(tmp_path / f"{look}.png")), look
    assert np.any(cells[0] != cells[1]) and np.any(cells[1] != cells[2])


def test_flags_given_with_repeated_looks_win_in_every_cell(capsys, tmp_path, suzanne):
    argv = ["--look", "mtoon", "--look", "anime", "--outline", "0"]
    assert main(["render", suzanne, *argv, "-o", str(tmp_path / "sheet.png"), *SMALL]) == 0
    sheet = pixels(tmp_path / "sheet.png")
    for k, look in enumerate(["mtoon", "anime"]):
        assert main(["render", suzanne, "--look", look, "--outline", "0",
                     "-o", str(tmp_path / f"{look}.png"), *SMALL]) == 0
        assert np.array_equal(sheet[:48, k * 64:(k + 1) * 64], pixels(tmp_path / f"{look}.png"))


def test_a_single_look_renders_one_picture(capsys, tmp_path, suzanne):
    assert main(["render", suzanne, "--look", "anime", "-o", str(tmp_path / "one.png"),
                 *SMALL]) == 0
    assert pixels(tmp_path / "one.png").shape[:2] == (48, 64)
