"""Large meshes load in a child process (issue 16): the same results as the loading thread,
arrays handed back through shared memory without a copy, failures as the same sentence,
Cancel and newer requests kill the child, and nothing is left in shared memory."""

from __future__ import annotations

import os
import pickle
import time
from pathlib import Path

import numpy as np
import pytest
from test_app_loader import wait_loads_finished

from celviewer.app.loading import load_process
from celviewer.app.loading.loader import LoadResult, MeshLoader
from celviewer.bench.meshes import displaced_sphere
from celviewer.core.io import load_mesh

from paths import DATA

BUNNY = DATA / "golden" / "bunny.ply"


def _leftovers() -> list[str]:
    prefix = f"celviewer-load-{os.getpid()}-"
    return [name for name in os.listdir(load_process.SHARED_DIR) if name.startswith(prefix)]


#: Deadlines are hang guards, not speeds: a niced child on a busy machine starts slowly.
DEADLINE = 600.0


def _left_behind(timeout: float = DEADLINE) -> list[str]:
    """What a child's loads leave in the shared folder once its cleanup is done: the child
    and the loader's thread remove the messages nobody read after the results are in."""
    deadline = time.monotonic() + timeout
    while (left := _leftovers()) and time.monotonic() < deadline:
        time.sleep(0.05)
    return left


def _until_done(loader: MeshLoader, timeout: float = DEADLINE) -> list[LoadResult]:
    seen: list[LoadResult] = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and (loader.busy or not seen):
        result = loader.poll()
        if result is not None:
            seen.append(result)
        time.sleep(0.01)
    assert not loader.busy, "the load did not finish"
    return seen


def _reduced(loader: MeshLoader, timeout: float = DEADLINE):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        copy = loader.poll_reduced()
        if copy is not None:
            return copy
        time.sleep(0.02)
    raise AssertionError("no simplified copy arrived")


@pytest.fixture
def big_ply(tmp_path: Path) -> Path:
    """A 1M-triangle bumpy sphere: its build takes long enough to be caught in the act."""
    import trimesh

    mesh = displaced_sphere(1_000_000)
    path = tmp_path / "bumpy.ply"
    trimesh.Trimesh(mesh.positions, mesh.faces, process=False).export(path)
    return path


def test_messages_carry_arrays_out_of_band_and_leave_no_file(tmp_path: Path) -> None:
    arrays = {"a": np.arange(10_000, dtype=np.float32).reshape(-1, 4),
              "b": np.zeros((0, 3), np.uint32), "text": "x"}
    message = load_process.dump(arrays, f"celviewer-load-{os.getpid()}-test-")
    assert len(message) < 1000  # the arrays are not in the pipe's message
    back = load_process.load(message)
    assert np.array_equal(back["a"], arrays["a"]) and back["b"].shape == (0, 3)
    back["a"][0, 0] = 5.0  # writable (a private mapping)
    assert back["text"] == "x" and _leftovers() == []
    assert load_process.load(load_process.dump(("stage", "reading"), "unused-")) == \
        ("stage", "reading")


def test_a_child_process_gives_what_the_thread_gives() -> None:
    results = {}
    for name, process_bytes in (("thread", 10 ** 12), ("child", 0)):
        loader = MeshLoader(triangle_budget=20_000, process_bytes=process_bytes)
        loader.open(str(BUNNY), None, 60.0)
        results[name] = (_until_done(loader), _reduced(loader))
    (thread, thread_copy), (child, child_copy) = results["thread"], results["child"]
    assert [r.preview for r in child] == [True, False] == [r.preview for r in thread]
    for ours, theirs in ((child[1].mesh, thread[1].mesh), (child[0].mesh, thread[0].mesh),
                         (child_copy[1], thread_copy[1])):
        for name in ("positions", "normals", "faces", "adjacency", "neighbours"):
            assert np.array_equal(getattr(ours, name), getattr(theirs, name)), name
    full = child[1].mesh
    assert full.source.path == str(BUNNY) and full.source.warnings == thread[1].mesh.source.warnings
    assert np.array_equal(full.positions, load_mesh(BUNNY).positions)
    assert _left_behind() == []


def test_rebuilds_run_in_a_child_too(data_dir: Path) -> None:
    source = load_mesh(data_dir / "meshes" / "fandisk.obj").source
    meshes = []
    for process_triangles in (10 ** 9, 0):
        loader = MeshLoader(process_triangles=process_triangles)
        loader.rebuild(source, 0.0)
        meshes.append(_until_done(loader)[-1].mesh)
        loader.reorient(source, "+y", "+z", 30.0)
        meshes.append(_until_done(loader)[-1].mesh)
    for here, there in ((meshes[0], meshes[2]), (meshes[1], meshes[3])):
        assert np.array_equal(here.positions, there.positions)
        assert np.array_equal(here.normals, there.normals)


def test_a_failure_in_the_child_is_the_same_sentence(tmp_path: Path) -> None:
    broken = tmp_path / "broken.ply"
    broken.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 99\n" + b"\0" * 64)
    sentences = []
    for process_bytes in (10 ** 12, 0):
        loader = MeshLoader(process_bytes=process_bytes)
        loader.open(str(broken), None, 60.0)
        (result,) = _until_done(loader)
        assert result.mesh is None
        sentences.append(result.error)
    assert sentences[0] == sentences[1] and sentences[0].startswith("broken.ply")


