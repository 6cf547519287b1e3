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
