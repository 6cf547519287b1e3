"""Where ``celviewer render -o`` writes: an existing folder (or a path ending in a separator)
gets each mesh's picture inside it under the mesh's name, never a file named after the folder
beside it; an output whose folder is a loop of symbolic links is refused in one sentence
before anything is rendered, in the CLI and in the window (the screenshot folder)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from celviewer.app.documents.files import write_failure
from celviewer.app.output.screenshots import save_screenshot
from celviewer.cli import main
from celviewer.core.files import TEMP_SUFFIX

CUBE = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n" \
    "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n"
SMALL = ["--size", "32x24", "--msaa", "0"]


def _meshes(folder: Path, *names: str) -> list[str]:
    paths = []
    for name in names:
        path = folder / f"{name}.obj"
        path.write_text(CUBE)
        paths.append(str(path))
    return paths


def _everything(folder: Path) -> set[str]:
    return {str(path.relative_to(folder)) for path in folder.rglob("*")}


@pytest.mark.parametrize("spelling", ["renders", "renders/"])
def test_an_existing_folder_gets_the_picture_inside_it(tmp_path: Path, spelling: str,
                                                       capsys: pytest.CaptureFixture[str],
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "renders").mkdir()
    [mesh] = _meshes(tmp_path, "cow")
    before = _everything(tmp_path)
    assert main(["render", mesh, "-o", spelling, *SMALL]) == 0
    out = capsys.readouterr().out
    assert _everything(tmp_path) - before == {"renders/cow.png"}
    assert out.startswith(f"wrote {Path('renders') / 'cow.png'} ("), out


def test_several_meshes_and_a_turntable_into_a_folder(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "out"
    folder.mkdir()
    meshes = _meshes(tmp_path, "cow", "duck")
    assert main(["render", *meshes, "-o", str(folder), "--jobs", "1", *SMALL]) == 0
    assert main(["render", meshes[0], "-o", str(folder), "--turntable", "2", *SMALL]) == 0
    assert sorted(os.listdir(folder)) == ["cow.gif", "cow.png", "duck.png"]
    # a second call into the same folder is refused, as for any existing file
    assert main(["render", meshes[0], "-o", str(folder), *SMALL]) == 2
    assert "cow.png: already exists" in capsys.readouterr().err


def test_a_folder_named_like_a_picture_is_a_folder(tmp_path: Path) -> None:
    """``-o shots.png --force`` where shots.png is a folder: the picture goes inside it (the
    folder is not replaced, and no sibling file appears)."""
    (tmp_path / "shots.png").mkdir()
    [mesh] = _meshes(tmp_path, "cow")
    assert main(["render", mesh, "-o", str(tmp_path / "shots.png"), "--force", *SMALL]) == 0
    assert (tmp_path / "shots.png").is_dir()
    assert os.listdir(tmp_path / "shots.png") == ["cow.png"]
    assert sorted(os.listdir(tmp_path)) == ["cow.obj", "shots.png"]


def test_a_path_ending_in_a_separator_is_a_folder_to_make(tmp_path: Path) -> None:
    [mesh] = _meshes(tmp_path, "cow")
    assert main(["render", mesh, "-o", str(tmp_path / "new" / "shots") + os.sep, *SMALL]) == 0
    assert os.listdir(tmp_path / "new" / "shots") == ["cow.png"]


@pytest.mark.parametrize("where", ["loop/out.png", "loop/deeper/out.png", "{stem}/../loop/x.png"])
def test_an_output_folder_that_loops_is_one_sentence_before_rendering(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], where: str) -> None:
    (tmp_path / "loop").symlink_to("round")
    (tmp_path / "round").symlink_to("loop")
    [mesh] = _meshes(tmp_path, "cow")
    before = _everything(tmp_path)
    code = main(["render", mesh, "-o", str(tmp_path / where), *SMALL])
    err = capsys.readouterr().err.strip()
    name = Path(where).name
    assert code == 2 and err == (f"celviewer: {name}: cannot be written, because loop is a "
                                 "loop of symbolic links (loop -> round -> loop)."), err
    assert _everything(tmp_path) == before
    assert not any(entry.endswith(TEMP_SUFFIX) for entry in os.listdir(tmp_path))


def test_the_window_words_a_screenshot_folder_that_loops_as_the_cli_does(tmp_path: Path) -> None:
    (tmp_path / "shots").symlink_to("shots")
    with pytest.raises(OSError) as caught:
        save_screenshot(np.zeros((2, 2, 4), np.uint8), str(tmp_path / "shots" / "today"),
                        "cow", keep_alpha=False)
    assert write_failure(tmp_path / "shots" / "today", caught.value) == (
        f"{tmp_path / 'shots' / 'today'}: cannot be written, because shots is a loop of "
        "symbolic links (shots -> shots).")
