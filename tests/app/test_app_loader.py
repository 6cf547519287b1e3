"""Background mesh loading: results come back on poll, stale ones are dropped."""

from __future__ import annotations

import threading
import time

from celviewer.app.loading.loader import LoadResult, MeshLoader, describe_failure
from celviewer.core.errors import MeshLoadError


def wait_for(loader: MeshLoader, timeout: float = 60.0) -> LoadResult:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        result = loader.poll()
        if result is not None:
            return result
        time.sleep(0.01)
    raise AssertionError("the load did not finish")


def loading_threads() -> list[threading.Thread]:
    """The loader's threads still running (each request runs on one of its own)."""
    return [thread for thread in threading.enumerate()
            if thread.name.startswith("mesh-load-") and thread.is_alive()]


def wait_loads_finished(timeout: float = 300.0) -> None:
    """Wait until no loading thread runs: what a finished load hands over has arrived."""
    deadline = time.monotonic() + timeout
    while loading_threads():
        assert time.monotonic() < deadline, "a loading thread is stuck"
        time.sleep(0.01)


def test_a_mesh_loads_in_the_background(data_dir):
    loader = MeshLoader()
    job = loader.open(str(data_dir / "meshes" / "suzanne.obj"), None, 60.0)
    assert loader.busy and job.name == "suzanne.obj" and job.elapsed >= 0
    result = wait_for(loader)
    assert result.error is None and result.mesh is not None
    assert result.mesh.triangle_count > 0
    assert not loader.busy and loader.poll() is None


def test_a_broken_file_gives_one_sentence_naming_it(tmp_path):
    broken = tmp_path / "broken.obj"
    broken.write_text("v 1 2\nf 1 2 3 4 5\nthis is not an obj\n")
    loader = MeshLoader()
    loader.open(str(broken), None, 60.0)
    result = wait_for(loader)
    assert result.mesh is None
    assert result.error is not None and result.error.startswith("broken.obj")


def test_only_the_newest_request_counts(data_dir, tmp_path):
    loader = MeshLoader()
    loader.open(str(tmp_path / "missing.obj"), None, 60.0)
    newest = loader.open(str(data_dir / "meshes" / "suzanne.obj"), None, 60.0)
    result = wait_for(loader)
    assert result.job == newest and result.mesh is not None
    wait_loads_finished()  # the older request's result has come (and gone)
    assert loader.poll() is None


def test_rebuilding_creases_does_not_reread_the_file(data_dir, tmp_path):
    copy = tmp_path / "fandisk.obj"
    copy.write_bytes((data_dir / "meshes" / "fandisk.obj").read_bytes())
    loader = MeshLoader()
    loader.open(str(copy), None, 60.0)
    smooth = wait_for(loader).mesh
    assert smooth is not None
    copy.unlink()
    loader.rebuild(smooth.source, 0.0)
    result = wait_for(loader)
    assert result.job.kind == "crease" and result.mesh is not None
    assert len(result.mesh.positions) != len(smooth.positions)


def test_failures_always_read_as_a_sentence():
    assert describe_failure("a/cow.obj", MeshLoadError("cow.obj: bad.")) == "cow.obj: bad."
    assert describe_failure("a/cow.obj", MemoryError()) == \
        "cow.obj: is too large to load into memory."
    assert describe_failure("a/cow.obj", ValueError("odd\nmore")) == \
        "cow.obj: could not be loaded (odd)."


def test_the_loader_says_what_it_is_doing(data_dir):
    loader = MeshLoader()
    loader.open(str(data_dir / "meshes" / "suzanne.obj"), None, 60.0)
    assert loader.stage in ("starting", "reading the file", "building 968 triangles")
    assert wait_for(loader).mesh is not None
    assert loader.stage == "building 968 triangles"
