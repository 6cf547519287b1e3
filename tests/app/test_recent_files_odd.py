"""The recent-files list read as every user file is: a regular file only, never more than
``MAX_RECENT_BYTES``. Something else in its place (a huge sparse file, a FIFO, a folder, a
link to a device) gives an empty list and one sentence, at once; the window then starts as
usual, with an empty Open recent (then holding only the mesh it opens) and at most that one
message about it."""

from __future__ import annotations

import json
import os
import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from test_window import (
    SPOT,
    Viewer,
    display,  # noqa: F401 - a fixture
    start_viewer,  # noqa: F401 - a fixture
)

from celviewer.app.documents.config import MAX_RECENT_BYTES, RecentFiles
from celviewer.app.editing.undo import UndoHistory, take_snapshot
from celviewer.app.loading.loader import MeshLoader
from celviewer.app.messages import Messages
from celviewer.app.panels.ramp_editor import RampEditor
from celviewer.app.state import UiState
from celviewer.app.viewport.input import ViewportInput
from celviewer.options import Settings


def _huge_sparse(path: Path) -> str:
    with path.open("wb") as handle:  # a valid start, then a terabyte of nothing
        handle.write(b'{"recent": ["/a.obj"')
        handle.truncate(1 << 40)
    return "far too large to be a recent-files list"


def _fifo(path: Path) -> str:
    os.mkfifo(path)  # a read of it would wait forever for a writer
    return "is a named pipe (FIFO)"


def _folder(path: Path) -> str:
    path.mkdir()
    (path / "recent-files.json").write_text('{"recent": ["/a.obj"]}')
    return "is a folder"


def _device_link(path: Path) -> str:
    path.symlink_to("/dev/zero")  # never ends
    return "is a character device"


def _just_over(path: Path) -> str:
    path.write_text(json.dumps({"recent": ["/a.obj"], "pad": " " * MAX_RECENT_BYTES}))
    return "far too large to be a recent-files list"


ODD_FILES: dict[str, Callable[[Path], str]] = {
    "huge sparse file": _huge_sparse, "FIFO": _fifo, "folder": _folder,
    "link to /dev/zero": _device_link, "just over the cap": _just_over}


def _load_within(path: Path, seconds: float) -> RecentFiles:
    """``RecentFiles.load(path)`` on a thread, failing the test (not hanging it) if it takes
    longer than ``seconds``."""
    found: list[RecentFiles] = []
    thread = threading.Thread(target=lambda: found.append(RecentFiles.load(path)), daemon=True)
    thread.start()
    thread.join(seconds)
    if thread.is_alive():
        with open(path, "wb"):  # a FIFO's reader waits for a writer: let it go
            pass
        pytest.fail(f"reading the recent-files list took over {seconds} s")
    return found[0]


@pytest.mark.parametrize("odd", list(ODD_FILES))
def test_an_odd_file_gives_an_empty_list_and_one_sentence(tmp_path: Path, odd: str) -> None:
    path = tmp_path / "recent-files.json"
    expected = ODD_FILES[odd](path)
    start = time.monotonic()
    recent = _load_within(path, 10)
    assert time.monotonic() - start < 2
    assert recent.paths == []
    assert recent.problem is not None
    assert recent.problem.startswith("recent-files.json: ") and expected in recent.problem
    assert recent.problem.endswith("Open recent starts empty.")
    assert len(recent.problem.splitlines()) == 1


@pytest.mark.parametrize("content", [None, "", "   \n", "not json", '{"recent": [1, 2]}',
                                     "\ufeff" + '{"recent": ["/a.obj"]}'])
def test_missing_empty_or_damaged_lists_say_nothing(tmp_path: Path, content: str | None) -> None:
    path = tmp_path / "recent-files.json"
    if content is not None:
        path.write_text(content, encoding="utf-8")
    recent = RecentFiles.load(path)
    assert recent.problem is None
    assert recent.paths in ([], ["/a.obj"])


def test_the_state_shows_the_sentence_once(tmp_path: Path) -> None:
    path = tmp_path / "recent-files.json"
    _fifo(path)
    settings = Settings()
    messages = Messages()
    UiState(settings, messages, MeshLoader(), _load_within(path, 10),
            UndoHistory(take_snapshot(settings)), ViewportInput(),
            RampEditor(lambda _path: None, lambda _path: None, None), False)
    shown = [message.text for message in messages.visible()]
    assert len(shown) == 1 and "named pipe" in shown[0], shown


@pytest.mark.window
@pytest.mark.parametrize("odd", ["FIFO", "huge sparse file"])
def test_the_window_starts_with_an_odd_file_in_the_lists_place(
        start_viewer: Callable[..., Viewer], tmp_path: Path, odd: str) -> None:  # noqa: F811
    config = tmp_path / "config" / "celviewer"
    config.mkdir(parents=True)
    ODD_FILES[odd](config / "recent-files.json")
    viewer = start_viewer()  # fails if the window never shows its mesh
    state = viewer.state()
    # the list started empty: it holds only the session's mesh, just opened
    assert state["recent"] == [str(SPOT)]
    about_it = [text for text in state["messages"] if "recent-files" in text]
    assert len(about_it) <= 1, state["messages"]
    assert state["last_error"] is None
    # and the odd file gave way to the list, saved as a small regular file
    assert RecentFiles.load(config / "recent-files.json").paths == [str(SPOT)]


@pytest.mark.window
def test_a_folder_in_the_lists_place_gives_one_message(
        start_viewer: Callable[..., Viewer], tmp_path: Path) -> None:  # noqa: F811
    """Read (refused: a folder) and then saved (refused again, once the session's mesh is
    open): the two sentences share a topic, so the window shows one, the latest."""
    config = tmp_path / "config" / "celviewer"
    config.mkdir(parents=True)
    _folder(config / "recent-files.json")
    state = start_viewer().state()
    about_it = [text for text in state["messages"] if "recent-files" in text]
    assert len(about_it) <= 1, state["messages"]
    assert not about_it or "is a folder" in about_it[0], about_it
    assert state["last_error"] is None