def test_cancel_kills_the_child_and_a_killed_child_is_one_sentence(big_ply: Path) -> None:
    loader = MeshLoader(process_bytes=0)
    job = loader.open(str(big_ply), None, 60.0)
    deadline = time.monotonic() + DEADLINE
    while not loader.stage.startswith("building") and time.monotonic() < deadline:
        time.sleep(0.01)
    child = loader._child
    assert child is not None and child.exit_code is None
    assert loader.cancel() is job
    child.process.wait(timeout=60)  # killed, not left to finish
    wait_loads_finished()  # its thread sees it gone, drops the job and ends
    assert loader.poll() is None and not loader.busy and _left_behind() == []
    # a child that dies on its own (the kernel's out-of-memory killer) is a sentence too
    loader.open(str(big_ply), None, 60.0)
    while loader._child is None and time.monotonic() < deadline:
        time.sleep(0.01)
    loader._child.process.kill()
    (result,) = _until_done(loader)
    assert result.error == "bumpy.ply: is too large to load into memory (its loading " \
        "process was stopped)."
    assert _left_behind() == []


def _spare_other_than(loader: MeshLoader, old: object):
    deadline = time.monotonic() + DEADLINE
    while (loader._spare is None or loader._spare is old) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert loader._spare is not None and loader._spare is not old
    return loader._spare


def test_a_spare_child_is_ready_after_a_first_one_and_replaced() -> None:
    loader = MeshLoader(process_bytes=0, spare=True)
    try:
        assert loader._spare is None  # none until a large file was loaded
        loader.open(str(BUNNY), None, 60.0)
        assert _until_done(loader)[-1].mesh is not None
        spare = _spare_other_than(loader, None)
        assert spare.exit_code is None
        loader.open(str(BUNNY), None, 60.0)
        assert _until_done(loader)[-1].mesh is not None
        _spare_other_than(loader, spare)
        assert spare.process.wait(timeout=DEADLINE) == 0  # the spare did the job and exited
    finally:
        last = loader._spare
        loader.shutdown()
    assert last is not None and last.process.wait(timeout=60) is not None


def test_a_held_result_waits_for_prepare_and_cancel_drops_it() -> None:
    loader = MeshLoader(triangle_budget=20_000)
    loader.open(str(BUNNY), None, 60.0)
    calls: list = []

    def prepare(result: LoadResult | None) -> bool:
        calls.append(result)
        return len(calls) >= 3

    deadline = time.monotonic() + DEADLINE
    preview = None
    while time.monotonic() < deadline and not calls:
        result = loader.poll(prepare)
        preview = result if result is not None else preview
        time.sleep(0.01)
    assert preview is not None and preview.preview  # previews are never held
    assert loader.busy and loader.poll(prepare) is None  # second call: still preparing
    # the copy is made while the full mesh is held (waited for: no fixed sleep that a busy
    # machine outlasts), and waits for it
    while time.monotonic() < deadline and loader._reduced.empty():
        time.sleep(0.01)
    assert not loader._reduced.empty(), "no simplified copy was made"
    assert loader.poll_reduced() is None
    result = loader.poll(prepare)
    assert result is not None and result.mesh is not None and not loader.busy
    assert calls == [result, result, result]
    assert _reduced(loader)[0] == result.job.number
    # cancelled while held: prepare(None) once, nothing handed over
    loader.open(str(BUNNY), None, 60.0)
    calls.clear()
    while time.monotonic() < deadline and not calls:
        loader.poll(lambda r: calls.append(r) or False)
        time.sleep(0.01)
    loader.cancel()
    assert loader.poll(lambda r: calls.append(r) or True) is None and calls[-1] is None


def test_results_pickle_like_the_child_sends_them() -> None:
    mesh = load_mesh(DATA / "meshes" / "spot.obj", texture=DATA / "meshes" / "spot_texture.png")
    buffers: list = []
    pickle.dumps(mesh, protocol=5, buffer_callback=buffers.append)
    back = load_process.load(load_process.dump(mesh, f"celviewer-load-{os.getpid()}-t-"))
    assert np.array_equal(back.texture, mesh.texture) and back.source.texture_name == \
        mesh.source.texture_name and len(buffers) > 5



_DIES = """
import os, sys, time
from celviewer.app.loading.loader import MeshLoader
loader = MeshLoader(process_bytes=0, triangle_budget=100_000)
loader.open(sys.argv[1], None, 60.0)
while loader.poll() is None:  # the first picture's file is written, then taken
    time.sleep(0.01)
print(os.getpid(), loader._child.process.pid, flush=True)
os._exit(1)  # the window's process dies while its child builds
"""


def _gone(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(") ", 1)[1].startswith("Z")
    except OSError:
        return True


def test_a_child_whose_window_died_cleans_up_and_stops(big_ply: Path) -> None:
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _DIES, str(big_ply)], capture_output=True,
                         text=True, timeout=600, check=False)
    window, child = (int(word) for word in out.stdout.split()[-2:])
    deadline = time.monotonic() + 300  # (a niced child on a busy machine is slow to notice)
    while not _gone(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _gone(child), "the child went on building for nobody"
    prefix = f"celviewer-load-{window}-"
    assert [n for n in os.listdir(load_process.SHARED_DIR) if n.startswith(prefix)] == []


def test_the_child_runs_below_the_window_s_priority() -> None:
    """The window's frames come first on shared cores: the child lowers its priority before
    its imports (app/loading/load_child.py)."""
    from celviewer.app.loading.load_child import LOAD_NICENESS

    own = os.getpriority(os.PRIO_PROCESS, 0)
    child = load_process.ChildLoad("celviewer-test-nice-")
    try:
        deadline, seen = time.monotonic() + DEADLINE, own
        while time.monotonic() < deadline and seen == own:
            seen = os.getpriority(os.PRIO_PROCESS, child.process.pid)
            time.sleep(0.01)
        assert seen == min(own + LOAD_NICENESS, 19)
    finally:
        child.kill()
        child.close()
