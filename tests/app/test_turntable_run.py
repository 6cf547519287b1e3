"""The window's Turntable...: a frame per step with the window's renderer, the file
encoded on a thread, Cancel leaving nothing behind (the run without the window)."""

from __future__ import annotations

import pytest
from PIL import Image

from celviewer.app.output.turntable import TurntableRun
from celviewer.core.io import load_mesh
from celviewer.options import Settings

pytestmark = pytest.mark.gl


@pytest.fixture
def suzanne(renderer, meshes_dir):
    mesh = load_mesh(meshes_dir / "suzanne.obj")
    renderer.set_mesh(mesh)
    return mesh


def _settings(folder) -> Settings:
    settings = Settings()
    settings.export.folder = str(folder)
    settings.view.msaa = 0
    return settings


def test_frames_between_ui_frames_then_one_file(tmp_path, renderer, suzanne):
    settings = _settings(tmp_path)
    run = TurntableRun.start(settings, suzanne, (64, 48), 6, ".gif")
    settings.view.background = (1.0, 0.0, 0.0, 1.0)  # edits after the start do not count
    for done in range(1, 7):
        assert run.status == "rendering"
        run.step(renderer)
        assert len(run.frames) == done or run.status == "encoding"
    run.wait(30)
    assert run.status == "done" and run.error is None
    assert run.path == tmp_path / "suzanne-turntable-0001.gif"
    gif = Image.open(run.path)
    assert gif.n_frames == 6 and gif.size == (64, 48) and gif.info["loop"] == 0
    assert gif.convert("RGB").getpixel((0, 0)) == (178, 178, 178)
    # the next run takes the next free name
    second = TurntableRun.start(settings, suzanne, (64, 48), 2, ".webp")
    assert second.path.name == "suzanne-turntable-0001.webp"


def test_cancel_writes_nothing(tmp_path, renderer, suzanne):
    run = TurntableRun.start(_settings(tmp_path), suzanne, (64, 48), 8, ".png")
    run.step(renderer)
    run.step(renderer)
    run.cancel()
    assert run.status == "cancelled" and not run.busy
    run.step(renderer)  # a late step does nothing
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("folder_lost", [False, True])
def test_the_end_of_the_encoding_wakes_the_window_once_its_status_is_final(
        tmp_path, renderer, suzanne, folder_lost):
    """The window sleeps between frames; the encoding thread's end must ask it for the frame
    that reports the file. A wake before the status is final (or none) left the window
    asleep with the run 'encoding' (shift+F12 timed out so in a loaded run)."""
    folder = tmp_path / "out"
    settings = _settings(folder)
    statuses: list[str] = []
    run = TurntableRun.start(settings, suzanne, (32, 24), 2, ".gif",
                             on_end=lambda: statuses.append(run.status))
    run.step(renderer)
    if folder_lost:  # the write fails: the end is a failure, and it wakes the window too
        folder.rmdir()
        folder.write_text("")
    run.step(renderer)
    run.wait(60)
    assert statuses == ["failed" if folder_lost else "done"]
