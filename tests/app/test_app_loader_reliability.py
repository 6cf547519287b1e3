"""The window's loading thread meets the inputs the CLI meets: the same sentence, the shown mesh
kept, the thread never stuck, and a load that can be cancelled."""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

import pytest
from test_app_loader import wait_loads_finished

from celviewer.app.loading.loader import MeshLoader
from celviewer.app.messages import Messages
from celviewer.core.errors import CelviewerError
from celviewer.core.io import read_mesh, reading


def _wait(loader: MeshLoader, timeout: float = 300.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        result = loader.poll()
        if result is not None:
            return result
        time.sleep(0.01)
    raise AssertionError("the load did not finish: the loading thread is stuck")


def _make(tmp_path: Path, kind: str) -> Path:
    if kind == "fifo":
        path = tmp_path / "pipe.obj"
        os.mkfifo(path)
    elif kind == "sparse":
        path = tmp_path / "vast.off"
        with path.open("wb") as handle:
            handle.write(b"OFF\n3 1 0\n")
            handle.truncate(10**12)
    elif kind == "endless ply header":
        path = tmp_path / "vast.ply"
        with path.open("wb") as handle:
            handle.write(b"ply\nformat ascii 1.0\ncomment scanned\n")
            handle.truncate(10**12)
    elif kind == "invalid ply header":
        path = tmp_path / "typo.ply"
        path.write_bytes(b"ply\nformat ascii 1.0\n\nelement vertex 3\nproperty float x\n"
                         b"propety float y\nend_header\n0 0\n1 0\n0 1\n")
    elif kind == "device":
        path = tmp_path / "zero.ply"
        path.symlink_to("/dev/zero")
    else:
        path = tmp_path / "zero.obj"
        path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 0 1 2\nf 1 2 3\n")
    return path


@pytest.mark.parametrize("kind", ["fifo", "sparse", "device", "index 0", "endless ply header",
                                  "invalid ply header"])
def test_the_loader_gives_the_cli_sentence_and_is_never_stuck(tmp_path: Path, kind: str) -> None:
    path = _make(tmp_path, kind)
    with pytest.raises(CelviewerError) as caught:
        read_mesh(path)
    loader = MeshLoader()
    loader.open(str(path), None, 60.0)
    result = _wait(loader)
    assert result.mesh is None and result.error == str(caught.value)
    if kind == "endless ply header":  # read only up to the limit, in both
        assert "its PLY header never ends" in result.error, result.error
    if kind == "invalid ply header":
        assert "line 6 of its header starts with 'propety'" in result.error, result.error


def test_the_loader_reads_a_ply_header_with_blank_lines_as_the_cli(tmp_path: Path) -> None:
    path = tmp_path / "spaced.ply"
    path.write_bytes(b"ply\n\ncomment edited by hand\nformat ascii 1.0\n \t\nelement vertex 3\n"
                     b"property float x\nproperty float y\nproperty float z\n\nelement face 1\n"
                     b"property list uchar int vertex_indices\n\nend_header\n"
                     b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    loader = MeshLoader()
    loader.open(str(path), None, 60.0)
    result = _wait(loader)
    assert result.error is None and result.mesh is not None
    assert len(result.mesh.source.faces) == len(read_mesh(path).faces) == 1


def test_a_load_can_be_cancelled(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                 data_dir: Path) -> None:
    release = threading.Event()
    real = reading.read_mesh

    def slow(path: str, texture: str | None = None):
        release.wait(30)
        return real(path, texture)

    monkeypatch.setattr(reading, "read_mesh", slow)  # where the loader's read_source reads
    loader = MeshLoader()
    job = loader.open(str(data_dir / "meshes" / "suzanne.obj"), None, 60.0)
    assert loader.busy
    assert loader.cancel() is job
    assert not loader.busy and loader.poll() is None and loader.stage == ""
    assert loader.cancel() is None  # nothing left to cancel
    release.set()
    wait_loads_finished()
    assert loader.poll() is None  # the cancelled result is dropped when it arrives
    # and the next load goes through
    monkeypatch.setattr(reading, "read_mesh", real)
    loader.open(str(data_dir / "meshes" / "suzanne.obj"), None, 60.0)
    assert _wait(loader).mesh is not None


def test_window_messages_are_escaped_and_cut() -> None:
    messages = Messages()
    messages.error("bad\nname\x1b]0;title\x07.obj: is broken.")
    messages.info("x" * 10_000)
    texts = [m.text for m in messages.visible()]
    assert texts[0] == "bad\\nname\\x1b]0;title\\x07.obj: is broken."
    assert len(texts[1]) < 600 and "\n" not in texts[1]


@pytest.mark.parametrize("name", ["pipe.json", "pipe.png"])
def test_a_dropped_fifo_is_classified_without_waiting(tmp_path: Path, name: str) -> None:
    """The window looks into a dropped .json or .png to tell sessions from ramps and ramps
    from textures; a FIFO (or /dev/zero) under such a name must not block the window."""
    from celviewer.app.documents.files import dropped_file_kind

    fifo = tmp_path / name
    os.mkfifo(fifo)
    zero = tmp_path / ("zero" + Path(name).suffix)
    zero.symlink_to("/dev/zero")
    for path in (fifo, zero):
        outcome: list = []
        worker = threading.Thread(target=lambda p=path, out=outcome: out.append(
            dropped_file_kind(str(p), (".obj",))), daemon=True)
        worker.start()
        worker.join(10)
        assert outcome, f"classifying {path.name} blocked"
        assert outcome[0] in ("ramp", "texture")
