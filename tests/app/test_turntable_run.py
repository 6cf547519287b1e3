"""The window's Turntable...: a frame per step with the window's renderer, the file
encoded on a thread, Cancel leaving nothing behind (the run without the window)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image

from celviewer.app.messages import Messages
from celviewer.app.output.controller import OutputController
from celviewer.app.output.turntable import TurntableRun
from celviewer.core.io import load_mesh
from celviewer.core.io.opening import opening_look
from celviewer.core.render.offscreen import render_image
from celviewer.export.turntable import turned_settings
from celviewer.options import Settings

from paths import DATA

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


UV_TEST = DATA / "vrm" / "vrmspec_mtoon_uv_animation_test" / \
    "VRMC_materials_mtoon_UV_Animation_Test.vrm"


def test_a_turntable_from_the_window_starts_at_the_moment_on_screen(tmp_path, renderer):
    """The window's animation clock has played 0.5 s past export.time 0.2: Shift+F12's run
    starts at 0.7 (its first frame is the still at 0.7, not at 0.2) and moves on a frame a
    frame, as ``celviewer render --turntable`` does."""
    mesh = load_mesh(UV_TEST)
    renderer.set_mesh(mesh)
    settings = opening_look(Settings(), mesh.source)
    settings.export.folder = str(tmp_path)
    settings.export.time = 0.2
    settings.export.fps = 4.0
    settings.view.msaa = 0
    state = SimpleNamespace(mesh=mesh, settings=settings, screenshot_at_window_size=False,
                            turntable=None, turntable_frames=16, turntable_format=".png",
                            messages=Messages())
    output = OutputController(None, None, renderer, state,  # type: ignore[arg-type]
                              lambda: (64, 48), lambda: None, elapsed=lambda: 0.5)
    state.settings.export.size = (64, 48)
    output.start_turntable()
    run = state.turntable
    assert run is not None, state.messages.last_error
    run.step(renderer)
    run.step(renderer)
    first, second = (frame.astype(int) for frame in run.frames)
    run.cancel()

    def still(seconds: float, degrees: float) -> np.ndarray:
        at = turned_settings(settings, degrees)
        at.export.size = (64, 48)
        at.export.time = seconds
        return render_image(at, None, (64, 48), renderer=renderer).astype(int)

    assert np.array_equal(first, still(0.7, 0.0)), "the first frame is not the moment on screen"
    assert (np.abs(first - still(0.2, 0.0)).max(axis=2) > 8).sum() > 20  # the test can tell
    assert np.array_equal(second, still(0.7 + 1 / 4.0, 22.5)), "the second is not a frame later"
    assert (np.abs(second - still(0.7, 22.5)).max(axis=2) > 8).sum() > 20
    assert settings.export.time == 0.2  # the clock is not written into the look
