"""The write gate that Ctrl-C shuts: once ``stop_writes`` has run, no save creates or
completes a file, in this process or in a spawned worker that shares the gate, and a save
under way leaves no temporary file."""

from __future__ import annotations

import multiprocessing
import threading
from pathlib import Path

import pytest

from celviewer.core import files
from celviewer.core.files import (
    TEMP_SUFFIX,
    WriteGate,
    WritesStopped,
    atomic_write_bytes,
    shared_write_gate,
    stop_writes,
    use_write_gate,
)


@pytest.fixture(autouse=True)
def own_gate(monkeypatch: pytest.MonkeyPatch) -> None:
    """Each test shuts a gate of its own, never the one the rest of the suite writes through
    (put back as it was: use_write_gate would shut it after this test's stop_writes)."""
    monkeypatch.setattr(files, "_GATE", WriteGate())


def test_after_stop_writes_no_file_is_written_and_none_is_left(tmp_path: Path) -> None:
    atomic_write_bytes(tmp_path / "before.png", b"x")
    stop_writes()
    with pytest.raises(WritesStopped):
        atomic_write_bytes(tmp_path / "after.png", b"x")
    with pytest.raises(WritesStopped):
        atomic_write_bytes(tmp_path / "new-folder" / "after.png", b"x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["before.png"]


def test_a_save_under_way_is_not_completed(tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """Ctrl-C while the temporary file is being written: the temporary file goes (it is
    removed by stop_writes) and the save is refused when it comes to put the file in place."""
    writing, stopped = threading.Event(), threading.Event()
    real_fsync = files.os.fsync

    def slow_fsync(fd: int) -> None:
        writing.set()
        stopped.wait(5)
        real_fsync(fd)

    monkeypatch.setattr(files.os, "fsync", slow_fsync)
    outcome: list[BaseException] = []

    def save() -> None:
        try:
            atomic_write_bytes(tmp_path / "out.png", b"picture")
        except BaseException as error:  # WritesStopped is a BaseException
            outcome.append(error)

    thread = threading.Thread(target=save)
    thread.start()
    assert writing.wait(5)
    stop_writes()
    assert not any(p.name.endswith(TEMP_SUFFIX) for p in tmp_path.iterdir())
    stopped.set()
    thread.join(5)
    assert len(outcome) == 1 and isinstance(outcome[0], WritesStopped)
    assert list(tmp_path.iterdir()) == []


def test_a_gate_put_in_place_after_stop_writes_is_shut_too() -> None:
    stop_writes()
    fresh = WriteGate()
    use_write_gate(fresh)
    assert fresh.is_shut


def _worker_save(gate: WriteGate, target: str, done: multiprocessing.Queue) -> None:
    use_write_gate(gate)
    try:
        atomic_write_bytes(target, b"x")
        done.put("written")
    except WritesStopped:
        done.put("stopped")


def test_a_worker_sharing_the_gate_stops_when_its_parent_shuts_it(tmp_path: Path) -> None:
    context = multiprocessing.get_context("spawn")
    gate = shared_write_gate(context)
    use_write_gate(gate)
    stop_writes()
    done = context.Queue()
    worker = context.Process(target=_worker_save, args=(gate, str(tmp_path / "w.png"), done))
    worker.start()
    try:
        assert done.get(timeout=30) == "stopped"
    finally:
        worker.join(30)
    assert list(tmp_path.iterdir()) == []
