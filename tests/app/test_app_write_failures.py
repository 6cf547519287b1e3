"""What the window says when the OS refuses a write (the recent-files list, a screenshot, a
turntable, the last session): the sentence the CLI gives for the same error
(``core.files.write_problem``), naming the file or folder, never the bare ``strerror``."""

from __future__ import annotations

import errno
from pathlib import Path

import numpy as np
import pytest

from celviewer.app.documents.config import RecentFiles
from celviewer.app.documents.files import write_failure
from celviewer.app.editing.undo import UndoHistory, take_snapshot
from celviewer.app.loading.loader import MeshLoader
from celviewer.app.messages import Messages
from celviewer.app.output.screenshots import save_screenshot
from celviewer.app.output.turntable import start_turntable
from celviewer.app.panels.ramp_editor import RampEditor
from celviewer.app.state import UiState
from celviewer.app.viewport.input import ViewportInput
from celviewer.core.errors import shown_name
from celviewer.core.io import load_mesh
from celviewer.options import Settings


def _state(tmp_path: Path, settings: Settings) -> UiState:
    return UiState(settings, Messages(), MeshLoader(), RecentFiles(tmp_path / "recent.json"),
                   UndoHistory(take_snapshot(settings)), ViewportInput(),
                   RampEditor(lambda _path: None, lambda _path: None, None), False)


def test_the_recent_files_list_in_a_folders_place(tmp_path: Path) -> None:
    store = tmp_path / "recent-files.json"
    store.mkdir()
    recent = RecentFiles(store, ["/a.obj"])
    with pytest.raises(OSError) as caught:
        recent.save()
    text = recent.save_problem(caught.value)
    # the name as messages show it: a temporary folder's path can pass their 80 characters
    assert text == (f"The recent-files list was not saved: {shown_name(str(store))}: is a "
                    "folder; name a file to write.")


def test_a_full_disk_is_quoted_as_the_os_says_it(tmp_path: Path) -> None:
    error = OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "last-session.json"))
    assert write_failure(tmp_path / "last-session.json", error) == (
        f"{shown_name(str(tmp_path / 'last-session.json'))}: cannot be written (No space left "
        "on device).")


def test_a_screenshot_folder_that_is_a_file(tmp_path: Path) -> None:
    blocker = tmp_path / "shots"
    blocker.write_text("not a folder")
    with pytest.raises(OSError) as caught:
        save_screenshot(np.zeros((2, 2, 4), np.uint8), str(blocker / "today"), "cow",
                        keep_alpha=False)
    assert write_failure(blocker / "today", caught.value) == (
        f"{blocker / 'today'}: cannot be written, because shots is a file, not a folder.")
    assert blocker.read_text() == "not a folder"


def test_a_turntable_into_a_file_says_why_it_cannot_start(tmp_path: Path,
                                                          meshes_dir: Path) -> None:
    blocker = tmp_path / "exports"
    blocker.write_text("")
    settings = Settings()
    settings.export.folder = str(blocker)
    state = _state(tmp_path, settings)
    state.mesh = load_mesh(meshes_dir / "suzanne.obj")
    start_turntable(state, (32, 24))
    assert state.turntable is None
    assert state.messages.last_error == (
        f"The turntable cannot start: {blocker}: cannot be written, because exports is a "
        "file, not a folder.")


def test_the_window_says_why_a_screenshot_was_not_saved(tmp_path: Path, monkeypatch) -> None:
    """The Screenshot button's path: the OS's refusal as write_failure says it, and a render
    that failed as its own sentence (both kinds of pass, plain and render passes)."""
    from celviewer.app.output import controller as output
    from celviewer.core.errors import CelviewerError

    blocker = tmp_path / "shots"
    blocker.write_text("not a folder")
    settings = Settings()
    settings.export.folder = str(blocker / "today")
    state = _state(tmp_path, settings)
    state.mesh = load_mesh(Path(__file__).parents[1] / "data" / "meshes" / "suzanne.obj")
    monkeypatch.setattr(output, "screenshot_pixels",
                        lambda *_args: (np.zeros((2, 2, 4), np.uint8), False))
    shots = output.OutputController(None, None, None, state, lambda: (2, 2), lambda: None)
    shots.request_screenshot()
    shots.end_frame(previewing=False)
    assert state.messages.last_error == (
        f"The screenshot was not saved: {blocker / 'today'}: cannot be written, because shots "
        "is a file, not a folder.")

    def broken(*_args):
        raise CelviewerError("the framebuffer is incomplete")

    monkeypatch.setattr(output, "pass_screenshot_files", broken)
    settings.export.passes = ["color", "lines"]
    shots.request_screenshot()
    shots.end_frame(previewing=False)
    assert state.messages.last_error == "The screenshot failed: the framebuffer is incomplete"
    assert blocker.read_text() == "not a folder"
